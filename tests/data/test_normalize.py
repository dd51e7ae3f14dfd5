from __future__ import annotations

import numpy as np
import pytest
import torch

from morphgnn.data.normalize import (
    DatasetNormalizer,
    NoNormalizer,
    WindowNormalizer,
    dataset_stats,
    make_normalizer,
    window_zscore,
)
from morphgnn.errors import DataError


def test_window_zscore_matches_numpy_with_bessel():
    x = torch.randn(4, 150, 6, dtype=torch.float64)
    out = window_zscore(x)
    ref = (x.numpy() - x.numpy().mean(1, keepdims=True)) / x.numpy().std(1, ddof=1, keepdims=True)
    np.testing.assert_allclose(out.numpy(), ref, rtol=1e-10, atol=1e-12)


def test_constant_column_gives_zero_not_nan():
    x = torch.randn(3, 150, 4)
    x[:, :, 2] = 0.37  # constant, including float rounding of the mean
    x[1, :, 0] = -5.0
    out = window_zscore(x)
    assert torch.isfinite(out).all()
    assert torch.equal(out[:, :, 2], torch.zeros(3, 150))
    assert torch.equal(out[1, :, 0], torch.zeros(150))
    assert out[0, :, 0].std(correction=1).item() == pytest.approx(1.0, rel=1e-5)


def test_batched_equals_per_window():
    x = torch.randn(5, 20, 3)
    out = WindowNormalizer()(x)
    for b in range(5):
        torch.testing.assert_close(out[b], window_zscore(x[b : b + 1])[0])


def test_dataset_stats_on_rows_and_normalizer():
    x = torch.arange(20, dtype=torch.float32).reshape(10, 2)
    x[:, 1] = 3.0
    mask = torch.zeros(10, dtype=torch.bool)
    mask[:6] = True
    mean, std = dataset_stats(x, mask)
    assert mean[0].item() == pytest.approx(5.0)
    assert std[0].item() == pytest.approx(np.std(np.arange(0, 12, 2), ddof=1))
    assert std[1].item() == 0.0
    norm = DatasetNormalizer(mean, std)
    out = norm(x[None])
    assert torch.isfinite(out).all() and torch.equal(out[0, :, 1], torch.zeros(10))


def test_make_normalizer_modes():
    assert isinstance(make_normalizer("none"), NoNormalizer)
    assert isinstance(make_normalizer(None), NoNormalizer)
    assert isinstance(make_normalizer("window"), WindowNormalizer)
    with pytest.raises(DataError, match="statistics of the training split"):
        make_normalizer("dataset")
    with pytest.raises(DataError, match="unknown normalisation"):
        make_normalizer("batch")

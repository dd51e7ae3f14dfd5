"""The GRF MLP baseline: the paper's size, shapes and input checks."""

from __future__ import annotations

import pytest
import torch

from morphgnn.baselines import MLP
from morphgnn.errors import ModelError


def test_paper_parameter_count():
    model = MLP()
    assert sum(p.numel() for p in model.parameters()) == 1_582_604
    assert sum(isinstance(m, torch.nn.Linear) for m in model.modules()) == 10
    assert MLP.input_format == "sequence"


def test_shapes_and_batch_independence():
    torch.manual_seed(0)
    model = MLP(in_channels=6, history=5, hidden_channels=8, num_layers=3, out_channels=2)
    x = torch.randn(4, 5, 6)
    y = model(x)
    assert y.shape == (4, 2)
    torch.testing.assert_close(torch.cat([model(x[i : i + 1]) for i in range(4)]), y)


def test_input_errors():
    with pytest.raises(ModelError, match=r"expected input \[B, 150, 42\].*found \(2, 150, 41\)"):
        MLP()(torch.randn(2, 150, 41))
    with pytest.raises(ModelError, match="num_layers"):
        MLP(num_layers=0)

from __future__ import annotations

import numpy as np
import pytest
import torch

from morphgnn.data.windows import WindowStore, split_point, window_count, window_range
from morphgnn.errors import DataError


def test_window_count_rule():
    # a window ending at t needs t >= H - 1
    assert window_count(150, 150) == 1
    assert window_count(149, 150) == 0
    assert window_count(1000, 150) == 851
    assert window_count(1000, 150, stride=10) == 86  # ends 149, 159, ..., 999
    assert window_range(1000, 150, stride=10)[-1] == 999
    assert window_range(300, 150)[0] == 149


def test_split_point_is_exact_half_even():
    assert split_point(10, 0.85) == 8  # 8.5 -> 8
    assert split_point(30, 0.85) == 26  # 25.5 -> 26
    assert split_point(50, 0.85) == 42  # 42.5 -> 42
    assert split_point(7, 0.85) == 6  # 5.95
    with pytest.raises(DataError):
        split_point(10, 1.5)


def test_train_val_partition_small_split():
    # T = 159, H = 150 -> n = 10 windows; 85% of 10 = 8.5 -> 8 train, 2 val
    store = WindowStore.from_arrays([("r", np.arange(159.0)[:, None], np.arange(159.0)[:, None])])
    train = store.windows(150, fraction=(0, 0.85))
    val = store.windows(150, fraction=(0.85, 1))
    assert len(train) == 8 and len(val) == 2
    assert train.ends.tolist() == list(range(149, 157))
    assert val.ends.tolist() == [157, 158]
    # labels are the last step of each window
    assert val[0]["y"].item() == 157.0 and val[0]["x"][-1, 0].item() == 157.0
    assert val[0]["x"][0, 0].item() == 8.0


def test_counts_over_recordings_match_formula():
    lengths = [400, 149, 150, 777]
    store = WindowStore.from_arrays(
        [(f"r{i}", np.zeros((n, 3)), np.zeros((n, 1))) for i, n in enumerate(lengths)]
    )
    whole = store.windows(150)
    assert len(whole) == sum(max(n - 149, 0) for n in lengths)
    tr, va = store.windows(150, fraction=(0, 0.85)), store.windows(150, fraction=(0.85, 1))
    assert len(tr) + len(va) == len(whole)
    assert len(tr) == sum(split_point(max(n - 149, 0), 0.85) for n in lengths)
    strided = store.windows(150, stride=7)
    assert len(strided) == sum(window_count(n, 150, 7) for n in lengths)


def test_windows_never_cross_recordings_and_batch_equals_loop():
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((40, 5)), rng.standard_normal((25, 5))
    store = WindowStore.from_arrays([("a", a, a[:, :2]), ("b", b, b[:, :2])])
    ds = store.windows(10)
    assert len(ds) == 31 + 16
    idx = torch.randperm(len(ds))[:20]
    batch = ds.__getitems__(idx)
    assert batch["x"].shape == (20, 10, 5) and batch["y"].shape == (20, 2)
    for k, i in enumerate(idx.tolist()):
        name = ds.recording_of(i)
        src = a if name == "a" else b
        end = int(ds.ends[i]) - (0 if name == "a" else 40)
        np.testing.assert_allclose(batch["x"][k].numpy(), src[end - 9 : end + 1], rtol=1e-6)
        np.testing.assert_allclose(ds[i]["x"].numpy(), batch["x"][k].numpy())


def test_windows_are_views_not_copies():
    x = np.zeros((2000, 54), dtype=np.float32)
    store = WindowStore.from_arrays([("r", x, None)])
    ds = store.windows(150)
    w = ds.window(5)
    assert w.shape == (150, 54)
    assert w.untyped_storage().data_ptr() == store.x.untyped_storage().data_ptr()
    # a single float32 recording is not even copied into the store
    assert store.x.untyped_storage().data_ptr() == x.ctypes.data
    # the only per-window state is one int64 end row
    assert ds.ends.element_size() * len(ds) == 8 * 1851


def test_dataloader_batches_with_one_gather():
    x = np.arange(300.0).reshape(100, 3)
    ds = WindowStore.from_arrays([("r", x, x[:, :1])]).windows(5)
    batches = list(ds.loader(16, shuffle=True, seed=1))
    assert sum(len(b["index"]) for b in batches) == len(ds)
    seen = torch.cat([b["index"] for b in batches]).sort().values
    assert seen.tolist() == list(range(len(ds)))
    b = batches[0]
    assert b["x"].shape == (16, 5, 3)
    assert torch.equal(b["y"][:, 0], b["x"][:, -1, 0])


def test_rows_mask_covers_window_history():
    x = np.zeros((100, 1))
    store = WindowStore.from_arrays([("r", x, None)])
    val = store.windows(10, fraction=(0.85, 1))
    mask = val.rows()
    first = int(val.ends[0]) - 9
    assert mask.nonzero().min().item() == first and mask.sum().item() == 100 - first


def test_bad_arguments():
    store = WindowStore.from_arrays([("r", np.zeros((10, 1)), None)])
    with pytest.raises(DataError, match="history"):
        store.windows(0)
    with pytest.raises(DataError, match="closest: r"):
        store.windows(3, ["rr"])
    with pytest.raises(IndexError):
        store.windows(3)[[100]]

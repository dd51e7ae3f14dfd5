from __future__ import annotations

import numpy as np
import pytest

from morphgnn.data.recording import Recording
from morphgnn.errors import DataError


def _rec(**kw):
    t = 6
    chans = {"time": np.arange(t) / 10.0, "q": np.arange(2 * t, dtype=np.float64).reshape(t, 2)}
    cols = {"q": ["a_joint", "b_joint"]}
    return Recording(kw.pop("name", "r"), chans, cols, 10.0, "bot", {"k": 1}, **kw)


def test_basic_properties():
    r = _rec()
    assert r.num_steps == 6 and len(r) == 6
    assert r.duration == pytest.approx(0.6)
    assert r.column_names("time") == ("time",)
    assert r.channel("q").shape == (6, 2)
    np.testing.assert_array_equal(r.select("q", ["b_joint", "a_joint"])[:, 0], r.channel("q")[:, 1])
    with pytest.raises(ValueError):
        r.channel("q")[0, 0] = 5.0  # read-only


def test_save_load_roundtrip(tmp_path):
    r = _rec()
    path = r.save(tmp_path / "sub" / "rec")
    assert path.name == "rec.npz" and not (tmp_path / "sub" / "rec.npz.part").exists()
    back = Recording.load(path)
    assert back.name == "r" and back.robot == "bot" and back.rate == 10.0 and back.meta == {"k": 1}
    assert back.columns == r.columns
    for ch in r.channel_names:
        np.testing.assert_array_equal(back.channel(ch), r.channel(ch))
    # stored without pickles
    with np.load(path, allow_pickle=False) as npz:
        assert "__morphgnn__" in npz.files


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nonfinite_names_file_channel_and_column(bad):
    q = np.zeros((4, 2))
    q[2, 1] = bad
    with pytest.raises(DataError, match=r"run\.mat: channel 'q' has 1 NaN/Inf .*row 2, column 'b'"):
        Recording("r", {"q": q}, {"q": ["a", "b"]}, 10, source="run.mat")


def test_validation_collects_every_problem():
    with pytest.raises(DataError) as err:
        Recording(
            "r",
            {"q": np.zeros((4, 2)), "qd": np.zeros((5, 3)), "x": np.zeros((4, 2, 2))},
            {"q": ["a"], "qd": ["a", "b", "c"]},
            rate=-1,
        )
    msg = str(err.value)
    assert "rate must be a positive" in msg
    assert "channel 'q' has 2 column(s) but 1 column name(s)" in msg
    assert "shape (4, 2, 2)" in msg


def test_lengths_must_agree():
    with pytest.raises(DataError, match="differ in length"):
        Recording("r", {"a": np.zeros(4), "b": np.zeros(5)}, None, rate=1)


def test_unknown_names_suggest_closest():
    r = _rec()
    with pytest.raises(DataError, match="closest: q"):
        r.channel("qq")
    with pytest.raises(DataError, match="closest: a_joint"):
        r.select("q", ["a_jont"])


def test_load_rejects_foreign_npz(tmp_path):
    np.savez(tmp_path / "x.npz", a=np.zeros(3))
    with pytest.raises(DataError, match="not a morphgnn recording"):
        Recording.load(tmp_path / "x.npz")
    with pytest.raises(DataError, match="not found"):
        Recording.load(tmp_path / "missing.npz")


def test_slice_and_with_channels_share_data():
    r = _rec()
    s = r.slice(2, 5)
    assert s.num_steps == 3 and np.shares_memory(s.channel("q"), r.channel("q"))
    w = r.with_channels({"tau": np.ones((6, 2))}, {"tau": ["a_joint", "b_joint"]})
    assert "tau" in w and "tau" not in r

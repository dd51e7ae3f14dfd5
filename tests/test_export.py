"""TorchScript and ONNX export of MI-HGNN: outputs match eager, any batch size."""

from __future__ import annotations

import sys

import pytest
import torch

import morphgnn
from morphgnn.errors import ModelError
from morphgnn.export import FrozenMIHGNN, example_input, to_onnx, to_torchscript
from morphgnn.models import MIHGNN


@pytest.fixture(scope="module")
def model() -> MIHGNN:
    g = morphgnn.build_graph(morphgnn.load_robot("talos"), sharing="branch")
    torch.manual_seed(0)
    return MIHGNN(g, {"base": 10, "joint": 6, "foot": 4}, 24, 3).eval()


def close(a, b) -> bool:
    return bool((torch.as_tensor(a) - b).abs().max() <= 1e-5 * b.abs().max())


@pytest.mark.parametrize("plan", ["coarse", "fine"])
def test_frozen_matches_eager(model, plan):
    frozen = FrozenMIHGNN(model, plan)
    x = example_input(model, 7)
    with torch.no_grad():
        assert close(frozen(*[x[t] for t in model.graph.types]), model(x))
    assert sum(b.numel() for b in frozen.buffers()) > 0 and not list(frozen.parameters())


@pytest.mark.filterwarnings("ignore:`torch.jit.load` is deprecated:DeprecationWarning")
@pytest.mark.parametrize("plan", ["coarse", "fine"])
def test_torchscript_round_trip(model, plan, tmp_path):
    path = tmp_path / "model.pt"
    to_torchscript(model, path, plan=plan)
    loaded = torch.jit.load(str(path))
    for batch in (1, 5):
        x = example_input(model, batch)
        with torch.no_grad():
            assert close(loaded(*[x[t] for t in model.graph.types]), model(x))


def test_onnx_named_inputs_and_dynamic_batch(model, tmp_path):
    pytest.importorskip("onnx")
    ort = pytest.importorskip("onnxruntime")
    path = to_onnx(model, tmp_path / "model.onnx")
    session = ort.InferenceSession(path, providers=["CPUExecutionProvider"])
    assert [i.name for i in session.get_inputs()] == list(model.graph.types)
    assert session.get_inputs()[0].shape[0] == "batch"
    for batch in (1, 9):
        x = example_input(model, batch)
        (y,) = session.run(None, {t: v.numpy() for t, v in x.items()})
        with torch.no_grad():
            assert y.shape == (batch, len(model.graph.feet), 2) and close(y, model(x))


def test_onnx_missing_gives_install_hint(model, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "onnx", None)
    with pytest.raises(ModelError, match=r"pip install 'morphgnn\[onnx\]'"):
        to_onnx(model, tmp_path / "m.onnx")


def test_onnx_session_missing_gives_install_hint(monkeypatch):
    from morphgnn.export import onnx_session

    monkeypatch.setitem(sys.modules, "onnxruntime", None)
    with pytest.raises(ModelError, match=r"pip install 'morphgnn\[onnx\]'"):
        onnx_session("m.onnx")


def test_unknown_plan(model):
    with pytest.raises(ModelError, match="plan must be one of"):
        FrozenMIHGNN(model, "medium")

"""The streaming estimator: per-step outputs equal the batch pipeline on the same windows."""

from __future__ import annotations

import pytest
import torch

import morphgnn
from morphgnn.data.features import FeatureBuilder
from morphgnn.data.sensor_map import standard_contact, standard_grf
from morphgnn.errors import ModelError
from morphgnn.models import MIHGNN
from morphgnn.realtime import StreamingEstimator, layout_from_sensor_map

H = 12


@pytest.fixture(scope="module")
def graph():
    return morphgnn.build_graph(morphgnn.load_robot("mini_cheetah"))


def stream(est: StreamingEstimator, x: torch.Tensor) -> list:
    return [est.step(row) for row in x]


def windows(x: torch.Tensor) -> torch.Tensor:
    return x.unfold(0, H, 1).permute(0, 2, 1)  # [T - H + 1, H, C], oldest step first


@pytest.mark.parametrize("normalize", ["window", None])
@pytest.mark.parametrize("task", ["contact", "grf"])
def test_stream_equals_batch_pipeline(graph, task, normalize):
    smap = standard_contact() if task == "contact" else standard_grf()
    layout = smap.bind(graph)
    builder = FeatureBuilder(graph, layout, H, normalize or "none")
    torch.manual_seed(0)
    model = MIHGNN(graph, layout.node_feature_sizes(H), 16, 2, 2 if task == "contact" else 1)
    est = StreamingEstimator(model, layout_from_sensor_map(smap, graph), H, normalize, task)
    x = torch.randn(3 * H, layout.num_columns)
    x[:, 2] = 4.0  # a column constant over every window
    out = stream(est, x)
    assert all(o is None for o in out[: H - 1]) and all(o is not None for o in out[H - 1 :])
    with torch.no_grad():
        ref = model(builder.nodes(windows(x)))
    ref = torch.softmax(ref, -1)[..., 1] if task == "contact" else ref[..., 0]
    got = torch.stack(out[H - 1 :])
    assert got.shape == (2 * H + 1, 4)
    assert torch.allclose(got, ref, rtol=1e-5, atol=1e-6)
    if task == "contact":
        assert bool(((got > 0) & (got < 1)).all())


def test_dict_layout_with_constant_input_and_reset(graph):
    # joints: column j (q) and 12 + j (qd); base: 24..29; feet: one constant 1 input each
    layout = {
        "base": torch.arange(24, 30)[None],
        "joint": torch.stack([torch.arange(12), torch.arange(12, 24)], dim=1),
        "foot": torch.full((4, 1), -1),
    }
    model = MIHGNN(graph, {"base": 6 * H, "joint": 2 * H, "foot": 1}, 8, 2, 1)
    est = StreamingEstimator(model, layout, history=H, task="grf")
    assert est.num_columns == 30
    x = torch.randn(H + 3, 30)
    out = stream(est, x)
    feats = est.features()
    assert torch.equal(feats["foot"], torch.ones(1, 4, 1))
    w = x[-H:]
    z = (w - w.mean(0)) / w.std(0)
    assert torch.allclose(feats["joint"][0, 5], torch.cat([z[:, 5], z[:, 17]]), atol=1e-5)
    assert torch.allclose(feats["base"][0, 0, H : 2 * H], z[:, 25], atol=1e-5)
    est.reset()
    assert not est.ready and est.step(x[0]) is None
    again = stream(est, x[1:])
    assert torch.allclose(again[-1], out[-1])


def test_errors(graph):
    smap = standard_contact()
    model = MIHGNN(graph, smap.bind(graph).node_feature_sizes(H), 8, 1)
    lay = layout_from_sensor_map(smap, graph)
    est = StreamingEstimator(model, lay, H)
    with pytest.raises(ModelError, match=f"must have {lay.num_columns} values, found 3"):
        est.step(torch.zeros(3))
    with pytest.raises(ModelError, match="model expects 24"):
        StreamingEstimator(model, lay, history=H + 1)
    with pytest.raises(ModelError, match="task must be"):
        StreamingEstimator(model, lay, H, task="pose")
    with pytest.raises(ModelError, match="normalize must be"):
        StreamingEstimator(model, lay, H, normalize="dataset")
    with pytest.raises(ModelError, match="no columns for node type"):
        StreamingEstimator(model, {"base": torch.zeros(1, 6, dtype=torch.long)}, H)
    grf = MIHGNN(graph, smap.bind(graph).node_feature_sizes(H), 8, 1, out_channels=1)
    est = StreamingEstimator(grf, lay, H, task="contact")
    with pytest.raises(ModelError, match="2 logits per foot"):
        stream(est, torch.randn(H, lay.num_columns))


@pytest.mark.parametrize("normalize", ["window", None])
@pytest.mark.parametrize("task", ["contact", "grf"])
def test_onnxruntime_runtime_gives_the_torch_estimates(graph, task, normalize):
    pytest.importorskip("onnx")
    pytest.importorskip("onnxruntime")
    smap = standard_contact() if task == "contact" else standard_grf()
    layout = layout_from_sensor_map(smap, graph)
    torch.manual_seed(1)
    sizes = smap.bind(graph).node_feature_sizes(H)
    model = MIHGNN(graph, sizes, 16, 3, 2 if task == "contact" else 1).eval()
    ours = StreamingEstimator(model, layout, H, normalize, task)
    ort = StreamingEstimator(model, layout, H, normalize, task, runtime="onnxruntime")
    assert "runtime='onnxruntime'" in repr(ort) and not list(ort.parameters())
    x = torch.randn(2 * H, layout.num_columns)
    x[:, 2] = 4.0  # a column constant over every window
    a, b = stream(ours, x), stream(ort, x)
    assert b[H - 2] is None and ort.ready
    got, ref = torch.stack(b[H - 1 :]), torch.stack(a[H - 1 :])
    assert got.shape == ref.shape == (H + 1, 4)
    assert torch.allclose(got, ref, rtol=1e-5, atol=1e-6)
    assert b[-1] is not b[-2] and not torch.equal(b[-1], b[-2])  # results are not overwritten
    with pytest.raises(ModelError, match="must have"):
        ort.step(torch.zeros(3))
    with pytest.raises(ModelError, match="runtime must be"):
        StreamingEstimator(model, layout, H, runtime="tensorrt")

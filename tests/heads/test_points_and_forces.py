"""Scored points, the end-effector heads (contact, 3-D force, 6-D wrench) and vector metrics."""

from __future__ import annotations

import math

import pytest
import torch

from morphgnn.errors import DataError, ModelError
from morphgnn.heads import (
    ContactHead,
    EndEffectorContactHead,
    ForceHead,
    GRFHead,
    VectorMetrics,
    WrenchHead,
)

POINTS = ("left_foot", "right_foot", "left_hand", "right_hand")
FEET = POINTS[:2]


class PerFoot(torch.nn.Module):
    output_format = "per_foot"


def test_unscored_points_leave_loss_metrics_and_trivial_untouched():
    g = torch.Generator().manual_seed(0)
    logits = torch.randn(16, 4, 2, generator=g)
    target = torch.randint(0, 2, (16, 4), generator=g)
    full = ContactHead(POINTS).bind(PerFoot())
    feet = ContactHead(POINTS, points=FEET).bind(PerFoot())
    alone = ContactHead(FEET).bind(PerFoot())
    assert torch.allclose(feet.loss(logits, target), alone.loss(logits[:, :2], target[:, :2]))
    assert not torch.allclose(feet.loss(logits, target), full.loss(logits, target))
    # the hands' outputs do not matter
    other = logits.clone()
    other[:, 2:] = 100.0
    assert torch.allclose(feet.loss(other, target), feet.loss(logits, target))
    m, m_alone = feet.new_metrics(), alone.new_metrics()
    feet.update_metrics(m, other, target)
    alone.update_metrics(m_alone, logits[:, :2], target[:, :2])
    assert m.compute() == m_alone.compute()
    assert set(k for k in m.compute() if k.startswith("f1/")) == {"f1/left_foot", "f1/right_foot"}
    assert feet.trivial(target)["label"].shape == (2,)
    t = feet.new_metrics()
    feet.update_constant(t, feet.trivial(target), target)
    assert t.compute()["samples"] == 16
    # predictions still cover every decoded node: the model runs them all
    assert feet.predict(logits)["prob"].shape == (16, 4)
    assert feet.num_feet == 4 and feet.num_points == 2


def test_never_touching_hands_no_longer_drag_mean_f1():
    target = torch.tensor([[1, 0, 0, 0], [0, 1, 0, 0]] * 4)
    logits = torch.zeros(8, 4, 2)
    logits[..., 1] = torch.where(target.bool(), 5.0, -5.0)
    for head, f1 in ((ContactHead(POINTS), 0.5), (ContactHead(POINTS, points=FEET), 1.0)):
        head.bind(PerFoot())
        m = head.new_metrics()
        head.update_metrics(m, logits, target)
        assert m.compute()["f1_mean"] == pytest.approx(f1)


@pytest.mark.parametrize("points, match", [
    (["left_fot"], r"'left_fot' is not a foot or end effector of the graph \(closest: left_foot\)"),
    (["left_foot", "left_foot"], "listed twice"),
    ([], "lists no point"),
])
def test_points_are_checked(points, match):
    with pytest.raises(ModelError, match=match):
        ContactHead(POINTS, points=points)


def test_grf_head_scores_its_points():
    out = torch.arange(8.0).reshape(2, 4, 1)
    target = torch.zeros(2, 4)
    head = GRFHead(POINTS, points=["right_foot"]).bind(PerFoot())
    assert torch.allclose(head.loss(out, target), out[:, 1, 0].square().mean())
    m = head.new_metrics()
    head.update_metrics(m, out, target)
    assert list(k for k in m.compute() if "/" in k) == ["rmse/right_foot"]


def test_end_effector_contact_head_speaks_of_end_effectors():
    head = EndEffectorContactHead(["panda_hand"])
    assert head.name == "ee_contact" and head.target == "contact"
    assert head.point_names == ("end effector", "end effectors")
    with pytest.raises(ModelError, match="needs at least one end effector"):
        EndEffectorContactHead([])
    with pytest.raises(ModelError, match="cannot use"):
        head.bind(type("S", (), {"output_format": "state"})())


def _forces(n=64, points=2, seed=0):
    g = torch.Generator().manual_seed(seed)
    target = torch.randn(n, points, 3, generator=g, dtype=torch.float64) * 10
    pred = target + torch.randn(n, points, 3, generator=g, dtype=torch.float64)
    return pred, target


def test_force_head_loss_labels_and_predictions():
    pred, target = _forces()
    head = ForceHead(["a", "b"]).bind(PerFoot())
    flat = target.reshape(len(target), -1)  # the labels: node-major x, y, z
    expected = (pred - target).square().sum(-1).mean(0).sum()
    assert torch.allclose(head.loss(pred, flat), expected)
    assert torch.allclose(head.loss(pred.reshape(len(pred), -1), flat), expected)  # [B, 3n]
    out = head.predict(pred)
    assert out["value"].shape == (64, 2, 3)
    assert torch.allclose(out["norm"], pred.norm(dim=-1))
    only_b = ForceHead(["a", "b"], points=["b"]).bind(PerFoot())
    assert torch.allclose(only_b.loss(pred, flat), (pred - target)[:, 1].square().sum(-1).mean())
    with pytest.raises(ModelError, match=r"expected \[B, 6\] \(2 end effectors x 3 label"):
        head.loss(pred, target[..., 0])


def test_huber_loss_is_the_squared_error_near_zero_and_linear_beyond_delta():
    pred, target = _forces()
    pred[0, 0] = target[0, 0] + torch.tensor([300.0, -400.0, 0.0], dtype=torch.float64)  # |e| 500
    flat = target.reshape(len(target), -1)
    e = (pred - target).norm(dim=-1)
    mse = ForceHead(["a", "b"]).bind(PerFoot())
    huber = ForceHead(["a", "b"], loss="huber", delta=10.0).bind(PerFoot())
    expected = torch.where(e <= 10.0, e.square(), 10.0 * (2 * e - 10.0)).mean(0).sum()
    assert torch.allclose(huber.loss(pred, flat), expected)
    spike = 10.0 * (2 * 500.0 - 10.0) / 64  # the spike's share: linear in its size, not squared
    assert torch.allclose(mse.loss(pred, flat) - huber.loss(pred, flat),
                          torch.tensor(500.0**2 / 64 - spike, dtype=torch.float64))
    # every error below delta: identical to the squared error, gradients included
    small = target + 0.1 * (pred - target).clamp(-1, 1)
    a, b = small.clone().requires_grad_(), small.clone().requires_grad_()
    mse.loss(a, flat).backward()
    huber.loss(b, flat).backward()
    assert torch.allclose(a.grad, b.grad)
    # the gradient is finite where the error is zero, and bounded by 2 delta beyond it
    c = target.clone().requires_grad_()
    huber.loss(c, flat).backward()
    assert torch.isfinite(c.grad).all() and c.grad.abs().max() == 0
    d = pred.clone().requires_grad_()
    huber.loss(d, flat).backward()
    assert d.grad[0, 0].norm() * 64 <= 2 * 10.0 + 1e-9
    # invariant under a rotation of every vector (equivariant networks keep their symmetry)
    rot = torch.tensor([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], dtype=torch.float64)
    assert torch.allclose(huber.loss(pred @ rot.T, (target @ rot.T).reshape(len(target), -1)),
                          huber.loss(pred, flat))


@pytest.mark.parametrize("options, match", [
    ({"loss": "l1"}, r"force head: loss must be one of mse, huber, found 'l1'"),
    ({"loss": "huber", "delta": 0.0}, r"force head: delta must be a positive force, found 0.0"),
])
def test_force_loss_options_are_checked(options, match):
    with pytest.raises(ModelError, match=match):
        ForceHead(["a"], **options)


def test_vector_metrics_match_their_definitions():
    pred, target = _forces()
    head = ForceHead(["a", "b"], angle_threshold=5.0).bind(PerFoot())
    m = head.new_metrics()
    head.update_metrics(m, pred, target.reshape(64, -1))
    out = m.compute()
    err = pred - target
    assert out["rmse"] == pytest.approx(err.square().mean().sqrt().item(), rel=1e-9)
    for a, axis in enumerate("xyz"):
        assert out[f"rmse_{axis}"] == pytest.approx(err[..., a].square().mean().sqrt().item(),
                                                    rel=1e-9)
    norm = pred.norm(dim=-1) - target.norm(dim=-1)
    assert out["rmse_norm"] == pytest.approx(norm.square().mean().sqrt().item(), rel=1e-9)
    strong = target.norm(dim=-1) > 5.0
    cos = (pred * target).sum(-1) / (pred.norm(dim=-1) * target.norm(dim=-1))
    angle = torch.rad2deg(cos.clamp(-1, 1).acos())[strong]
    assert out["angle_samples"] == int(strong.sum())
    assert out["angle_mean"] == pytest.approx(angle.mean().item(), rel=1e-6)
    assert out["rmse/b"] == pytest.approx(err[:, 1].square().mean().sqrt().item(), rel=1e-9)


def test_vector_metrics_do_not_depend_on_batching_and_merge_exactly():
    pred, target = _forces(n=50)
    one = VectorMetrics(["a", "b"], groups=("g0", "g1"))
    group = torch.tensor([0] * 20 + [1] * 30)
    one.update(pred, target, group)
    parts = VectorMetrics(["a", "b"], groups=("g0", "g1"))
    other = VectorMetrics(["a", "b"], groups=("g0", "g1"))
    parts.update(pred[:7], target[:7], group[:7])
    other.update(pred[7:], target[7:], group[7:])
    parts.merge(other)
    assert parts.compute() == pytest.approx(one.compute())
    assert one.compute_groups({"both": ["g0", "g1"]})["both"] == pytest.approx(one.compute())


def test_angle_of_small_or_zero_forces():
    target = torch.tensor([[[0.0, 0.0, 0.5]], [[0.0, 0.0, 10.0]], [[10.0, 0.0, 0.0]]])
    pred = torch.tensor([[[3.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], [[0.0, 10.0, 0.0]]])
    m = VectorMetrics(["tip"])
    m.update(pred, target)
    out = m.compute()
    assert out["angle_samples"] == 2  # the 0.5 N force is below the 1 N threshold
    assert out["angle_mean"] == pytest.approx(90.0)  # a zero prediction counts as 90 degrees
    quiet = VectorMetrics(["tip"], angle_threshold=100.0)
    quiet.update(pred, target)
    assert "angle_mean" not in quiet.compute() and quiet.compute()["angle_samples"] == 0
    with pytest.raises(DataError, match=r"\[B, 1, 3\]"):
        m.update(pred[..., :2], target[..., :2])


def test_wrench_head_scores_force_and_torque():
    g = torch.Generator().manual_seed(3)
    target = torch.randn(32, 1, 6, generator=g, dtype=torch.float64) * 5
    pred = target + 0.1 * torch.randn(32, 1, 6, generator=g, dtype=torch.float64)
    head = WrenchHead(["tool0"]).bind(PerFoot())
    assert head.target == "wrench_fxfyfztxtytz" and head.output_size() == 6
    m = head.new_metrics()
    head.update_metrics(m, pred, target.reshape(32, 6))
    out = m.compute()
    assert {"rmse_fx", "rmse_tz", "rmse_norm", "rmse_torque_norm", "angle_mean"} <= set(out)
    torque = pred[..., 3:].norm(dim=-1) - target[..., 3:].norm(dim=-1)
    assert out["rmse_torque_norm"] == pytest.approx(torque.square().mean().sqrt().item(), rel=1e-9)
    trivial = head.trivial(target.reshape(32, 6))
    assert trivial["value"].shape == (1, 6)
    t = head.new_metrics()
    head.update_constant(t, trivial, target.reshape(32, 6))
    assert t.compute()["rmse"] > out["rmse"]
    assert not math.isnan(t.compute()["rmse_norm"])

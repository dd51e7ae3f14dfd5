"""The physics of the simulated recordings: forces balance the weight, labels follow forces."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("mujoco")

from morphgnn.data.recording import Recording  # noqa: E402
from morphgnn.sim import simulate  # noqa: E402
from morphgnn.sim.engine import SimulationFall  # noqa: E402

FEET = ("FR_foot", "FL_foot", "RR_foot", "RL_foot")


@pytest.fixture(scope="module")
def standing():
    return simulate("mini_cheetah", gait="stand", speed=0.0, seconds=1.0, rate=200)


@pytest.fixture(scope="module")
def trot():
    return simulate("mini_cheetah", gait="trot", speed=0.6, seconds=4.0, rate=250)


@pytest.fixture(scope="module")
def a1_slope():
    return simulate("a1", terrain="slope:20", friction=0.75, speed=0.5, seconds=3.0, rate=100)


def grf(rec):
    return rec.channel("grf").reshape(rec.num_steps, -1, 3)


def weight(rec):
    return rec.meta["mass"] * 9.81


def test_imu_reads_plus_g_at_rest(standing):
    acc = standing.channel("imu_acc")[50:]
    np.testing.assert_allclose(acc.mean(axis=0), [0.0, 0.0, 9.81], atol=0.05)
    assert np.abs(standing.channel("imu_omega")[50:]).max() < 0.05
    quat = standing.channel("base_quat")[-1]
    np.testing.assert_allclose(np.abs(quat), [0, 0, 0, 1], atol=0.01)  # x y z w, upright


def test_mirror_symmetric_standing_loads_left_and_right_equally(standing):
    fz = grf(standing)[50:, :, 2].mean(axis=0)
    assert fz.sum() == pytest.approx(weight(standing), rel=0.01)
    assert fz[0] == pytest.approx(fz[1], rel=0.02)  # FR vs FL
    assert fz[2] == pytest.approx(fz[3], rel=0.02)  # RR vs RL
    assert standing.channel("contact")[50:].all()


def test_steady_trot_carries_the_weight_and_tracks_speed(trot):
    t = trot.channel("time")
    steady = t > 2.0
    total_z = grf(trot)[steady, :, 2].sum(axis=1)
    assert total_z.mean() == pytest.approx(weight(trot), rel=0.03)
    assert trot.meta["falls"] == []
    vel = trot.channel("base_vel")[steady, 0]
    assert vel.mean() == pytest.approx(0.6, rel=0.1)


def test_contact_labels_agree_with_forces(trot):
    normal = grf(trot)[:, :, 2]  # flat ground: the normal is world z
    contact = trot.channel("contact").astype(bool)
    threshold = trot.meta["contact_threshold"]
    assert np.mean(contact == (normal > threshold)) > 0.995
    assert np.all(np.abs(grf(trot)[~contact]) < threshold + 1e-6)
    steady = trot.channel("time") > 2.0
    c = contact[steady]
    # trot: diagonal pairs FR+RL and FL+RR touch down together; each foot about half the time
    assert np.mean(c[:, 0] == c[:, 3]) > 0.9 and np.mean(c[:, 1] == c[:, 2]) > 0.9
    assert 0.35 < c.mean() < 0.65


def test_ground_pushes_up_and_friction_holds_on_a_slope(a1_slope):
    g = grf(a1_slope)
    steady = a1_slope.channel("time") > 1.5
    total = g[steady].sum(axis=1).mean(axis=0)
    assert total[2] == pytest.approx(weight(a1_slope), rel=0.03)
    assert abs(total[0]) < 0.1 * weight(a1_slope)  # gravity is vertical: no net push on average
    assert (g[:, :, 2] >= -1e-6).all()


def test_channels_columns_and_round_trip(trot, tmp_path):
    assert trot.column_names("q")[:3] == ("FR_abad_joint", "FR_hip_joint", "FR_knee_joint")
    assert trot.column_names("contact") == FEET
    assert trot.column_names("grf")[:3] == ("FR_foot.x", "FR_foot.y", "FR_foot.z")
    assert trot.column_names("base_quat") == ("x", "y", "z", "w")
    np.testing.assert_allclose(np.linalg.norm(trot.channel("base_quat"), axis=1), 1.0, atol=1e-5)
    # feet hang below the base in the base frame
    assert (trot.channel("foot_pos").reshape(trot.num_steps, 4, 3)[:, :, 2] < -0.15).all()
    again = Recording.load(trot.save(tmp_path / "trot.npz"))
    np.testing.assert_array_equal(again.channel("grf"), trot.channel("grf"))
    assert again.meta["gait"] == "trot" and again.rate == 250


def test_noise_is_seeded_and_leaves_labels_alone():
    a = simulate("a1", gait="stand", seconds=0.4, rate=100, noise=1.0, seed=5)
    b = simulate("a1", gait="stand", seconds=0.4, rate=100, noise=1.0, seed=5)
    clean = simulate("a1", gait="stand", seconds=0.4, rate=100, seed=5)
    np.testing.assert_array_equal(a.channel("q"), b.channel("q"))
    diff = a.channel("imu_acc") - clean.channel("imu_acc")
    assert 0.05 < diff.std() < 0.2  # reference level 0.1 m/s^2
    np.testing.assert_array_equal(a.channel("grf"), clean.channel("grf"))


def test_a_fall_ends_the_segment_and_is_logged(monkeypatch):
    from morphgnn.sim.controller import QuadrupedController

    torque = QuadrupedController.torque

    def limp_after_one_second(self, d):
        return torque(self, d) * (0.0 if d.time > 1.5 else 1.0)

    monkeypatch.setattr(QuadrupedController, "torque", limp_after_one_second)
    with pytest.warns(SimulationFall, match="fell"):
        rec = simulate("mini_cheetah", gait="stand", seconds=3.0, rate=100, on_fall="stop")
    assert len(rec.meta["falls"]) == 1
    assert rec.meta["segments"] == [[0, rec.num_steps]]
    assert rec.num_steps < 100  # stopped, and the last half second before the fall dropped


def test_mini_cheetah_mat_layout(trot, tmp_path):
    from scipy.io import loadmat

    from morphgnn.sim.recorder import save_mini_cheetah_mat

    data = loadmat(str(save_mini_cheetah_mat(trot, tmp_path / "x.mat")))
    assert data["q"].shape == (trot.num_steps, 12) and data["contacts"].shape == (trot.num_steps, 4)
    np.testing.assert_allclose(data["q"][:, 0], trot.select("q", ["FR_abad_joint"])[:, 0])
    np.testing.assert_allclose(data["F"][:, 5], trot.select("grf", ["FL_foot.z"])[:, 0])


def test_biped_stands_on_its_feet_with_hands_free():
    with warnings.catch_warnings():
        warnings.simplefilter("error", SimulationFall)
        rec = simulate("g1", gait="stand", speed=0.0, seconds=1.0, rate=100)
    feet = rec.column_names("contact")
    assert len(feet) >= 2
    fz = grf(rec)[20:, :, 2].mean(axis=0)
    assert fz.sum() == pytest.approx(weight(rec), rel=0.02)
    assert fz[0] == pytest.approx(fz[1], rel=0.1)  # left and right soles
    contact = rec.channel("contact")[20:]
    assert contact[:, :2].all() and not contact[:, 2:].any()


@pytest.mark.slow
def test_biped_steps_in_place_without_falling():
    rec = simulate("g1", gait="biped_step", speed=0.0, seconds=12.0, rate=100)
    assert rec.meta["falls"] == []
    c = rec.channel("contact")[rec.channel("time") > 3.0, :2]
    assert (c == 0).any(axis=0).all()  # each foot swings
    assert c.any(axis=1).mean() > 0.99  # one foot on the ground (but for landing bounces)
    assert rec.meta["grf_z_over_weight"] == pytest.approx(1.0, abs=0.03)

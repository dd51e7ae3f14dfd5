"""The left/right mirror: pairs and signs from the description, involution, physical checks."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import morphgnn
from morphgnn.description.model import Description, Joint, Link
from morphgnn.errors import DataError, DescriptionError
from morphgnn.symmetry import (
    CHANNEL_KINDS,
    REFLECTION,
    Mirror,
    MirrorAugment,
    SignedPermutation,
    swap_side,
)

QUADRUPEDS = {
    "mini_cheetah": ("abad", "hip", "knee"),
    "a1": ("hip", "thigh", "calf"),
}
STANDARD = ("q", "qd", "tau", "imu_acc", "imu_omega", "foot_pos", "foot_vel", "contact", "grf",
            "base_pos", "base_vel", "base_quat")


@pytest.fixture(scope="module", params=sorted(QUADRUPEDS))
def robot(request):
    return morphgnn.load_robot(request.param)


@pytest.fixture(scope="module")
def mirror(robot):
    return Mirror.from_robot(robot)


def test_quadruped_pairs_and_signs(robot, mirror):
    abad, hip, knee = QUADRUPEDS[robot.name]
    assert mirror.method == "geometry"
    for right, left in (("FR", "FL"), ("RR", "RL")):
        assert mirror.foot_partner(f"{right}_foot") == f"{left}_foot"
        assert mirror.foot_partner(f"{left}_foot") == f"{right}_foot"
        for part, sign in ((abad, -1.0), (hip, 1.0), (knee, 1.0)):
            for a, b in ((right, left), (left, right)):
                assert mirror.joint_partner(f"{a}_{part}_joint") == f"{b}_{part}_joint"
                assert mirror.joint_sign(f"{a}_{part}_joint") == sign


def _channels(mirror, rng, steps=5):
    return {ch: rng.normal(size=(steps, len(mirror.columns(ch)))) for ch in STANDARD}


def test_mirroring_twice_is_the_identity(mirror):
    rng = np.random.default_rng(0)
    channels = _channels(mirror, rng)
    once = mirror.apply(channels)
    twice = mirror.apply(once)
    for ch in STANDARD:
        np.testing.assert_array_equal(twice[ch], channels[ch])
        assert not np.allclose(once[ch], channels[ch])
    flat = [(ch, c) for ch in STANDARD for c in mirror.columns(ch)]
    perm = mirror.permutation(flat)
    assert perm.is_involution() and perm.size == len(flat)
    x = torch.randn(3, 7, perm.size)
    torch.testing.assert_close(perm.apply(perm.apply(x)), x)
    g = perm.matrix()
    np.testing.assert_allclose(g @ g, np.eye(perm.size))


def test_channel_rules(mirror):
    rng = np.random.default_rng(1)
    ch = _channels(mirror, rng, steps=2)
    out = mirror.apply(ch)
    np.testing.assert_array_equal(out["imu_acc"], ch["imu_acc"] * [1, -1, 1])
    np.testing.assert_array_equal(out["imu_omega"], ch["imu_omega"] * [-1, 1, -1])
    np.testing.assert_array_equal(out["base_pos"], ch["base_pos"] * [1, -1, 1])
    np.testing.assert_array_equal(out["base_quat"], ch["base_quat"] * [-1, 1, -1, 1])
    fr, fl = mirror.feet.index("FR_foot"), mirror.feet.index("FL_foot")
    np.testing.assert_array_equal(out["contact"][:, fr], ch["contact"][:, fl])
    grf = out["grf"].reshape(2, -1, 3)
    np.testing.assert_array_equal(grf[:, fr], ch["grf"].reshape(2, -1, 3)[:, fl] * [1, -1, 1])
    j = mirror.joints.index(mirror.joints[0])
    partner = mirror.joints.index(mirror.joint_partner(mirror.joints[0]))
    sign = mirror.joint_sign(mirror.joints[0])
    for name in ("q", "qd", "tau"):
        np.testing.assert_array_equal(out[name][:, j], sign * ch[name][:, partner])


def test_forward_kinematics_of_the_mirrored_configuration(robot, mirror):
    """Feet of the mirrored joint angles sit at the y-mirror of the partner feet."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(robot.urdf_xml)
    data = model.createData()

    def feet(q_robot):
        q = pin.neutral(model)
        for name, value in zip(robot.joint_names, q_robot):
            q[model.joints[model.getJointId(name)].idx_q] = value
        pin.framesForwardKinematics(model, data, q)
        base = data.oMf[model.getFrameId(robot.base, pin.FrameType.BODY)].inverse()
        return np.array([(base * data.oMf[model.getFrameId(f, pin.FrameType.BODY)]).translation
                         for f in robot.feet])

    rng = np.random.default_rng(2)
    for _ in range(3):
        q = rng.uniform(-0.8, 0.8, len(robot.joint_names))
        expected = mirror.foot_permutation.apply(feet(q).T).T @ REFLECTION
        np.testing.assert_allclose(feet(mirror.joint_permutation.apply(q)), expected, atol=1e-9)
        body_frame = mirror.channel_permutation("foot_pos").apply(feet(q).reshape(-1))
        np.testing.assert_allclose(body_frame.reshape(-1, 3), expected, atol=1e-9)


def test_angular_velocity_is_a_pseudo_vector():
    """The body rate of the mirrored motion M R(t) M is (-x, y, -z) of the original's."""
    from scipy.spatial.transform import Rotation

    def rates(rot):
        dt = 1e-6
        r0, r1 = rot(0.0), rot(dt)
        skew = r0.T @ (r1 - r0) / dt
        return np.array([skew[2, 1], skew[0, 2], skew[1, 0]])

    def motion(t):
        return Rotation.from_rotvec([0.3 + 0.2 * t, -0.5 + 0.7 * t, 0.1 + 1.1 * t]).as_matrix()

    mirrored = rates(lambda t: REFLECTION @ motion(t) @ REFLECTION)
    np.testing.assert_allclose(mirrored, rates(motion) * [-1, 1, -1], atol=1e-5)
    quat = Rotation.from_matrix(motion(0.0)).as_quat()
    np.testing.assert_allclose(Rotation.from_quat(quat * [-1, 1, -1, 1]).as_matrix(),
                               REFLECTION @ motion(0.0) @ REFLECTION, atol=1e-12)


def test_humanoid_pairs_left_and_right():
    robot = morphgnn.load_robot("talos")
    mirror = Mirror.from_robot(robot)
    for joint in robot.joint_names:
        other = swap_side(joint)
        assert mirror.joint_partner(joint) == (other if other in robot.joint_names else joint)
    assert mirror.joint_sign("torso_1_joint") == -1.0  # a yaw on the plane flips


def _two_legs(left_y: float, right_y: float, names=("left", "right")) -> Description:
    links = {n: Link(n) for n in ("base", "l_thigh", "r_thigh", "l_foot", "r_foot")}

    def origin(x, y, z):
        return tuple(np.array([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]],
                              float).ravel())

    joints = (
        Joint(f"{names[0]}_hip", "revolute", "base", "l_thigh", origin(0, left_y, 0), (0, 1, 0)),
        Joint(f"{names[1]}_hip", "revolute", "base", "r_thigh", origin(0, right_y, 0), (0, 1, 0)),
        Joint("l_ankle", "fixed", "l_thigh", "l_foot", origin(0, 0, -0.3)),
        Joint("r_ankle", "fixed", "r_thigh", "r_foot", origin(0, 0, -0.3)),
    )
    return Description("biped", "biped.urdf", links, joints, "base", "")


def test_names_are_the_fallback_and_missing_pairs_are_errors():
    joints, feet = ("left_hip", "right_hip"), ("l_foot", "r_foot")
    geometric = Mirror.from_description(_two_legs(0.1, -0.1), "base", joints, feet)
    assert geometric.method == "geometry" and geometric.joint_partner("left_hip") == "right_hip"
    named = Mirror.from_description(_two_legs(0.1, -0.12), "base", joints, feet)
    assert named.method == "names" and named.foot_partner("l_foot") == "r_foot"
    assert named.joint_sign("left_hip") == 1.0
    bad = ("front_hip", "back_hip")
    with pytest.raises(DescriptionError, match=r"biped.urdf: .*joint 'front_hip'.*mirror image"):
        Mirror.from_description(_two_legs(0.1, -0.12, ("front", "back")), "base", bad, feet)


def test_swap_side():
    cases = {"FL_hip_joint": "FR_hip_joint", "RL_calf": "RR_calf", "LH_HFE": "RH_HFE",
             "lf_foot": "rf_foot", "left_knee": "right_knee", "l_ankle_roll": "r_ankle_roll",
             "leg_left_1_joint": "leg_right_1_joint", "LHipPitch": "RHipPitch",
             "HR_FOOT": "HL_FOOT"}
    for name, other in cases.items():
        assert swap_side(name) == other and swap_side(other) == name
    assert swap_side("torso_1_joint") is None


def test_flat_layouts_labels_and_errors(mirror):
    cols = [("q", j) for j in mirror.joints] + [("imu_acc", a) for a in "xyz"]
    perm = mirror.permutation(cols)
    assert perm.trace == 1.0  # imu x and z fixed (+1), y fixed (-1); joints all swap
    labels = mirror.permutation([("grf", f"{f}.z") for f in mirror.feet])
    assert labels.sign == (1.0,) * len(mirror.feet)
    with pytest.raises(DataError, match="lacks the mirror image"):
        mirror.permutation([("q", mirror.joints[0])])
    with pytest.raises(DataError, match="no known mirror rule"):
        mirror.apply({"wheel_speed": np.zeros((2, 2))})
    custom = mirror.apply({"wheel_speed": np.ones((2, 3))}, kinds={"wheel_speed": "vector"})
    np.testing.assert_array_equal(custom["wheel_speed"], [[1, -1, 1]] * 2)
    assert set(CHANNEL_KINDS) >= set(STANDARD)


def test_recordings_are_mirrored_by_column_name(mirror):
    from morphgnn.data import Recording

    rng = np.random.default_rng(3)
    reordered = list(reversed(mirror.joints))
    rec = Recording("r", {"q": rng.normal(size=(4, len(reordered))), "time": np.arange(4.0)},
                    {"q": reordered}, rate=100.0, robot=mirror.robot)
    out = mirror.apply(rec)
    assert isinstance(out, Recording) and out.column_names("q") == tuple(reordered)
    j = mirror.joints[0]
    np.testing.assert_array_equal(out.select("q", [j]),
                                  mirror.joint_sign(j) * rec.select("q", [mirror.joint_partner(j)]))
    np.testing.assert_array_equal(out.channel("time"), rec.channel("time"))


def test_mirror_augment(mirror):
    cols = [(ch, c) for ch in ("q", "qd", "imu_acc", "imu_omega", "foot_pos", "foot_vel")
            for c in mirror.columns(ch)]
    x, y = torch.randn(200, 6, len(cols)), torch.randint(0, 2, (200, len(mirror.feet)))
    gx, gy = mirror.permutation(cols).apply(x), mirror.foot_permutation.apply(y)
    same = MirrorAugment(mirror, cols, p=0.0)(x, y)
    torch.testing.assert_close(same[0], x)
    flipped = MirrorAugment(mirror, cols, p=1.0)(x, y)
    torch.testing.assert_close(flipped[0], gx)
    torch.testing.assert_close(flipped[1], gy)
    ax, ay = MirrorAugment(mirror, cols, p=0.5, generator=torch.Generator().manual_seed(0))(x, y)
    hit = (ax == gx).flatten(1).all(1)
    assert torch.equal(hit | (ax == x).flatten(1).all(1), torch.ones(200, dtype=torch.bool))
    assert 60 < int(hit.sum()) < 140
    assert torch.equal(ay[hit], gy[hit]) and torch.equal(ay[~hit], y[~hit])
    bx, by = MirrorAugment(mirror, cols, mode="append")(x, y)
    assert bx.shape[0] == 400 and torch.equal(bx[200:], gx) and torch.equal(by[200:], gy)
    batch = MirrorAugment(mirror, cols, per_batch=True, generator=torch.Generator().manual_seed(1))
    bx, _ = batch(x, y)
    assert torch.equal(bx, x) or torch.equal(bx, gx)
    with pytest.raises(DataError, match="mode"):
        MirrorAugment(mirror, cols, mode="sometimes")


def test_signed_permutation_checks():
    with pytest.raises(DataError, match="not a permutation"):
        SignedPermutation((0, 0), (1.0, 1.0))
    assert not SignedPermutation((1, 0), (1.0, -1.0)).is_involution()
    with pytest.raises(DataError, match="applied to an array"):
        SignedPermutation.identity(3).apply(np.zeros(4))

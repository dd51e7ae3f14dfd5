"""Model building from the robots' own URDF text, terrains and the robot facts."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from morphgnn.errors import DataError, RobotSpecError  # noqa: E402
from morphgnn.sim.gait import GAITS, get_gait, leg_key  # noqa: E402
from morphgnn.sim.model import build_model, clean_urdf  # noqa: E402
from morphgnn.sim.robot import SimRobot, resolve_robot  # noqa: E402
from morphgnn.sim.terrain import Terrain, parse_terrain  # noqa: E402

MESH_URDF = """<robot name="two">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.03" izz="0.04"
    ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/base.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://nowhere/base.stl"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="leg"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="7" velocity="10"/></joint>
  <link name="leg"><inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.001"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="f" type="fixed"><parent link="leg"/><child link="foot"/>
    <origin xyz="0 0 -0.2"/></joint>
  <link name="foot"/>
</robot>"""


@pytest.fixture(scope="module")
def a1():
    return resolve_robot("a1")


def test_masses_and_actuators_follow_the_description(a1):
    sm = build_model(a1, parse_terrain("flat"))
    # the URDF's masses (trunk 6 kg, legs, feet, IMU; MuJoCo's lower bound adds nothing visible)
    assert sm.mass == pytest.approx(13.7415, abs=1e-3)
    assert sm.model.nu == 12
    ranges = sm.model.actuator_ctrlrange
    np.testing.assert_allclose(ranges[:, 1], 33.5)
    np.testing.assert_allclose(ranges[:, 0], -33.5)
    assert [len(leg) for leg in sm.leg_joints] == [3, 3, 3, 3]
    assert sm.model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE


def test_mesh_collisions_become_inertia_boxes_and_feet_get_spheres():
    xml = clean_urdf(MESH_URDF)
    assert "mesh" not in xml and "<visual" not in xml
    robot = SimRobot("two", MESH_URDF, ("j",), ("foot",), "base", kind="biped")
    sm = build_model(robot, parse_terrain("flat"))
    m = sm.model
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
    box = [g for g in range(m.ngeom) if m.geom_bodyid[g] == base]
    assert len(box) == 1 and m.geom_type[box[0]] == mujoco.mjtGeom.mjGEOM_BOX
    # a solid box of 2 kg with Ixx, Iyy, Izz = 0.02, 0.03, 0.04
    sx, sy, sz = 2 * m.geom_size[box[0]]
    assert 2 / 12 * (sy**2 + sz**2) == pytest.approx(0.02, rel=1e-3)
    foot = sm.foot_body[0]
    spheres = [g for g in range(m.ngeom) if m.geom_bodyid[g] == foot]
    assert m.geom_type[spheres[0]] == mujoco.mjtGeom.mjGEOM_SPHERE
    assert sm.effort.tolist() == [7.0]


def test_unknown_foot_is_reported_with_its_name(a1):
    bad = SimRobot("a1", a1.urdf_xml, a1.joint_names, ("FR_foot", "FX_foot"), a1.base)
    with pytest.raises(RobotSpecError, match="FX_foot"):
        build_model(bad, parse_terrain("flat"))


@pytest.mark.parametrize("text", ["bumpy", "slope:60", "rough:-1", "flat:3"])
def test_bad_terrain_text(text):
    with pytest.raises(DataError, match="terrain"):
        parse_terrain(text)


def test_terrain_heights_match_mujoco(a1):
    for text in ("slope:20", "rough"):
        terrain = parse_terrain(text, seed=3).covering((0.0, 2.0, -1.0, 1.0))
        sm = build_model(a1, terrain)
        d = mujoco.MjData(sm.model)
        mujoco.mj_forward(sm.model, d)
        geomid = np.zeros(1, dtype=np.int32)
        rng = np.random.default_rng(0)
        for x, y in rng.uniform([-1, -1], [2, 1], size=(5, 2)):
            dist = mujoco.mj_ray(
                sm.model, d, np.array([x, y, 5.0]), np.array([0, 0, -1.0]), None, 1, -1, geomid
            )
            assert 5.0 - dist == pytest.approx(float(terrain.height(x, y)), abs=2e-3)
    assert Terrain("slope", slope_deg=20).normal() @ np.array([0, 0, 1.0]) == pytest.approx(
        np.cos(np.radians(20))
    )


def test_gait_offsets_match_legs_by_name():
    trot = get_gait("trot")
    np.testing.assert_allclose(
        trot.offsets_for(("FR_foot", "FL_foot", "RR_foot", "RL_foot")), [0.0, 0.5, 0.5, 0.0]
    )
    assert leg_key("LF_FOOT") == "FL" and leg_key("left_leg") == "L"
    assert GAITS["pronk"].support_fraction(("FR", "FL", "RR", "RL")) == pytest.approx(0.6)
    with pytest.raises(DataError, match="gait 'canter'"):
        get_gait("canter")


def test_missing_mujoco_gives_the_install_hint(monkeypatch):
    import sys

    from morphgnn.errors import MorphGNNError
    from morphgnn.sim._deps import require_mujoco

    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(MorphGNNError, match=r"pip install 'morphgnn\[sim\]'"):
        require_mujoco()


@pytest.mark.parametrize("name", ["go1", "anymal_c", "solo12"])
def test_other_quadrupeds_of_the_catalogue_build_and_stand(name):
    from morphgnn.sim import simulate

    rec = simulate(name, gait="stand", speed=0.0, seconds=0.5, rate=50)
    assert rec.meta["falls"] == []
    assert rec.meta["grf_z_over_weight"] == pytest.approx(1.0, abs=0.02)

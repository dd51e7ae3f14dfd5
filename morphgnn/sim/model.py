"""Build a MuJoCo model from a robot's own URDF text.

Robot geoms collide with the ground only (never with each other); the collision shapes of the
link that carries a foot (the lower leg) are left out, since they overlap the foot sphere and
would take part of the foot's load.

The URDF is cleaned first (visual elements dropped, mesh collision shapes replaced by the box of
equal inertia of their link, so no mesh file is ever read), parsed with :class:`mujoco.MjSpec`
and then edited: a free joint on the root link, a contact sphere on every foot that has no
collision shape, an IMU site with an accelerometer and a gyro, a site per foot, one torque motor
per actuated joint limited to the joint's ``<limit effort>``, rotor inertia (armature), the
terrain and the friction coefficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from lxml import etree

from ..errors import RobotSpecError
from ._deps import require_mujoco
from .robot import SimRobot
from .terrain import Terrain

__all__ = ["SimModel", "build_model", "clean_urdf"]

#: Radius of the contact sphere added to a foot link without collision shape (m).
FOOT_RADIUS = 0.02
#: Armature (reflected rotor inertia) per N m of effort limit, kg m^2 / (N m).
ARMATURE_PER_NM = 2e-4
#: Effort limit used for a joint whose ``<limit effort>`` is missing or zero, per kg of the
#: robot's mass (N m / kg; the Mini-Cheetah's and A1's limits are 2 to 3 N m per kg).
DEFAULT_EFFORT_PER_KG = 2.5
#: Effort limits above this many N m per kg of the robot's mass are placeholders (Solo's
#: URDF says 1000 N m) and are capped to it.
MAX_EFFORT_PER_KG = 10.0
#: Contact softness: time constant and damping ratio of MuJoCo's contact (``solref``); stiffer
#: than MuJoCo's default (0.02 s) so that loaded feet sink millimetres, not centimetres.
CONTACT_SOLREF = (0.005, 1.0)
#: Collision bits: robot geoms touch the ground only, never each other.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
GROUND_CONTYPE, GROUND_CONAFFINITY = 1, 2


@dataclass
class SimModel:
    """A compiled MuJoCo model with the index maps the controller and the recorder use.

    Every per-joint array follows ``robot.joint_names``; every per-foot array follows
    ``robot.feet``.
    """

    robot: SimRobot
    model: Any
    terrain: Terrain
    friction: float
    qadr: np.ndarray
    dadr: np.ndarray
    effort: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    foot_body: np.ndarray
    foot_site: np.ndarray
    body_foot: np.ndarray
    imu_site: int
    acc_adr: int
    gyro_adr: int
    base_body: int
    root_body: int
    mass: float
    leg_joints: tuple[np.ndarray, ...]

    @property
    def weight(self) -> float:
        """Total weight ``m g`` in N."""
        return self.mass * float(-self.model.opt.gravity[2])

    @property
    def n_joints(self) -> int:
        return len(self.qadr)

    @property
    def n_feet(self) -> int:
        return len(self.foot_body)


def _inertia_box(inertial: Any) -> tuple[list[float], str, str] | None:
    """Size, origin xyz and rpy of the solid box with the inertia of an ``<inertial>``."""
    mass_el = inertial.find("mass") if inertial is not None else None
    inertia = inertial.find("inertia") if inertial is not None else None
    if mass_el is None or inertia is None:
        return None
    m = float(mass_el.get("value", 0.0))
    if m <= 1e-6:
        return None
    full = np.zeros((3, 3))
    keys = {
        "ixx": (0, 0),
        "iyy": (1, 1),
        "izz": (2, 2),
        "ixy": (0, 1),
        "ixz": (0, 2),
        "iyz": (1, 2),
    }
    for k, (i, j) in keys.items():
        full[i, j] = full[j, i] = float(inertia.get(k, 0.0))
    principal, axes = np.linalg.eigh(full)
    i1, i2, i3 = np.maximum(principal, 1e-9)
    sq = [6.0 / m * (i2 + i3 - i1), 6.0 / m * (i1 + i3 - i2), 6.0 / m * (i1 + i2 - i3)]
    half = [max(math.sqrt(max(v, 0.0)), 0.01) / 2 for v in sq]
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    origin = inertial.find("origin")
    xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
    rpy0 = [
        float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()
    ]
    rot = _rpy_matrix(rpy0) @ axes
    return [2 * h for h in half], xyz, " ".join(f"{v:.9g}" for v in _matrix_rpy(rot))


def _rpy_matrix(rpy: list[float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _matrix_rpy(m: np.ndarray) -> tuple[float, float, float]:
    p = math.asin(max(-1.0, min(1.0, -m[2, 0])))
    return math.atan2(m[2, 1], m[2, 2]), p, math.atan2(m[1, 0], m[0, 0])


def clean_urdf(urdf_xml: str, source: str = "URDF") -> str:
    """URDF text that MuJoCo can compile without any mesh file.

    Drops ``<visual>`` and existing ``<mujoco>`` elements, replaces each mesh collision by the
    inertia-equivalent box of its link (or drops it for a massless link) and adds a
    ``<mujoco><compiler .../></mujoco>`` element that keeps every link (``fusestatic="false"``).
    """
    try:
        root = etree.fromstring(urdf_xml.encode("utf-8"))
    except etree.XMLSyntaxError as exc:
        raise RobotSpecError(f"{source}: the URDF text is not valid XML ({exc})") from None
    for tag in ("visual", "mujoco", "gazebo", "transmission"):
        for el in list(root.iter(tag)):
            el.getparent().remove(el)
    for link in root.iter("link"):
        meshes = [c for c in link.findall("collision") if c.find("geometry/mesh") is not None]
        if not meshes:
            continue
        for c in meshes:
            link.remove(c)
        box = _inertia_box(link.find("inertial"))
        if box is None:
            continue
        size, xyz, rpy = box
        col = etree.SubElement(link, "collision")
        etree.SubElement(col, "origin", xyz=xyz, rpy=rpy)
        geom = etree.SubElement(col, "geometry")
        etree.SubElement(geom, "box", size=" ".join(f"{s:.6g}" for s in size))
    ext = etree.SubElement(root, "mujoco")
    etree.SubElement(
        ext,
        "compiler",
        fusestatic="false",
        discardvisual="true",
        strippath="true",
        balanceinertia="true",
    )
    return etree.tostring(root, encoding="unicode")


def _effort_limits(urdf_xml: str) -> dict[str, float]:
    """Joint name -> effort limit; a missing or zero limit becomes
    :data:`DEFAULT_EFFORT_PER_KG` times the robot's mass, one above
    :data:`MAX_EFFORT_PER_KG` times the mass is capped to it."""
    root = etree.fromstring(urdf_xml.encode("utf-8"))
    mass = sum(float(m.get("value", 0.0)) for m in root.iter("mass"))
    default = max(DEFAULT_EFFORT_PER_KG * mass, 1.0)
    out = {}
    for j in root.iter("joint"):
        lim = j.find("limit")
        eff = float(lim.get("effort", 0.0)) if lim is not None else 0.0
        out[j.get("name")] = min(eff, MAX_EFFORT_PER_KG * mass) if eff > 0 else default
    return out


def build_model(
    robot: SimRobot,
    terrain: Terrain,
    friction: float = 1.0,
    timestep: float = 0.001,
) -> SimModel:
    """Compile the MuJoCo model of ``robot`` standing on ``terrain``.

    Args:
        robot (SimRobot): the robot facts (URDF text, joints, feet, base).
        terrain (Terrain): the ground.
        friction (float, optional): Coulomb friction coefficient of ground and robot
            (default: ``1.0``).
        timestep (float, optional): physics step, s (default: ``0.001``).

    Raises:
        RobotSpecError: a joint, foot or base named by the robot is not in its description.
    """
    mj = require_mujoco()
    spec = mj.MjSpec.from_string(clean_urdf(robot.urdf_xml, robot.name))
    spec.compiler.boundmass = 1e-4
    spec.compiler.boundinertia = 1e-8
    spec.option.timestep = timestep
    spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mj.mjtCone.mjCONE_ELLIPTIC
    bodies = {b.name: b for b in spec.bodies}
    problems = [f"foot '{f}' is not a link" for f in robot.feet if f not in bodies]
    problems += [f"base '{robot.base}' is not a link"] if robot.base not in bodies else []
    joints = {j.name: j for j in spec.joints}
    problems += [
        f"joint '{j}' is not a movable joint" for j in robot.joint_names if j not in joints
    ]
    if problems:
        raise RobotSpecError(f"{robot.name}: " + "; ".join(problems))

    root = spec.worldbody.first_body()
    root.add_freejoint(name="root")
    lower_legs = {bodies[f].parent.name for f in robot.feet}
    for geom in spec.geoms:
        touches = geom.parent.name not in lower_legs or geom.parent.name in robot.feet
        geom.contype = ROBOT_CONTYPE if touches else 0
        geom.conaffinity = ROBOT_CONAFFINITY if touches else 0
        geom.friction = [friction, 0.005, 0.0001]
        geom.condim = 3
        geom.solref = list(CONTACT_SOLREF)
    for foot in robot.feet:
        body = bodies[foot]
        if not body.geoms:
            body.add_geom(
                type=mj.mjtGeom.mjGEOM_SPHERE,
                size=[FOOT_RADIUS, 0, 0],
                contype=ROBOT_CONTYPE,
                conaffinity=ROBOT_CONAFFINITY,
                friction=[friction, 0.005, 0.0001],
                condim=3,
                solref=list(CONTACT_SOLREF),
            )
        body.add_site(name=f"foot:{foot}", size=[0.005, 0, 0])
    imu_body = bodies.get(robot.imu or "") or _imu_body(spec, bodies[robot.base])
    imu_body.add_site(name="imu", size=[0.01, 0, 0])
    spec.add_sensor(
        type=mj.mjtSensor.mjSENS_ACCELEROMETER,
        objtype=mj.mjtObj.mjOBJ_SITE,
        objname="imu",
        name="imu_acc",
    )
    spec.add_sensor(
        type=mj.mjtSensor.mjSENS_GYRO, objtype=mj.mjtObj.mjOBJ_SITE, objname="imu", name="imu_gyro"
    )
    efforts = _effort_limits(robot.urdf_xml)
    for name in robot.joint_names:
        eff = efforts[name]
        joints[name].armature = max(joints[name].armature, ARMATURE_PER_NM * eff)
        spec.add_actuator(
            name=name,
            trntype=mj.mjtTrn.mjTRN_JOINT,
            target=name,
            ctrllimited=True,
            ctrlrange=[-eff, eff],
        )
    terrain.add_to(spec, friction, GROUND_CONTYPE, GROUND_CONAFFINITY, CONTACT_SOLREF)
    model = spec.compile()
    return _index(robot, model, terrain, friction, efforts)


def _imu_body(spec: Any, base: Any) -> Any:
    """The link named like an IMU rigidly attached to the base, else the base itself."""
    stack = [base]
    while stack:
        body = stack.pop()
        if "imu" in body.name.lower():
            return body
        stack.extend(b for b in body.bodies if not b.joints)
    return base


def _index(
    robot: SimRobot, model: Any, terrain: Terrain, friction: float, efforts: dict[str, float]
) -> SimModel:
    mj = require_mujoco()

    def oid(kind: Any, name: str) -> int:
        return int(mj.mj_name2id(model, kind, name))

    jid = [oid(mj.mjtObj.mjOBJ_JOINT, j) for j in robot.joint_names]
    foot_body = np.array([oid(mj.mjtObj.mjOBJ_BODY, f) for f in robot.feet], dtype=int)
    body_foot = np.full(model.nbody, -1, dtype=int)
    body_foot[0] = -2
    for b in range(1, model.nbody):
        a = b
        while a > 0 and body_foot[b] == -1:
            hits = np.flatnonzero(foot_body == a)
            if hits.size:
                body_foot[b] = int(hits[0])
            a = int(model.body_parentid[a])
    dof_of_joint = {int(model.jnt_dofadr[j]): i for i, j in enumerate(jid)}
    legs = []
    for fb in foot_body:
        chain, b = [], int(fb)
        while b > 0:
            for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
                idx = dof_of_joint.get(int(model.jnt_dofadr[j]))
                if idx is not None:
                    chain.append(idx)
            b = int(model.body_parentid[b])
        legs.append(np.array(sorted(chain), dtype=int))
    acc = oid(mj.mjtObj.mjOBJ_SENSOR, "imu_acc")
    gyro = oid(mj.mjtObj.mjOBJ_SENSOR, "imu_gyro")
    root_body = int(model.jnt_bodyid[oid(mj.mjtObj.mjOBJ_JOINT, "root")])
    return SimModel(
        robot=robot,
        model=model,
        terrain=terrain,
        friction=friction,
        qadr=np.array([model.jnt_qposadr[j] for j in jid], dtype=int),
        dadr=np.array([model.jnt_dofadr[j] for j in jid], dtype=int),
        effort=np.array([efforts[j] for j in robot.joint_names]),
        lower=np.array([model.jnt_range[j][0] if model.jnt_limited[j] else -np.inf for j in jid]),
        upper=np.array([model.jnt_range[j][1] if model.jnt_limited[j] else np.inf for j in jid]),
        foot_body=foot_body,
        foot_site=np.array([oid(mj.mjtObj.mjOBJ_SITE, f"foot:{f}") for f in robot.feet], dtype=int),
        body_foot=body_foot,
        imu_site=oid(mj.mjtObj.mjOBJ_SITE, "imu"),
        acc_adr=int(model.sensor_adr[acc]),
        gyro_adr=int(model.sensor_adr[gyro]),
        base_body=oid(mj.mjtObj.mjOBJ_BODY, robot.base),
        root_body=root_body,
        mass=float(model.body_subtreemass[root_body]),
        leg_joints=tuple(legs),
    )

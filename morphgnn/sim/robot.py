"""The robot facts a simulation needs: URDF text, actuated joints, feet and base, by name."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..errors import MorphGNNError, RobotSpecError

__all__ = ["SimRobot", "resolve_robot"]


@dataclass(frozen=True)
class SimRobot:
    """What the simulator reads from a robot of the catalogue.

    Args:
        name (str): the registry name (``"a1"``).
        urdf_xml (str): the processed URDF text (xacro already expanded).
        joint_names (tuple[str, ...]): actuated joints, in the robot's (graph) order.
        feet (tuple[str, ...]): foot / end-effector link names, in graph order.
        base (str): the base link name.
        imu (str, optional): the link carrying the IMU (default: ``None``: a link named like
            an IMU fixed to the base, else the base).
        legs (tuple[str, ...], optional): a name per foot (``FL``, ``left_leg``, ``left_arm``)
            (default: ``()``: the foot names are used).
        kind (str, optional): ``quadruped``, ``biped``, ``humanoid``, ... (default: ``""``:
            guessed from the number of feet).
    """

    name: str
    urdf_xml: str
    joint_names: tuple[str, ...]
    feet: tuple[str, ...]
    base: str
    imu: str | None = None
    legs: tuple[str, ...] = ()
    kind: str = ""

    @property
    def leg_names(self) -> tuple[str, ...]:
        """A name per foot: ``legs`` when given, else the foot link names."""
        return self.legs if len(self.legs) == len(self.feet) else self.feet

    @property
    def body_kind(self) -> str:
        """``kind``, or ``quadruped`` for four feet and ``biped`` otherwise."""
        if self.kind:
            return self.kind
        return "quadruped" if len(self.feet) == 4 else "biped"


def _example_robot_data(rel: str) -> Path:
    from importlib import metadata

    dist = metadata.distribution("example-robot-data")
    return Path(str(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{rel}")))


def _legs(prefixes: tuple[str, ...], parts: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(f"{p}_{j}_joint" for p in prefixes for j in parts)


def _fallback(name: str) -> SimRobot | None:
    """Built-in facts for the robots the simulator is tested on, used when the catalogue cannot
    be loaded (``morphgnn.load_robot`` unavailable)."""
    legs = ("FR", "FL", "RR", "RL")
    if name == "mini_cheetah":
        import xacro

        path = (
            Path(__file__).resolve().parents[2]
            / "robots/mini_cheetah_description/urdf/mini_cheetah.urdf.xacro"
        )
        xml = xacro.process_file(str(path)).toxml()
        joints = _legs(legs, ("abad", "hip", "knee"))
        return SimRobot(
            name,
            xml,
            joints,
            tuple(f"{p}_foot" for p in legs),
            "body",
            "imu_link",
            legs,
            "quadruped",
        )
    if name == "a1":
        xml = _example_robot_data("a1_description/urdf/a1.urdf").read_text()
        joints = _legs(legs, ("hip", "thigh", "calf"))
        return SimRobot(
            name, xml, joints, tuple(f"{p}_foot" for p in legs), "base", None, legs, "quadruped"
        )
    if name == "g1":
        xml = _example_robot_data("g1_description/urdf/g1_29dof_rev_1_0.urdf").read_text()
        feet = (
            "left_ankle_roll_link",
            "right_ankle_roll_link",
            "left_rubber_hand",
            "right_rubber_hand",
        )
        return SimRobot(
            name,
            xml,
            (),
            feet,
            "pelvis",
            None,
            ("left_leg", "right_leg", "left_arm", "right_arm"),
            "humanoid",
        )
    return None


def resolve_robot(robot: Any) -> SimRobot:
    """Turn a registry name, a ``Robot`` (from :func:`morphgnn.load_robot`) or a
    :class:`SimRobot` into a :class:`SimRobot`.

    Raises:
        RobotSpecError: the robot is unknown or lacks the facts a simulation needs.
    """
    if isinstance(robot, SimRobot):
        return robot
    if isinstance(robot, str):
        loaded = None
        try:
            import morphgnn

            load = getattr(morphgnn, "load_robot", None)
        except ImportError:  # pragma: no cover
            load = None
        fallback = _fallback(robot)
        if load is None:
            if fallback is None:
                raise RobotSpecError(
                    f"robot '{robot}': the robot catalogue (morphgnn.load_robot) is not "
                    "available; pass a Robot or SimRobot instead"
                )
            return _complete(fallback)
        try:
            loaded = load(robot)
        except MorphGNNError:
            if fallback is None:
                raise
            return _complete(fallback)
        robot = loaded
    try:
        sim = SimRobot(
            name=str(robot.name),
            urdf_xml=str(robot.urdf_xml),
            joint_names=tuple(robot.joint_names),
            feet=tuple(robot.feet),
            base=str(robot.base),
            imu=getattr(robot, "imu", None),
            legs=tuple(getattr(robot, "legs", None) or ()),
            kind=str(getattr(robot, "kind", "") or ""),
        )
    except AttributeError as exc:
        raise RobotSpecError(
            f"{robot!r} is not a robot: it lacks '{exc.name}'; pass a registry name or the "
            "result of morphgnn.load_robot"
        ) from None
    return _complete(sim)


def _complete(robot: SimRobot) -> SimRobot:
    """Fill an empty joint list with every non-fixed joint of the description."""
    if robot.joint_names:
        return robot
    from lxml import etree

    root = etree.fromstring(robot.urdf_xml.encode())
    joints = tuple(
        j.get("name")
        for j in root.iter("joint")
        if j.get("type") in ("revolute", "continuous", "prismatic") and j.find("mimic") is None
    )
    return replace(robot, joint_names=joints)

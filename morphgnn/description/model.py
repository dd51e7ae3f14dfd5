"""The parsed kinematic structure of a robot description (immutable)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

__all__ = ["Inertial", "Link", "Joint", "Description", "ACTUATED_TYPES"]

#: Joint types that carry an actuator (a graph node), unless they mimic another joint.
ACTUATED_TYPES = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class Inertial:
    """Mass properties of a link, expressed in the link frame.

    Attributes:
        mass (float): kg.
        com (tuple[float, float, float]): centre of mass in the link frame, m.
        inertia (tuple[float, ...]): 3x3 rotational inertia about the COM, in link-frame axes,
            row-major, kg m^2.
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, ...]

    def matrix(self) -> np.ndarray:
        """The 3x3 inertia matrix."""
        return np.asarray(self.inertia, dtype=float).reshape(3, 3)


@dataclass(frozen=True)
class Link:
    """A rigid body of the description."""

    name: str
    inertial: Inertial | None = None
    has_geometry: bool = False


@dataclass(frozen=True)
class Joint:
    """A joint of the description.

    Attributes:
        name (str): joint name.
        type (str): ``revolute``, ``continuous``, ``prismatic``, ``fixed``, ``floating`` or
            ``planar``.
        parent (str): parent link.
        child (str): child link.
        origin (tuple[float, ...]): 4x4 transform parent -> joint frame, row-major.
        axis (tuple[float, float, float]): joint axis in the joint frame.
        mimic (str | None): the leader joint if this joint mimics another.
        lower, upper, effort, velocity (float | None): limits from ``<limit>``.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: tuple[float, ...]
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    mimic: str | None = None
    lower: float | None = None
    upper: float | None = None
    effort: float | None = None
    velocity: float | None = None

    @property
    def actuated(self) -> bool:
        """True for a revolute, continuous or prismatic joint that mimics no other joint."""
        return self.type in ACTUATED_TYPES and self.mimic is None

    def transform(self) -> np.ndarray:
        """The 4x4 parent -> joint transform."""
        return np.asarray(self.origin, dtype=float).reshape(4, 4)


@dataclass(frozen=True, eq=False)
class Description:
    """A parsed robot description: links, joints and the tree between them.

    Attributes:
        name (str): the ``<robot name>``.
        source (str): the file it was read from.
        links (Mapping[str, Link]): links by name, in file order.
        joints (tuple[Joint, ...]): joints in file order.
        root (str): the root link (the only link that is no joint's child).
        xml (str): the URDF text (xacro expanded), for Pinocchio, MuJoCo and
            pytorch-kinematics.
    """

    name: str
    source: str
    links: Mapping[str, Link]
    joints: tuple[Joint, ...]
    root: str
    xml: str = field(repr=False)

    def __post_init__(self) -> None:
        by_name = {j.name: j for j in self.joints}
        parent = {j.child: j for j in self.joints}
        children: dict[str, list[Joint]] = {name: [] for name in self.links}
        for j in self.joints:
            children[j.parent].append(j)
        object.__setattr__(self, "_by_name", by_name)
        object.__setattr__(self, "_parent", parent)
        object.__setattr__(self, "_children", {k: tuple(v) for k, v in children.items()})

    def joint(self, name: str) -> Joint:
        """The joint called ``name``."""
        return self._by_name[name]

    def has_joint(self, name: str) -> bool:
        return name in self._by_name

    def parent_joint(self, link: str) -> Joint | None:
        """The joint whose child is ``link`` (``None`` for the root)."""
        return self._parent.get(link)

    def child_joints(self, link: str) -> tuple[Joint, ...]:
        """Joints whose parent is ``link``, in file order."""
        return self._children.get(link, ())

    @property
    def actuated_joints(self) -> tuple[Joint, ...]:
        """Actuated joints (not mimic), in file order."""
        return tuple(j for j in self.joints if j.actuated)

    def subtree_links(self, link: str) -> list[str]:
        """``link`` and every link below it, depth first in file order."""
        out, stack = [], [link]
        while stack:
            cur = stack.pop()
            out.append(cur)
            stack.extend(j.child for j in reversed(self.child_joints(cur)))
        return out

    def transform_to(self, link: str, ancestor: str) -> np.ndarray:
        """4x4 pose of ``link`` in the frame of ``ancestor`` at zero joint positions."""
        pose = np.eye(4)
        cur = link
        while cur != ancestor:
            joint = self.parent_joint(cur)
            if joint is None:
                raise KeyError(f"{ancestor} is not an ancestor of {link}")
            pose = joint.transform() @ pose
            cur = joint.parent
        return pose

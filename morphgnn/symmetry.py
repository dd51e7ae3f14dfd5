r"""The left/right mirror of a robot (its sagittal reflection, the group :math:`\mathcal{C}_2`).

The mirror is derived from the robot description, never written per dataset. With the
reflection :math:`\mathbf{M} = \mathrm{diag}(1, -1, 1)` across the base frame's x-z plane:

- every joint and foot is paired with its mirror image: by geometry first (the joint whose origin
  in the base frame, at zero joint positions, is :math:`\mathbf{M}\mathbf{p}` and whose axis is
  parallel to :math:`\mathbf{M}\mathbf{a}`), by name otherwise (``FL`` / ``FR``, ``left_`` /
  ``right_``, ``l_`` / ``r_``, ``LHip`` / ``RHip``); a joint on the plane pairs with itself;
- a revolute joint's angle keeps its sign if the partner's axis is :math:`-\mathbf{M}\mathbf{a}`
  and flips it if the partner's axis is :math:`\mathbf{M}\mathbf{a}` (a reflection maps a rotation
  about :math:`\mathbf{a}` by :math:`\theta` to one about :math:`-\mathbf{M}\mathbf{a}` by
  :math:`\theta`); prismatic joints the other way round;
- vectors map as :math:`(x, -y, z)` (``imu_acc``, ``foot_pos``, ``foot_vel``, ``grf``,
  ``base_pos``, ``base_vel``), pseudo-vectors as :math:`(-x, y, -z)` (``imu_omega``), the base quaternion
  :math:`(x, y, z, w)` as :math:`(-x, y, -z, w)` (:math:`\mathbf{R} \mapsto \mathbf{M R M}`), and
  per-foot channels move to the partner foot. World-frame channels are reflected across the world
  x-z plane, which together with ``base_quat`` is an exact symmetry of the whole recording.

Every mirrored array is a signed permutation of its columns, :class:`SignedPermutation`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import torch

from .errors import DataError, DescriptionError
from .registry import closest

__all__ = ["SignedPermutation", "Mirror", "MirrorAugment", "CHANNEL_KINDS", "REFLECTION",
           "swap_side"]

#: The reflection across the sagittal (x-z) plane of the base frame.
REFLECTION = np.diag([1.0, -1.0, 1.0])
_AXES = ("x", "y", "z")
_VECTOR = {"x": 1.0, "y": -1.0, "z": 1.0}
_PSEUDO = {"x": -1.0, "y": 1.0, "z": -1.0}
_QUAT = {"x": -1.0, "y": 1.0, "z": -1.0, "w": 1.0}
_AXIS_TOL = 1e-5

#: How each standard channel transforms: ``joint`` (columns are joint names), ``foot`` (columns
#: are foot names, ``<foot>.x`` etc. for vectors), ``vector``, ``pseudovector``, ``quaternion``
#: (columns ``x y z w``) or ``invariant``.
CHANNEL_KINDS: Mapping[str, str] = MappingProxyType({
    "time": "invariant",
    "q": "joint", "qd": "joint", "qdd": "joint", "tau": "joint",
    "imu_acc": "vector", "imu_omega": "pseudovector",
    "foot_pos": "foot", "foot_vel": "foot", "grf": "foot", "contact": "foot",
    "base_pos": "vector", "base_vel": "vector", "base_quat": "quaternion",
})


@dataclass(frozen=True)
class SignedPermutation:
    r"""A signed permutation of the last axis: :math:`y_i = s_i \, x_{\pi(i)}`.

    As a matrix :math:`\mathbf{G}` (``y = G x``), :math:`G_{i, \pi(i)} = s_i`.

    Args:
        index (Sequence[int]): :math:`\pi`, the source column of every output column.
        sign (Sequence[float]): :math:`s`, one of :math:`\pm 1` per output column.
    """

    index: tuple[int, ...]
    sign: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", tuple(int(i) for i in self.index))
        object.__setattr__(self, "sign", tuple(float(s) for s in self.sign))
        n = len(self.index)
        if len(self.sign) != n or sorted(self.index) != list(range(n)) or \
                set(self.sign) - {1.0, -1.0}:
            raise DataError(f"signed permutation: index {self.index} is not a permutation of "
                            f"0..{n - 1} with one sign of +-1 each (signs {self.sign})")

    @property
    def size(self) -> int:
        return len(self.index)

    @property
    def trace(self) -> float:
        """Sum of the signs of the fixed columns (the character of the group element)."""
        return float(sum(s for i, (j, s) in enumerate(zip(self.index, self.sign)) if i == j))

    def is_involution(self) -> bool:
        """Whether applying it twice is the identity."""
        return all(self.index[j] == i and self.sign[i] * self.sign[j] == 1.0
                   for i, j in enumerate(self.index))

    def matrix(self) -> np.ndarray:
        """The matrix :math:`\\mathbf{G}` (``y = G x``)."""
        g = np.zeros((self.size, self.size))
        g[np.arange(self.size), self.index] = self.sign
        return g

    def apply(self, x: Any, dim: int = -1) -> Any:
        """Apply to a numpy array or tensor along ``dim``."""
        if x.shape[dim] != self.size:
            raise DataError(f"signed permutation of {self.size} columns applied to an array with "
                            f"{x.shape[dim]} along dim {dim} (shape {tuple(x.shape)})")
        shape = [1] * x.ndim
        shape[dim] = self.size
        signed = any(s < 0 for s in self.sign)  # labels keep their dtype when nothing flips
        if isinstance(x, torch.Tensor):
            out = x.index_select(dim, torch.tensor(self.index, device=x.device))
            if not signed:
                return out
            return out * torch.tensor(self.sign, dtype=x.dtype, device=x.device).view(shape)
        out = np.take(np.asarray(x), self.index, axis=dim)
        return out * np.asarray(self.sign).reshape(shape) if signed else out

    @classmethod
    def identity(cls, n: int) -> SignedPermutation:
        return cls(tuple(range(n)), (1.0,) * n)


# -- names -------------------------------------------------------------------------------------
_CODES = {"fl": "fr", "rl": "rr", "hl": "hr", "bl": "br", "ml": "mr",
          "lf": "rf", "lh": "rh", "lm": "rm", "lb": "rb", "l": "r", "left": "right"}
_CODES.update({v: k for k, v in list(_CODES.items())})
_CAMEL = re.compile(r"^(L|R|Left|Right)(?=[A-Z0-9])")


def _same_case(word: str, like: str) -> str:
    if like.isupper():
        return word.upper()
    if like[:1].isupper():
        return word[:1].upper() + word[1:]
    return word


def swap_side(name: str) -> str | None:
    """``name`` with its left/right marks swapped, or ``None`` if it has none.

    Tokens are split at ``_ - . /`` and spaces; ``FL``/``FR``, ``RL``/``RR``, ``LF``/``RF``,
    ``LH``/``RH``, ``l``/``r`` and ``left``/``right`` (any case) swap, as does a camel-case
    prefix (``LHipPitch`` -> ``RHipPitch``).
    """
    parts = re.split(r"([_\-./ ])", name)
    swapped = 0
    for i, tok in enumerate(parts):
        low = tok.lower()
        if low in _CODES:
            parts[i] = _same_case(_CODES[low], tok)
            swapped += 1
        elif _CAMEL.match(tok):
            head = _CAMEL.match(tok).group(1)
            other = {"L": "R", "R": "L", "Left": "Right", "Right": "Left"}[head]
            parts[i] = other + tok[len(head):]
            swapped += 1
    return "".join(parts) if swapped else None


# -- geometry ----------------------------------------------------------------------------------
def _poses(description: Any, base: str) -> dict[str, np.ndarray]:
    """Every link's 4x4 pose in the frame of ``base`` at zero joint positions."""
    root = description.root
    world = {root: np.eye(4)}
    for link in description.subtree_links(root):
        joint = description.parent_joint(link)
        if joint is not None:
            world[link] = world[joint.parent] @ joint.transform()
    inv = np.linalg.inv(world[base])
    return {link: inv @ pose for link, pose in world.items()}


def _geometry_pairs(points: np.ndarray, axes: np.ndarray | None, types: Sequence[str],
                    tol: float) -> list[int | None]:
    """For each point the unique other point at its mirror image (mutual pairs only)."""
    target = points @ REFLECTION
    partner: list[int | None] = []
    for i in range(len(points)):
        near = np.linalg.norm(points - target[i], axis=1) < tol
        if axes is not None:
            near &= np.abs(axes @ (REFLECTION @ axes[i])) > 1.0 - _AXIS_TOL
        cand = [k for k in np.flatnonzero(near) if types[k] == types[i]]
        partner.append(int(cand[0]) if len(cand) == 1 else None)
    return [p if p is not None and partner[p] == i else None for i, p in enumerate(partner)]


def _name_pairs(names: Sequence[str], partner: list[int | None],
                aliases: Sequence[str] | None = None) -> list[int | None]:
    """Fill the unpaired entries of ``partner`` by swapping left/right marks in the names."""
    out = list(partner)
    for labels in (names, aliases) if aliases is not None else (names,):
        index = {n: i for i, n in enumerate(labels)}
        for i, name in enumerate(labels):
            other = index.get(swap_side(name) or "")
            if out[i] is None and other is not None and out[other] in (None, i):
                out[i], out[other] = other, i
    return out


def _joint_sign(kind: str, axis: np.ndarray, partner_axis: np.ndarray) -> float | None:
    d = float(partner_axis @ (REFLECTION @ axis))
    if abs(abs(d) - 1.0) > _AXIS_TOL:
        return None
    flip = d > 0  # the partner turns about M a: the angle changes sign
    return (1.0 if flip else -1.0) if kind == "prismatic" else (-1.0 if flip else 1.0)


def _ancestor_joints(description: Any, link: str, joints: set[str]) -> set[str]:
    out, joint = set(), description.parent_joint(link)
    while joint is not None:
        if joint.name in joints:
            out.add(joint.name)
        joint = description.parent_joint(joint.parent)
    return out


# -- the mirror --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Mirror:
    r"""The sagittal mirror of a robot: paired joints (with angle signs) and paired feet.

    Build it with :meth:`from_robot`. Mirroring is an involution: applying it twice gives the
    input back. Channel columns follow the standard recording layout (joint columns are joint
    names, foot vector columns ``<foot>.x``, IMU columns ``x y z``, see :data:`CHANNEL_KINDS`).

    Args:
        robot (str): the robot's name.
        joints (Sequence[str]): the actuated joints, in the robot's order.
        feet (Sequence[str]): the feet, in the robot's order.
        joint_permutation (SignedPermutation): mirrored joint values,
            :math:`q'_i = s_i\, q_{\pi(i)}`.
        foot_permutation (SignedPermutation): mirrored per-foot values (all signs :math:`+1`).
        method (str, optional): how the pairs were found: ``geometry``, ``names`` or
            ``geometry+names`` (default: ``"geometry"``).
    """

    robot: str
    joints: tuple[str, ...]
    feet: tuple[str, ...]
    joint_permutation: SignedPermutation
    foot_permutation: SignedPermutation
    method: str = "geometry"

    def __post_init__(self) -> None:
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "feet", tuple(self.feet))
        jp, fp = self.joint_permutation, self.foot_permutation
        if jp.size != len(self.joints) or fp.size != len(self.feet):
            raise DataError(f"mirror of {self.robot}: permutations of {jp.size} joints and "
                            f"{fp.size} feet for {len(self.joints)} joints, {len(self.feet)} feet")
        if not (jp.is_involution() and fp.is_involution()) or set(fp.sign) - {1.0}:
            raise DataError(f"mirror of {self.robot}: the joint and foot permutations must be "
                            "involutions, the foot signs +1")
        object.__setattr__(self, "_joint", {n: i for i, n in enumerate(self.joints)})
        object.__setattr__(self, "_foot", {n: i for i, n in enumerate(self.feet)})

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def from_robot(cls, robot: Any, *, tol: float = 1e-4) -> Mirror:
        """The mirror of a :class:`~morphgnn.Robot` (see :meth:`from_description`)."""
        return cls.from_description(robot.description, robot.base, robot.joint_names,
                                    robot.feet, legs=getattr(robot, "legs", None),
                                    name=robot.name, tol=tol)

    @classmethod
    def from_description(cls, description: Any, base: str, joints: Sequence[str],
                         feet: Sequence[str], *, legs: Sequence[str] | None = None,
                         name: str | None = None, tol: float = 1e-4) -> Mirror:
        """Pair the joints and feet of a parsed description by geometry, then by name.

        Args:
            description (Description): the parsed description (``root``, ``joint(name)``,
                ``parent_joint(link)``, ``subtree_links(link)``; joint ``origin``, ``axis``).
            base (str): the base link, whose x-z plane is the plane of symmetry.
            joints (Sequence[str]): actuated joints, in the robot's order.
            feet (Sequence[str]): foot links, in the robot's order.
            legs (Sequence[str], optional): a leg name per foot, tried when foot names carry no
                side (default: ``None``).
            name (str, optional): the robot's name, for messages (default: the description's).
            tol (float, optional): distance (m) under which two points are mirror images
                (default: ``1e-4``).

        Raises:
            DescriptionError: a joint or foot has no mirror image, or a partner's axis is not
                the mirror image of the joint's axis.
        """
        name = name or getattr(description, "name", "robot")
        poses = _poses(description, base)
        parsed = [description.joint(j) for j in joints]
        frames = [poses[j.parent] @ j.transform() for j in parsed]
        jpos = np.array([f[:3, 3] for f in frames]).reshape(-1, 3)
        jaxis = np.array([f[:3, :3] @ np.asarray(j.axis, float) / np.linalg.norm(j.axis)
                          for f, j in zip(frames, parsed)]).reshape(-1, 3)
        kinds = ["prismatic" if j.type == "prismatic" else "revolute" for j in parsed]
        fpos = np.array([poses[f][:3, 3] for f in feet]).reshape(-1, 3)
        jgeo = _geometry_pairs(jpos, jaxis, kinds, tol)
        fgeo = _geometry_pairs(fpos, None, ["foot"] * len(feet), tol)
        jpair, fpair = _name_pairs(joints, jgeo), _name_pairs(feet, fgeo, legs)
        problems = [f"joint '{j}' (at {np.round(jpos[i], 4).tolist()}) has no mirror image at "
                    f"{np.round(REFLECTION @ jpos[i], 4).tolist()} nor a left/right name"
                    for i, j in enumerate(joints) if jpair[i] is None]
        problems += [f"foot '{f}' has no mirror image nor a left/right name"
                     for i, f in enumerate(feet) if fpair[i] is None]
        signs = []
        for i, j in enumerate(joints):
            s = None if jpair[i] is None else _joint_sign(kinds[i], jaxis[i], jaxis[jpair[i]])
            if s is None and jpair[i] is not None:
                problems.append(f"joint '{joints[jpair[i]]}' axis {np.round(jaxis[jpair[i]], 4)}"
                                f" is not the mirror image of '{j}' axis {np.round(jaxis[i], 4)}")
            signs.append(s)
        if not problems:
            problems = cls._check_legs(description, joints, feet, jpair, fpair)
        if problems:
            source = getattr(description, "source", name)
            raise DescriptionError(f"{source}: {name} has no left/right mirror: "
                                   + "; ".join(problems))
        found = (jpair == jgeo and fpair == fgeo, jgeo.count(None) + fgeo.count(None)
                 == len(joints) + len(feet))
        method = "geometry" if found[0] else "names" if found[1] else "geometry+names"
        return cls(name, tuple(joints), tuple(feet), SignedPermutation(jpair, signs),
                   SignedPermutation(fpair, (1.0,) * len(feet)), method)

    @staticmethod
    def _check_legs(description: Any, joints: Sequence[str], feet: Sequence[str],
                    jpair: list, fpair: list) -> list[str]:
        """Each foot's chain of joints must map onto its partner's chain."""
        names = set(joints)
        index = {j: i for i, j in enumerate(joints)}
        problems = []
        for i, foot in enumerate(feet):
            chain = _ancestor_joints(description, foot, names)
            image = {joints[jpair[index[j]]] for j in chain}
            if image != _ancestor_joints(description, feet[fpair[i]], names):
                problems.append(f"the joints above foot '{foot}' do not mirror onto those above "
                                f"'{feet[fpair[i]]}'")
        return problems

    # -- pairs ----------------------------------------------------------------------------------
    def joint_partner(self, joint: str) -> str:
        """The joint that ``joint`` mirrors onto."""
        return self.joints[self.joint_permutation.index[self._index("joint", joint)]]

    def joint_sign(self, joint: str) -> float:
        """:math:`+1` if the mirrored angle keeps its sign, :math:`-1` if it flips."""
        return self.joint_permutation.sign[self._index("joint", joint)]

    def foot_partner(self, foot: str) -> str:
        """The foot that ``foot`` mirrors onto."""
        return self.feet[self.foot_permutation.index[self._index("foot", foot)]]

    def pairs(self) -> dict[str, tuple[str, float]]:
        """Every joint and foot -> (its partner, the sign of its value)."""
        out = {j: (self.joint_partner(j), self.joint_sign(j)) for j in self.joints}
        out.update({f: (self.foot_partner(f), 1.0) for f in self.feet})
        return out

    def _index(self, what: str, name: str) -> int:
        table = self._joint if what == "joint" else self._foot
        if name not in table:
            raise DataError(f"mirror of {self.robot}: '{name}' is not a {what}"
                            f"{closest(name, tuple(table))}; {what}s: {', '.join(table)}")
        return table[name]

    # -- columns --------------------------------------------------------------------------------
    def mirror_column(self, channel: str, column: str, kind: str | None = None) -> tuple[str, float]:
        """``(source column, sign)``: the mirrored value of ``column`` is ``sign`` times the
        value of ``source column`` of the same channel.

        Args:
            channel (str): the channel (``q``, ``imu_acc``, ``grf``, ...).
            column (str): the column (a joint name, ``x``, ``FR_foot.z``, ...).
            kind (str, optional): how the channel transforms, for channels outside
                :data:`CHANNEL_KINDS` (default: ``None``).
        """
        kind = kind or CHANNEL_KINDS.get(channel)
        table = {"vector": _VECTOR, "pseudovector": _PSEUDO, "quaternion": _QUAT}.get(kind or "")
        if kind == "joint":
            i = self._index("joint", column)
            return self.joints[self.joint_permutation.index[i]], self.joint_permutation.sign[i]
        if kind == "foot":
            foot, dot, axis = column.rpartition(".")
            if column in self._foot or not dot or axis not in _AXES:
                return self.foot_partner(column), 1.0
            return f"{self.foot_partner(foot)}.{axis}", _VECTOR[axis]
        if table is not None and column in table:
            return column, table[column]
        if kind == "invariant":
            return column, 1.0
        if kind is None:
            raise DataError(f"mirror of {self.robot}: channel '{channel}' has no known mirror "
                            f"rule{closest(channel, tuple(CHANNEL_KINDS))}; pass its kind "
                            f"(one of joint, foot, vector, pseudovector, quaternion, invariant)")
        raise DataError(f"mirror of {self.robot}: channel '{channel}' ({kind}) has no column "
                        f"'{column}'; expected one of {', '.join(table or ())}")

    def columns(self, channel: str, kind: str | None = None) -> tuple[str, ...]:
        """The standard column names of ``channel`` for this robot."""
        kind = kind or CHANNEL_KINDS.get(channel)
        if kind == "joint":
            return self.joints
        if kind == "foot":
            if channel == "contact":
                return self.feet
            return tuple(f"{f}.{a}" for f in self.feet for a in _AXES)
        if kind == "quaternion":
            return tuple(_QUAT)
        if kind in ("vector", "pseudovector"):
            return _AXES
        if kind == "invariant":
            return (channel,)
        raise DataError(f"mirror of {self.robot}: channel '{channel}' has no known mirror rule"
                        f"{closest(channel, tuple(CHANNEL_KINDS))}; pass its kind")

    def permutation(self, columns: Iterable[tuple[str, str]],
                    kinds: Mapping[str, str] | None = None) -> SignedPermutation:
        """The signed permutation that mirrors a flat layout of ``(channel, column)`` pairs.

        Use it for the sample vector of a window (``SensorLayout.columns``) or for labels
        (``SensorLayout.label_columns``). Every column's mirror image must be in the layout.
        """
        columns = [tuple(c) for c in columns]
        kinds = dict(kinds or {})
        pos = {c: i for i, c in enumerate(columns)}
        index, sign, missing = [], [], []
        for ch, col in columns:
            src, s = self.mirror_column(ch, col, kinds.get(ch))
            if (ch, src) not in pos:
                missing.append(f"{ch}[{src}] (image of {ch}[{col}])")
                continue
            index.append(pos[(ch, src)])
            sign.append(s)
        if missing:
            raise DataError(f"mirror of {self.robot}: the layout lacks the mirror image of some "
                            f"columns: {', '.join(missing)}; add them or drop their partners")
        return SignedPermutation(index, sign)

    def channel_permutation(self, channel: str, columns: Sequence[str] | None = None,
                            kind: str | None = None) -> SignedPermutation:
        """The signed permutation of one channel's columns (standard columns by default)."""
        cols = self.columns(channel, kind) if columns is None else columns
        return self.permutation([(channel, c) for c in cols], {channel: kind} if kind else None)

    def apply(self, channels: Any, columns: Mapping[str, Sequence[str]] | None = None,
              kinds: Mapping[str, str] | None = None) -> Any:
        """Mirror named channels: a mapping ``{name: array [..., k]}`` or a ``Recording``.

        Args:
            channels (Mapping or Recording): the channels (numpy arrays or tensors); a
                :class:`~morphgnn.data.Recording` is mirrored into a new recording.
            columns (Mapping[str, Sequence[str]], optional): column names per channel (default:
                a recording's own, else the standard columns).
            kinds (Mapping[str, str], optional): mirror rules of non-standard channels
                (default: ``None``).
        """
        if hasattr(channels, "with_channels") and hasattr(channels, "columns"):
            cols = channels.columns
            out = self.apply(channels.channels, cols, kinds)
            return channels.with_channels(out, {c: cols[c] for c in out if c in cols})
        columns, kinds = dict(columns or {}), dict(kinds or {})
        out = {}
        for name, arr in channels.items():
            if (kinds.get(name) or CHANNEL_KINDS.get(name)) == "invariant" and arr.ndim == 1:
                out[name] = arr
                continue
            perm = self.channel_permutation(name, columns.get(name), kinds.get(name))
            out[name] = perm.apply(arr)
        return out


class MirrorAugment:
    r"""Mirror training samples at random: the data augmentation of CNN-aug.

    Each sample of a batch is replaced by its mirror image with probability ``p``
    (``mode="random"``, the default), which matches in expectation training on the data set plus
    its mirrored copy; ``per_batch=True`` mirrors the whole batch at once with probability ``p``
    (what MorphoSymm's data loader does); ``mode="append"`` returns the batch followed by its
    mirrored copy (twice the batch size).

    .. math::
        (\mathbf{X}, \mathbf{y}) \mapsto (\mathbf{X} \mathbf{G}_x^\top, \mathbf{y}\,
        \mathbf{G}_y^\top) \quad \text{with probability } p

    Args:
        mirror (Mirror): the robot's mirror.
        columns (Sequence[tuple[str, str]]): the sample vector's ``(channel, column)`` pairs.
        label_columns (Sequence[tuple[str, str]], optional): the label columns (default: the
            ``contact`` column of every foot).
        p (float, optional): the probability of mirroring (default: ``0.5``).
        mode (str, optional): ``"random"`` or ``"append"`` (default: ``"random"``).
        per_batch (bool, optional): one draw per batch instead of per sample
            (default: ``False``).
        generator (torch.Generator, optional): the random source (default: ``None``).

    Shapes:
        - **x:** :math:`(B, H, C)` or :math:`(B, C)`
        - **y:** :math:`(B, L)`
        - **output:** the same shapes (:math:`2B` rows with ``mode="append"``)
    """

    def __init__(self, mirror: Mirror, columns: Sequence[tuple[str, str]],
                 label_columns: Sequence[tuple[str, str]] | None = None, p: float = 0.5,
                 mode: str = "random", per_batch: bool = False,
                 generator: torch.Generator | None = None) -> None:
        if mode not in ("random", "append") or not 0.0 <= p <= 1.0:
            raise DataError(f"MirrorAugment: mode must be 'random' or 'append' and p in [0, 1]; "
                            f"found mode={mode!r}, p={p}")
        labels = label_columns or [("contact", f) for f in mirror.feet]
        self.x_perm = mirror.permutation(columns)
        self.y_perm = mirror.permutation(labels)
        self.p, self.mode, self.per_batch, self.generator = p, mode, per_batch, generator

    def __call__(self, x: torch.Tensor, y: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        gx, gy = self.x_perm.apply(x), self.y_perm.apply(y)
        if self.mode == "append":
            return torch.cat([x, gx]), torch.cat([y, gy])
        n = 1 if self.per_batch else x.shape[0]
        flip = torch.rand(n, generator=self.generator).to(x.device) < self.p
        fx = flip.view(-1, *([1] * (x.dim() - 1)))
        fy = flip.view(-1, *([1] * (y.dim() - 1)))
        return torch.where(fx, gx, x), torch.where(fy, gy, y)

    def __repr__(self) -> str:
        return f"MirrorAugment(p={self.p}, mode={self.mode!r}, per_batch={self.per_batch})"

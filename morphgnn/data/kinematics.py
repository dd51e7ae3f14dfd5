r"""Foot positions and velocities by forward kinematics, for recordings that lack them.

For every foot :math:`l` with the serial chain from the base link, positions and velocities are
expressed in the base frame:

.. math::
    \mathbf{p}_l = \mathrm{FK}_l(\mathbf{q})_{0:3, 3}, \qquad
    \mathbf{v}_l = \mathbf{J}_l(\mathbf{q})_{0:3, :}\, \dot{\mathbf{q}},

with :math:`\mathbf{J}_l` the chain's Jacobian in the base frame. The chain is parsed once from
the robot's URDF text (``pytorch-kinematics``); evaluation is batched over time.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import torch

from ..errors import DataError
from ..registry import closest
from .recording import Recording

__all__ = ["FootKinematics", "add_foot_features"]


class FootKinematics:
    r"""Batched forward kinematics of the feet of one robot, in its base frame.

    Args:
        urdf_xml (str): the robot's URDF text (xacro already expanded).
        base (str): the base link (the frame results are expressed in).
        feet (Sequence[str]): foot / end-effector link names, in output order.
        dtype (torch.dtype, optional): evaluation precision (default: ``torch.float64``).

    Shapes:
        - **q, qd:** :math:`(T, n_q)`, columns in :attr:`joint_names` order
        - **output positions, velocities:** :math:`(T, n_{feet}, 3)`
    """

    def __init__(
        self, urdf_xml: str, base: str, feet: Sequence[str], dtype: torch.dtype = torch.float64
    ) -> None:
        try:
            import pytorch_kinematics as pk
        except ImportError:  # pragma: no cover - a hard dependency
            raise DataError(
                "forward kinematics needs pytorch-kinematics; pip install pytorch-kinematics"
            ) from None
        self.base = base
        self.feet = tuple(feet)
        self.dtype = dtype
        try:
            chain = pk.build_chain_from_urdf(urdf_xml)
        except Exception as exc:  # the parser raises assorted errors on bad URDF text
            raise DataError(f"forward kinematics: cannot parse the URDF ({exc})") from None
        frames = chain.get_frame_names(exclude_fixed=False)
        problems = [
            f"'{name}' is not a link of the URDF{closest(name, frames)}"
            for name in (base, *self.feet)
            if name not in frames
        ]
        if problems:
            raise DataError("forward kinematics: " + "; ".join(problems))
        self.chains = []
        names: list[str] = []
        for foot in self.feet:
            try:
                serial = pk.SerialChain(chain, foot, base).to(dtype=dtype)
            except Exception:
                raise DataError(
                    f"forward kinematics: foot '{foot}' does not hang below base '{base}'"
                ) from None
            joints = list(serial.get_joint_parameter_names())
            self.chains.append((serial, joints))
            names.extend(j for j in joints if j not in names)
        #: the joints the feet depend on, the column order :meth:`compute` expects.
        self.joint_names = tuple(names)
        self._cols = [
            torch.tensor([self.joint_names.index(j) for j in joints], dtype=torch.long)
            for _, joints in self.chains
        ]

    def compute(
        self,
        q: torch.Tensor | np.ndarray,
        qd: torch.Tensor | np.ndarray | None = None,
        chunk: int = 65536,
    ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Foot positions (and velocities if ``qd`` is given), ``[T, n_feet, 3]`` each."""
        q = torch.as_tensor(q, dtype=self.dtype)
        qd = None if qd is None else torch.as_tensor(qd, dtype=self.dtype)
        if q.ndim != 2 or q.shape[1] != len(self.joint_names):
            raise DataError(
                f"forward kinematics expects q [T, {len(self.joint_names)}], found {list(q.shape)}"
            )
        pos = torch.empty(q.shape[0], len(self.feet), 3, dtype=self.dtype)
        vel = None if qd is None else torch.empty_like(pos)
        for start in range(0, q.shape[0], chunk):
            sl = slice(start, start + chunk)
            for f, ((serial, _), cols) in enumerate(zip(self.chains, self._cols)):
                qs = q[sl][:, cols]
                pos[sl, f] = serial.forward_kinematics(qs).get_matrix()[:, :3, 3]
                if vel is not None:
                    jac = serial.jacobian(qs)[:, :3, :]
                    vel[sl, f] = (jac @ qd[sl][:, cols, None])[..., 0]
        return pos, vel

    def __call__(self, recording: Recording) -> Recording:
        """``recording`` with ``foot_pos`` and ``foot_vel`` channels added."""
        q = recording.select("q", self.joint_names)
        qd = recording.select("qd", self.joint_names) if "qd" in recording else None
        pos, vel = self.compute(q, qd)
        cols = [f"{foot}.{a}" for foot in self.feet for a in "xyz"]
        channels = {"foot_pos": pos.reshape(len(pos), -1).numpy()}
        columns = {"foot_pos": cols}
        if vel is not None:
            channels["foot_vel"] = vel.reshape(len(vel), -1).numpy()
            columns["foot_vel"] = cols
        return recording.with_channels(channels, columns)


def add_foot_features(
    recording: Recording,
    robot: Any = None,
    *,
    urdf_xml: str | None = None,
    base: str | None = None,
    feet: Sequence[str] | None = None,
    overwrite: bool = False,
) -> Recording:
    """Add ``foot_pos`` / ``foot_vel`` (base frame) computed from ``q`` / ``qd`` if missing.

    Args:
        recording (Recording): needs ``q`` (and ``qd`` for velocities), columns = joint names.
        robot (Robot, optional): gives ``urdf_xml``, ``base`` and ``feet`` (default: ``None``).
        urdf_xml, base, feet: override or replace what ``robot`` gives.
        overwrite (bool, optional): recompute channels that exist (default: ``False``).
    """
    if not overwrite and "foot_pos" in recording and "foot_vel" in recording:
        return recording
    urdf_xml = urdf_xml or getattr(robot, "urdf_xml", None)
    base = base or getattr(robot, "base", None)
    feet = feet or getattr(robot, "feet", None)
    if not urdf_xml or not base or not feet:
        raise DataError(
            f"{recording.source}: computing foot features needs the robot's URDF, base and feet "
            "(pass robot=morphgnn.load_robot(...))"
        )
    return FootKinematics(urdf_xml, base, feet)(recording)

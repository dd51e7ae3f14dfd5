r"""Force heads of end effectors: the 3-D contact force and the 6-D wrench (force and torque).

Per-point networks output :math:`k` values per decoded node (:math:`k = 3`: the force of the
scene on the end effector, world frame, N; :math:`k = 6`: force and torque, N and N m) and are
trained with the point-wise squared error of the vector,

.. math::
    \mathcal{L}(\hat{\mathbf f}, \mathbf f) = \sum_{i=1}^{n} \frac{1}{B} \sum_{b=1}^{B}
        \lVert \hat{\mathbf f}_{b,i} - \mathbf f_{b,i} \rVert^2,

the sum over the scored end effectors (``points``; ``reduction="mean"`` averages them), or, with
``loss="huber"``, a Huber loss of the error vector's length :math:`e = \lVert \hat{\mathbf f} -
\mathbf f \rVert`: :math:`e^2` up to ``delta`` and :math:`\delta (2e - \delta)` beyond (the same
value and slope at :math:`e = \delta`), so that the rare impact spikes of a stiff contact (a few
samples of hundreds of N, which no sensor history predicts) do not dominate the training. Being a
function of the vector's length, it is as invariant under rotations and reflections as the
squared error (equivariant networks keep their symmetry). The
labels are the recording's ``contact_force`` columns ``<ee>.x``, ``<ee>.y``, ``<ee>.z`` (what
the arm contact simulation records; sensor map ``standard_ee_force``), or a wrench's
``<ee>.fx`` ... ``<ee>.tz``. Metrics: :class:`~morphgnn.heads.metrics.VectorMetrics` (RMSE per
axis and of the magnitude, the angle error of the force's direction over samples whose true
force exceeds ``angle_threshold``).
"""

from __future__ import annotations

from typing import ClassVar, Mapping, Sequence

import torch
from torch import Tensor

from ..errors import ModelError
from .base import TaskHead
from .metrics import ANGLE_THRESHOLD, VectorMetrics

__all__ = ["ForceHead", "WrenchHead", "GRF3Head", "LOSSES"]

#: The losses of the force heads.
LOSSES = ("mse", "huber")


class ForceHead(TaskHead):
    r"""The 3-D contact force per end effector, world frame.

    Args:
        feet (Sequence[str]): every decoded node, in output and label order (set by morphgnn).
        groups (Sequence[str], optional): sample groups metrics are split by (default: ``None``).
        group_sets (Mapping[str, Sequence[str]], optional): named unions of groups
            (default: ``None``).
        reduction (str, optional): ``"sum"`` over end effectors or ``"mean"``
            (default: ``"sum"``).
        points (Sequence[str], optional): the end effectors that are scored (default: ``None``,
            all).
        angle_threshold (float, optional): smallest true force, N, whose direction is scored
            (default: :data:`~morphgnn.heads.metrics.ANGLE_THRESHOLD`, 1 N).
        loss (str, optional): ``"mse"`` (the squared error of the vector) or ``"huber"``
            (default: ``"mse"``).
        delta (float, optional): where the Huber loss turns linear, in the label's unit (N)
            (default: ``10.0``; used by ``loss="huber"`` only).

    Shapes:
        - **output:** :math:`(B, n, 3)` or :math:`(B, 3n)`
        - **target:** :math:`(B, 3n)`, node-major (``x, y, z`` of each end effector), N
    """

    name = "force"
    target = "contact_force_xyz"
    out_channels = 3
    label_size = 3
    formats = ("per_foot",)
    metric_keys = ("rmse", "rmse_norm", "angle_mean")
    higher_is_better = False
    point_kind = "end_effector"
    #: The components, in label order.
    axes: ClassVar[tuple[str, ...]] = ("x", "y", "z")

    def __init__(
        self,
        feet: Sequence[str],
        groups: Sequence[str] | None = None,
        group_sets: Mapping[str, Sequence[str]] | None = None,
        reduction: str = "sum",
        points: Sequence[str] | None = None,
        angle_threshold: float = ANGLE_THRESHOLD,
        loss: str = "mse",
        delta: float = 10.0,
    ) -> None:
        super().__init__(feet, groups, group_sets, reduction, points)
        self.angle_threshold = float(angle_threshold)
        if loss not in LOSSES:
            raise ModelError(f"{self.name} head: loss must be one of {', '.join(LOSSES)}, "
                             f"found {loss!r}")
        if not float(delta) > 0:
            raise ModelError(f"{self.name} head: delta must be a positive force, found {delta!r}")
        self.loss_name, self.delta = loss, float(delta)

    def loss(self, output: Tensor, target: Tensor) -> Tensor:
        pred = self.select(self.per_foot(output))
        sq = (pred - self.point_targets(target).to(pred.dtype)).square().sum(-1)
        if self.loss_name == "huber":
            d = self.delta
            sq = torch.where(sq <= d * d, sq, d * (2 * sq.clamp_min(d * d).sqrt() - d))
        err = sq.mean(0)
        return err.sum() if self.reduction == "sum" else err.mean()

    def predict(self, output: Tensor) -> dict[str, Tensor]:
        """``value`` ``[B, n_feet, k]`` (the vector) and ``norm`` ``[B, n_feet]`` (the force's
        magnitude) per decoded node."""
        value = self.per_foot(output)
        return {"value": value, "norm": value[..., :3].norm(dim=-1)}

    def new_metrics(self) -> VectorMetrics:
        return VectorMetrics(self.points, self.groups, self.axes, self.angle_threshold)

    def update_metrics(self, metrics: VectorMetrics, output: Tensor, target: Tensor,
                       group: Tensor | None = None) -> None:
        metrics.update(self.select(self.per_foot(output)), self.point_targets(target), group)

    def trivial(self, train_targets: Tensor) -> dict[str, Tensor]:
        """The mean training vector of every scored end effector."""
        return {"value": self.point_targets(train_targets).double().mean(0)}

    def update_constant(self, metrics: VectorMetrics, constant: Mapping[str, Tensor],
                        target: Tensor, group: Tensor | None = None) -> None:
        target = self.point_targets(target)
        value = constant["value"].unsqueeze(0).expand(target.shape[0], -1, -1)
        metrics.update(value, target, group)


class WrenchHead(ForceHead):
    r"""The 6-D wrench per end effector: force (N) and torque (N m), as a force-torque sensor
    measures it; scored like :class:`ForceHead`, plus the RMSE of each torque axis and of the
    torque's magnitude.

    Args:
        feet (Sequence[str]): every decoded node, in output and label order (set by morphgnn).
        groups (Sequence[str], optional): sample groups metrics are split by (default: ``None``).
        group_sets (Mapping[str, Sequence[str]], optional): named unions of groups
            (default: ``None``).
        reduction (str, optional): ``"sum"`` over end effectors or ``"mean"``
            (default: ``"sum"``).
        points (Sequence[str], optional): the end effectors that are scored (default: ``None``,
            all).
        angle_threshold (float, optional): smallest true force, N, whose direction is scored
            (default: :data:`~morphgnn.heads.metrics.ANGLE_THRESHOLD`, 1 N).

    Shapes:
        - **output:** :math:`(B, n, 6)` or :math:`(B, 6n)`
        - **target:** :math:`(B, 6n)`, node-major (``fx, fy, fz, tx, ty, tz`` of each end
          effector)
    """

    name = "wrench"
    target = "wrench_fxfyfztxtytz"
    out_channels = 6
    label_size = 6
    metric_keys = ("rmse", "rmse_norm", "rmse_torque_norm", "angle_mean")
    axes = ("fx", "fy", "fz", "tx", "ty", "tz")


class GRF3Head(ForceHead):
    r"""The 3-D ground reaction force per foot, world frame (MS-HGNN's 3-D GRF task): the
    ``grf`` columns ``<foot>.x``, ``.y``, ``.z`` as labels (sensor map ``standard_grf3``), the
    loss and metrics of :class:`ForceHead`. Its output is a vector per foot: equivariant
    networks (``mshgnn``) transform it as one (``output = "vector"``).

    Args: as :class:`ForceHead` (``points`` name feet).

    Shapes:
        - **output:** :math:`(B, n, 3)` or :math:`(B, 3n)`
        - **target:** :math:`(B, 3n)`, node-major (``x, y, z`` of each foot), N
    """

    name = "grf3"
    target = "grf_xyz"
    point_kind = "foot"
    #: How the output transforms under a symmetry: a vector per foot.
    output = "vector"

r"""Window batches -> node features of a morphology graph, the flat sequence and the labels.

Node feature layout (fixed project-wide): a node's feature vector concatenates, over the node's
inputs in their listed order, the input column's ``H`` steps oldest first, or a constant's single
value. For the paper's Mini-Cheetah map at :math:`H = 150`: base = ``imu_acc`` x, y, z +
``imu_omega`` x, y, z :math:`\to 6 \cdot 150 = 900`; joint = ``q``, ``qd`` :math:`\to 300`;
foot = ``foot_pos`` + ``foot_vel`` :math:`\to 900`.

With the window flattened time-major, :math:`\tilde{x}_b = \mathrm{vec}(X_b) \Vert k` (step
:math:`h`, column :math:`c` at :math:`hC + c`, then the distinct constants :math:`k`), every node
type's features are one gather

.. math::
    \mathbf{x}^{(t)}_{b, j, :} = \tilde{x}_b[\mathrm{I}^{(t)}_{j, :}],

with a precomputed index :math:`\mathrm{I}^{(t)} \in \mathbb{N}^{n_t \times F_t}`.
"""

from __future__ import annotations

from typing import Any, Mapping, NamedTuple

import torch
from torch import nn

from ..errors import DataError
from .normalize import Normalizer, make_normalizer
from .sensor_map import SensorLayout, get_sensor_map

__all__ = ["FeatureBuilder", "FeatureBatch", "feature_index"]


class FeatureBatch(NamedTuple):
    """What :class:`FeatureBuilder` makes of a window batch."""

    #: node type -> ``[B, n_nodes_of_type, F]``, nodes in ``graph.nodes_of(type)`` order.
    nodes: dict[str, torch.Tensor]
    #: the flat sequence ``[B, H, C_seq]``.
    sequence: torch.Tensor
    #: labels ``[B, n_feet]`` in ``graph.feet`` order (``None`` without labels).
    labels: torch.Tensor | None


def feature_index(
    layout: SensorLayout, history: int
) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
    """Per node type the gather index ``[n_t, F_t]`` into the extended flat window, and the constants.

    The extended flat window of ``history`` steps and ``C`` columns has ``history * C + K``
    entries: step ``h``, column ``c`` at ``h * C + c``, then the ``K`` distinct constants.
    """
    H, C = int(history), layout.num_columns
    values: list[float] = []
    for t in layout.node_columns:
        cols, consts = layout.node_columns[t], layout.node_constants[t]
        for v in consts[cols < 0].tolist():
            if v not in values:
                values.append(v)
    steps = torch.arange(H, dtype=torch.long) * C
    index: dict[str, torch.Tensor] = {}
    for t, cols in layout.node_columns.items():
        parts = []
        for j in range(cols.shape[1]):
            col = cols[:, j : j + 1]
            if bool((col >= 0).all()):
                parts.append(col + steps)
            else:
                k = [values.index(v) for v in layout.node_constants[t][:, j].tolist()]
                parts.append(torch.tensor(k, dtype=torch.long)[:, None] + H * C)
        n = cols.shape[0]
        index[t] = torch.cat(parts, dim=1) if parts else torch.zeros(n, 0, dtype=torch.long)
    return index, torch.tensor(values, dtype=torch.float32)


class FeatureBuilder(nn.Module):
    r"""Turns window batches into MI-HGNN node features, the flat sequence and the labels.

    Args:
        graph (MorphologyGraph): the robot graph (node types may come from any sharing policy).
        sensor_map (SensorMap or SensorLayout or str): the sensor map (a name, a YAML path, a
            map, or a map already bound to ``graph``).
        history (int): steps per window ``H`` (default: ``150``).
        normalize (str or Normalizer, optional): ``"window"`` (z-score each column over the
            window), ``"dataset"`` (needs ``stats``) or ``"none"`` (default: ``"window"``).
        stats (tuple[Tensor, Tensor], optional): per-column ``(mean, std)`` of the training rows
            for ``normalize="dataset"`` (default: ``None``).

    Shapes:
        - **input x:** :math:`(B, H, C)`, columns in ``layout.columns`` order
        - **output nodes[t]:** :math:`(B, n_t, F_t)`
        - **output sequence:** :math:`(B, H, C_{seq})`
        - **output labels:** :math:`(B, n_{feet})`
    """

    def __init__(
        self,
        graph: Any,
        sensor_map: Any,
        history: int = 150,
        normalize: str | Normalizer | None = "window",
        stats: tuple[torch.Tensor, torch.Tensor] | None = None,
    ) -> None:
        super().__init__()
        if isinstance(sensor_map, SensorLayout):
            layout = sensor_map
        else:
            layout = get_sensor_map(sensor_map).bind(graph)
        self.graph = graph
        self.layout = layout
        self.history = int(history)
        self.normalizer = make_normalizer(normalize, stats)
        index, constants = feature_index(layout, self.history)
        self.types = tuple(index)
        for i, t in enumerate(self.types):
            self.register_buffer(f"_index_{i}", index[t], persistent=False)
        self.register_buffer("_constants", constants, persistent=False)
        self.feature_sizes = {t: int(index[t].shape[1]) for t in self.types}
        self.sequence_size = layout.sequence_size

    @property
    def num_columns(self) -> int:
        """Columns ``C`` of the input windows."""
        return self.layout.num_columns

    def index(self, node_type: str) -> torch.Tensor:
        """The gather index ``[n_t, F_t]`` of ``node_type``."""
        try:
            return getattr(self, f"_index_{self.types.index(node_type)}")
        except ValueError:
            raise DataError(
                f"feature builder: no node type '{node_type}'; types: {', '.join(self.types)}"
            ) from None

    def _check(self, x: torch.Tensor) -> None:
        if x.ndim != 3 or x.shape[1] != self.history or x.shape[2] != self.num_columns:
            raise DataError(
                f"feature builder expects windows [B, {self.history}, {self.num_columns}], "
                f"found {list(x.shape)}"
            )

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """The normalised windows ``[B, H, C]``."""
        self._check(x)
        return self.normalizer(x)

    def nodes(self, x: torch.Tensor, normalized: bool = False) -> dict[str, torch.Tensor]:
        """Node features per node type from windows ``x`` ``[B, H, C]``."""
        if not normalized:
            x = self.normalize(x)
        b = x.shape[0]
        flat = x.reshape(b, -1)
        if self._constants.numel():
            consts = self._constants.to(device=x.device, dtype=x.dtype)
            flat = torch.cat([flat, consts.expand(b, -1)], dim=1)
        out = {}
        for t in self.types:
            idx = self.index(t).to(x.device)
            out[t] = flat.index_select(1, idx.reshape(-1)).view(b, idx.shape[0], idx.shape[1])
        return out

    def sequence(self, x: torch.Tensor, normalized: bool = False) -> torch.Tensor:
        """The flat sequence ``[B, H, C_seq]`` (the baselines' input)."""
        if not normalized:
            x = self.normalize(x)
        return x[:, :, : self.sequence_size]

    def forward(self, batch: Mapping[str, torch.Tensor] | torch.Tensor) -> FeatureBatch:
        """Nodes, sequence and labels of a batch (a dict with ``x`` and ``y``, or windows)."""
        x = batch if isinstance(batch, torch.Tensor) else batch["x"]
        y = None if isinstance(batch, torch.Tensor) else batch.get("y")
        xn = self.normalize(x)
        return FeatureBatch(self.nodes(xn, normalized=True), self.sequence(xn, normalized=True), y)

    def extra_repr(self) -> str:
        sizes = ", ".join(
            f"{t}={self.index(t).shape[0]}x{self.feature_sizes[t]}" for t in self.types
        )
        return f"history={self.history}, columns={self.num_columns}, {sizes}"

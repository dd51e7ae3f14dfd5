r"""The dense MI-HGNN engine: node groups, constant gather matrices and the batched kernels.

For destination type :math:`T` with incoming edge types :math:`\mathcal{R}_1, \ldots,
\mathcal{R}_k` (adjacency :math:`A_{\mathcal{R}}`), eq. 5 of the paper is

.. math::
    \mathbf{Y}_T = \varphi\Big(\mathbf{X}_T \big(\textstyle\sum_r \mathbf{W}_{r,1}\big)^\top
    + \sum_r (A_{\mathcal{R}_r} \mathbf{X}_{S_r}) \mathbf{W}_{r,2}^\top + \sum_r \mathbf{b}_r\Big).

A *group* is a set of nodes of one type that have neighbours for the same edge types (its
*slots*). Its input :math:`\mathbf{U} = \mathbf{G}\mathbf{X}` (one matmul by a constant matrix
holding a one for the node itself and the neighbour counts per slot) is viewed as
:math:`[n, (1 + S) h]` and multiplied by the stacked weights
:math:`[\sum_r \mathbf{W}_{r,1};\, \mathbf{W}_{s_1,2};\, \ldots]^\top`. Two partitions are built:
``fine`` (nodes grouped by their slots: exactly the multiply-adds of eq. 5) and ``coarse`` (one
group per type with every incoming edge type as a slot: fewer, larger kernels for tiny batches).
A third plan, :class:`DensePlan`, runs a single sample of a small network in two matmuls per
layer. The gathers of all groups run as one batched matmul by their stacked matrices (with
gradients) or as one ``embedding_bag`` per group (without).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import torch
import torch.nn.functional as nn_f
from torch import Tensor

from ..graph.morphology import MorphologyGraph

__all__ = [
    "Group",
    "Plan",
    "DensePlan",
    "build_plans",
    "run_batch",
    "run_single",
    "run_dense_single",
    "bag_index",
]

EdgeType = tuple[str, str, str]


@dataclass(frozen=True)
class Group:
    """Nodes of one type that have neighbours for the same edge types.

    Attributes:
        node_type (str): the node type.
        nodes (tuple[int, ...]): local indices (``graph.nodes_of(node_type)`` order).
        slots (tuple[EdgeType, ...]): incoming edge types whose neighbour sums it multiplies.
        incoming (tuple[EdgeType, ...]): every edge type into ``node_type`` (their root weights
            and biases apply to all its nodes).
    """

    node_type: str
    nodes: tuple[int, ...]
    slots: tuple[EdgeType, ...]
    incoming: tuple[EdgeType, ...]


class Plan:
    r"""The constant tensors to run one partition of a graph's nodes into groups.

    Nodes are laid out group after group (the *internal* order); the encoders' output is laid out
    type after type (the *encoder* order), which the first layer's gathers read.

    Args:
        graph (MorphologyGraph): the graph.
        name (str): the partition's name (prefix of its buffer names).
        groups (Sequence[Group]): the groups, covering every node once.
        adjacency (Mapping[EdgeType, Tensor]): ``[n_dst, n_src]`` neighbour counts per edge type.
        foot_types (Sequence[str]): the foot node types, in decoder order.
    """

    def __init__(
        self,
        graph: MorphologyGraph,
        name: str,
        groups: Sequence[Group],
        adjacency: Mapping[EdgeType, Tensor],
        foot_types: Sequence[str],
    ) -> None:
        self.name, self.groups = name, tuple(groups)
        enc = {(t, i): 0 for t in graph.types for i in range(graph.num_nodes_of(t))}
        enc = {key: p for p, key in enumerate(enc)}
        internal = {(g.node_type, i): 0 for g in self.groups for i in g.nodes}
        internal = {key: p for p, key in enumerate(internal)}
        self.same_order = list(internal) == list(enc)
        self.sizes = tuple(len(g.nodes) for g in self.groups)
        self.rows = tuple(len(g.nodes) * (1 + len(g.slots)) for g in self.groups)
        self.tensors: dict[str, Tensor] = {}
        rest = [_gather(graph, g, adjacency, internal) for g in self.groups]
        first = (
            rest if self.same_order else [_gather(graph, g, adjacency, enc) for g in self.groups]
        )
        self.gather = self._add("gather", rest)
        self.gather_first = self.gather if self.same_order else self._add("first", first)
        self.stack = self._add("stack", [torch.cat(rest)])[0]
        self.stack_first = (
            self.stack if self.same_order else self._add("stackfirst", [torch.cat(first)])[0]
        )
        feet = [(t, i) for t in foot_types for i in range(graph.num_nodes_of(t))]
        self.foot = self._rows("foot", [internal[k] for k in feet])
        self.foot_enc = self._rows("footenc", [enc[k] for k in feet])

    def _add(self, what: str, tensors: list[Tensor]) -> tuple[str, ...]:
        names = tuple(f"_{self.name}_{what}_{k}" for k in range(len(tensors)))
        self.tensors.update(zip(names, tensors))
        return names

    def _rows(self, what: str, rows: list[int]) -> tuple[int, int] | str:
        """``(start, length)`` if ``rows`` are consecutive, else the name of an index tensor."""
        if rows == list(range(rows[0], rows[0] + len(rows))):
            return (rows[0], len(rows))
        return self._add(what, [torch.tensor(rows, dtype=torch.long)])[0]

    def num_rows(self) -> int:
        """Rows of all gathers together (``sum_k n_k (1 + S_k)``): GEMM rows per sample-layer."""
        return sum(self.rows)


def _gather(graph: MorphologyGraph, grp: Group, adjacency: Mapping, pos: dict) -> Tensor:
    out = torch.zeros(len(grp.nodes) * (1 + len(grp.slots)), graph.num_nodes)
    r = 0
    for i in grp.nodes:
        out[r, pos[(grp.node_type, i)]] = 1.0
        r += 1
        for et in grp.slots:
            for j in adjacency[et][i].nonzero().flatten().tolist():
                out[r, pos[(et[0], j)]] = adjacency[et][i, j]
            r += 1
    return out


class DensePlan:
    r"""A plan for one sample of a small network: two matmuls per layer.

    With the weight classes :math:`c` (one root class :math:`\sum_R \mathbf{W}_{R,1}` per node
    type, one neighbour class :math:`\mathbf{W}_{R,2}` per edge type), a layer is
    :math:`\mathbf{Y} = \varphi(\mathbf{M}\,[\mathbf{X}\mathbf{W}_1^\top \ldots
    \mathbf{X}\mathbf{W}_C^\top] + \mathbf{B})` with a constant mixing matrix
    :math:`\mathbf{M} \in \mathbb{R}^{N \times NC}` (row :math:`i`, column :math:`jC + c`: one
    for the node's own root class, the neighbour count :math:`A_R[i, j]` for :math:`R`'s class).
    It multiplies every node by every class (more FLOPs) but needs few kernels, which wins when
    the embedding is small. Nodes stay in encoder order.
    """

    name = "dense"

    def __init__(
        self,
        graph: MorphologyGraph,
        adjacency: Mapping[EdgeType, Tensor],
        foot_types: Sequence[str],
    ) -> None:
        self.classes = len(graph.types) + len(graph.edge_types)
        pos, o = {}, 0
        for t in graph.types:
            for i in range(graph.num_nodes_of(t)):
                pos[(t, i)], o = o, o + 1
        n, c = graph.num_nodes, self.classes
        mix = torch.zeros(n, n * c)
        for (t, _), p in pos.items():
            mix[p, p * c + graph.types.index(t)] = 1.0
        for r, et in enumerate(graph.edge_types):
            a = adjacency[et]
            for d, src in a.nonzero().tolist():
                mix[pos[(et[2], d)], pos[(et[0], src)] * c + len(graph.types) + r] = a[d, src]
        node_type = torch.tensor([graph.types.index(t) for (t, _) in pos], dtype=torch.long)
        self.tensors = {"_dense_mix": mix, "_dense_types": node_type}
        feet = [pos[(t, i)] for t in foot_types for i in range(graph.num_nodes_of(t))]
        self.foot = (feet[0], len(feet))  # foot types come last in graph.types order

    def flops(self, num_nodes: int, hidden: int) -> int:
        """FLOPs of one layer on one sample."""
        c = self.classes
        return 2 * num_nodes * hidden * c * hidden + 2 * num_nodes * num_nodes * c * hidden


def adjacency(graph: MorphologyGraph) -> dict[EdgeType, Tensor]:
    """``[n_dst, n_src]`` neighbour counts of every edge type."""
    out = {}
    for et in graph.edge_types:
        a = torch.zeros(graph.num_nodes_of(et[2]), graph.num_nodes_of(et[0]))
        src, dst = graph.edge_index(et)
        a.index_put_((dst, src), torch.ones(len(src)), accumulate=True)
        out[et] = a
    return out


def build_plans(graph: MorphologyGraph, foot_types: Sequence[str]) -> dict[str, Plan]:
    """The ``coarse``, ``fine`` and ``dense`` plans of ``graph``."""
    adj = adjacency(graph)
    incoming = {t: tuple(et for et in graph.edge_types if et[2] == t) for t in graph.types}
    coarse, fine = [], []
    for t in graph.types:
        n = graph.num_nodes_of(t)
        coarse.append(Group(t, tuple(range(n)), incoming[t], incoming[t]))
        by_slots: dict[tuple, list[int]] = {}
        for i in range(n):
            slots = tuple(et for et in incoming[t] if bool(adj[et][i].any()))
            by_slots.setdefault(slots, []).append(i)
        fine += [Group(t, tuple(v), s, incoming[t]) for s, v in by_slots.items()]
    return {
        "coarse": Plan(graph, "coarse", coarse, adj, foot_types),
        "fine": Plan(graph, "fine", fine, adj, foot_types),
        "dense": DensePlan(graph, adj, foot_types),
    }


def _encode_single(feats: list[Tensor], enc: list) -> Tensor:
    """Encoders of one sample: ``[N, h]`` node embeddings, node types stacked in order."""
    xs = [torch.addmm(b, f[0], w) for f, (w, b) in zip(feats, enc)]
    return (torch.cat(xs) if len(xs) > 1 else xs[0]).relu_()


def _decode_single(feet: Tensor, dec: list, foot_sizes: Sequence[int],
                   feet_index: Tensor | None) -> Tensor:
    """Decoders of one sample's foot embeddings: ``[1, n_feet, n_y]`` in ``graph.feet`` order."""
    if len(dec) == 1:
        y = torch.addmm(dec[0][1], feet, dec[0][0])
    else:
        parts = feet.split(list(foot_sizes))
        y = torch.cat([torch.addmm(b, f, w) for f, (w, b) in zip(parts, dec)])
    y = y if feet_index is None else y.index_select(0, feet_index)
    return y.unsqueeze(0)


def run_dense_single(
    feats: list[Tensor],
    weights: tuple[list, list, list],
    plan: DensePlan,
    buf: Mapping[str, Tensor],
    foot_sizes: Sequence[int],
    feet_index: Tensor | None,
) -> Tensor:
    """:func:`run_single` with the :class:`DensePlan` (layers hold ``(W_all, B_nodes)`` pairs)."""
    enc, layers, dec = weights
    x = _encode_single(feats, enc)
    mix = buf["_dense_mix"]
    for w, b in layers:
        x = torch.addmm(b, mix, torch.mm(x, w).view(-1, x.shape[1])).relu_()
    feet = x.narrow(0, *plan.foot)
    return _decode_single(feet, dec, foot_sizes, feet_index)


# -- kernels ----------------------------------------------------------------------------------
def bag_index(gather: Tensor, batch: int) -> tuple[Tensor, Tensor, Tensor | None]:
    """``embedding_bag`` arguments computing ``gather @ X`` for ``batch`` samples at once.

    Returns the indices into ``X`` viewed ``[batch * N, h]``, the bag offsets (one bag per sample
    and gather row) and the per-index weights (``None`` when every neighbour count is 1).
    """
    rows, cols = gather.nonzero(as_tuple=True)
    values = gather[rows, cols]
    starts = torch.searchsorted(rows, torch.arange(gather.shape[0], device=rows.device))
    sample = torch.arange(batch, device=rows.device)[:, None]
    index = (cols + sample * gather.shape[1]).reshape(-1)
    offsets = (starts + sample * len(cols)).reshape(-1)
    weights = None if bool((values == 1).all()) else values.repeat(batch)
    return index, offsets, weights


def run_batch(
    feats: list[Tensor],
    weights: tuple[list, list, list],
    plan: Plan,
    buf: Mapping[str, Tensor],
    foot_sizes: Sequence[int],
    feet_index: Tensor | None,
    bags: Mapping[str, tuple] | None = None,
) -> Tensor:
    r"""The network on a batch; every size is static except the batch, so it traces.

    Args:
        feats (list[Tensor]): node features per type (``graph.types`` order), ``[B, n_t, F_t]``.
        weights (tuple): ``(encoders, layers, decoders)`` from ``MIHGNN.fused_weights``.
        plan (Plan): the partition the layer weights were fused for.
        buf (Mapping[str, Tensor]): the plan's tensors by name (on the right device).
        foot_sizes (Sequence[int]): nodes per foot type.
        feet_index (Tensor, optional): reorders the decoded feet into ``graph.feet`` order.
        bags (Mapping[str, tuple], optional): :func:`bag_index` per gather for this batch size,
            to gather with ``embedding_bag`` (faster without gradients; its backward is slower
            than the matmul's) (default: ``None``, a batched matmul).

    Shapes:
        - **output:** :math:`(B, n_\text{feet}, n_y)`
    """
    enc, layers, dec = weights
    xs = [
        torch.addmm(b, f.reshape(-1, f.shape[-1]), w).view(-1, f.shape[1], w.shape[1])
        for f, (w, b) in zip(feats, enc)
    ]
    x = (torch.cat(xs, dim=1) if len(xs) > 1 else xs[0]).relu_()
    h = x.shape[-1]
    for layer, fused in enumerate(layers):
        if bags is None:  # one batched matmul by every group's gather, then one copy per group
            u = torch.matmul(buf[plan.stack_first if layer == 0 else plan.stack], x)
            parts = u.split(plan.rows, dim=1)
        else:
            flat = x.view(-1, h)
            names = plan.gather_first if layer == 0 else plan.gather
            parts = [_bag(flat, *bags[name]) for name in names]
        outs = [
            torch.addmm(b, part.reshape(-1, w.shape[0]), w).view(-1, n, h)
            for part, n, (w, b) in zip(parts, plan.sizes, fused)
        ]
        x = (torch.cat(outs, dim=1) if len(outs) > 1 else outs[0]).relu_()
    rows = plan.foot_enc if not layers else plan.foot
    feet = x.narrow(1, *rows) if isinstance(rows, tuple) else x.index_select(1, buf[rows])
    ys = [
        torch.addmm(b, f.reshape(-1, h), w).view(-1, n, w.shape[1])
        for f, n, (w, b) in zip(feet.split(list(foot_sizes), dim=1), foot_sizes, dec)
    ]
    y = torch.cat(ys, dim=1) if len(ys) > 1 else ys[0]
    return y if feet_index is None else y.index_select(1, feet_index)


def _bag(flat: Tensor, index: Tensor, offsets: Tensor, weights: Tensor | None) -> Tensor:
    return nn_f.embedding_bag(index, flat, offsets, mode="sum", per_sample_weights=weights)


def run_single(
    feats: list[Tensor],
    weights: tuple[list, list, list],
    plan: Plan,
    buf: Mapping[str, Tensor],
    foot_sizes: Sequence[int],
    feet_index: Tensor | None,
) -> Tensor:
    """:func:`run_batch` for a batch of one, on 2-D tensors (fewer and cheaper kernels)."""
    enc, layers, dec = weights
    x = _encode_single(feats, enc)
    for layer, fused in enumerate(layers):
        u = torch.mm(buf[plan.stack_first if layer == 0 else plan.stack], x)
        outs = [
            torch.addmm(b, part.view(n, -1), w)
            for part, n, (w, b) in zip(u.split(plan.rows), plan.sizes, fused)
        ]
        x = (torch.cat(outs) if len(outs) > 1 else outs[0]).relu_()
    rows = plan.foot_enc if not layers else plan.foot
    feet = x.narrow(0, *rows) if isinstance(rows, tuple) else x.index_select(0, buf[rows])
    return _decode_single(feet, dec, foot_sizes, feet_index)

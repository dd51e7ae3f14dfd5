r"""MI-HGNN: the morphology-informed heterogeneous graph neural network (Butterfield et al.).

The network of `"Morphology-Informed Heterogeneous Graph Neural Network for Legged Robot
Contact Perception" <https://arxiv.org/abs/2409.11146>`_ (section III-B), run by the dense engine
of :mod:`morphgnn.models.engine`: batched node features in, no graph object per sample.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import torch
from torch import Tensor, nn

from ..errors import ModelError
from ..graph.morphology import KINDS, MorphologyGraph
from .engine import (
    DensePlan,
    Group,
    Plan,
    bag_index,
    build_plans,
    run_batch,
    run_dense_single,
    run_nodes,
    run_single,
    sum_tensors,
)
from .kernel import TrainingKernel, parameter_layout

__all__ = ["MIHGNN", "MIHGNNConv", "EdgeWeights", "edge_key", "num_parameters"]

#: The paper's contact-detection inputs (base 6 x 150, joint 2 x 150, foot 6 x 150).
DEFAULT_IN_CHANNELS = {"base": 900, "joint": 300, "foot": 900}


def edge_key(edge_type: tuple[str, str, str]) -> str:
    """Module key of an edge type: ``("base", "connect", "joint")`` -> ``base__connect__joint``."""
    return "__".join(edge_type)


def num_parameters(model: nn.Module, trainable: bool = False) -> int:
    """Number of distinct parameters of ``model`` (only trainable ones if ``trainable``)."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad or not trainable)


class EdgeWeights(nn.Module):
    r"""The weights of one edge type :math:`\mathcal{R}`, named as in PyG's ``GraphConv``:
    ``lin_root`` (:math:`\mathbf{W}_{\mathcal{R},1}`, no bias) for the destination node and
    ``lin_rel`` (:math:`\mathbf{W}_{\mathcal{R},2}`, with bias) for its neighbour sum."""

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.lin_rel = nn.Linear(channels, channels, bias=True)
        self.lin_root = nn.Linear(channels, channels, bias=False)


class MIHGNNConv(nn.Module):
    r"""One heterogeneous message-passing layer of MI-HGNN (eq. 5 of the paper):

    .. math::
        \mathbf{v}_i' = \varphi\Big(\sum_{\mathcal{R} = \langle A, \phi(v_i)\rangle}
        \mathbf{W}_{\mathcal{R},1}\mathbf{v}_i
        + \mathbf{W}_{\mathcal{R},2} \sum_{j \in N_A(i)} \mathbf{v}_j + \mathbf{b}_{\mathcal{R}}\Big)

    The layer holds the per-edge-type weights (``edges[<src>__connect__<dst>]``); :class:`MIHGNN`
    runs it with the weights :meth:`fused` for its node groups.

    Args:
        edge_types (Sequence[tuple[str, str, str]]): the graph's edge types.
        channels (int): the embedding size :math:`h`.
    """

    def __init__(self, edge_types: Sequence[tuple[str, str, str]], channels: int) -> None:
        super().__init__()
        self.edge_types = tuple(tuple(et) for et in edge_types)
        self.edges = nn.ModuleDict({edge_key(et): EdgeWeights(channels) for et in self.edge_types})

    def fused(self, groups: Sequence[Group]) -> list[tuple[Tensor, Tensor]]:
        r"""Per group: :math:`[\sum_{\mathcal{R}} \mathbf{W}_{\mathcal{R},1};\,
        \mathbf{W}_{s_1,2};\, \ldots]^\top` (``[(1 + S) h, h]``, a transposed view) and
        :math:`\sum_{\mathcal{R}} \mathbf{b}_{\mathcal{R}}` over the edge types into its type."""
        root: dict[str, tuple[Tensor, Tensor]] = {}
        out = []
        for g in groups:
            if g.node_type not in root:
                into = [self.edges[edge_key(et)] for et in g.incoming]
                root[g.node_type] = (
                    sum_tensors([e.lin_root.weight for e in into]),
                    sum_tensors([e.lin_rel.bias for e in into]),
                )
            w_root, bias = root[g.node_type]
            blocks = [w_root] + [self.edges[edge_key(et)].lin_rel.weight for et in g.slots]
            out.append((torch.cat(blocks, dim=1).t() if len(blocks) > 1 else w_root.t(), bias))
        return out

    def unused(self, groups: Sequence[Group]) -> list[Tensor]:
        """The parameters :meth:`fused` does not read for ``groups``."""
        used: set[int] = set()
        for g in groups:
            for et in g.incoming:
                e = self.edges[edge_key(et)]
                used.update((id(e.lin_root.weight), id(e.lin_rel.bias)))
            used.update(id(self.edges[edge_key(et)].lin_rel.weight) for et in g.slots)
        return [p for p in self.parameters() if id(p) not in used]

    def fused_dense(
        self, node_types: Sequence[str], node_type_index: Tensor
    ) -> tuple[Tensor, Tensor]:
        r"""For :class:`~morphgnn.models.engine.DensePlan`: every class's :math:`\mathbf{W}^\top`
        side by side (``[h, C h]``: one root class per node type, then one class per edge type)
        and the summed bias of each node (``[N, h]``)."""
        roots, biases = [], []
        for t in node_types:
            into = [self.edges[edge_key(et)] for et in self.edge_types if et[2] == t]
            roots.append(sum_tensors([e.lin_root.weight for e in into]))
            biases.append(sum_tensors([e.lin_rel.bias for e in into]))
        rel = [self.edges[edge_key(et)].lin_rel.weight for et in self.edge_types]
        weight = torch.cat([w.t() for w in roots + rel], dim=1)
        return weight, torch.stack(biases).index_select(0, node_type_index)


class MIHGNN(nn.Module):
    r"""The MI-HGNN of `Butterfield et al. <https://arxiv.org/abs/2409.11146>`_ (eq. 4-5):

    .. math::
        \mathbf{v}_i^0 &= \varphi(\mathbf{E}_{\phi(v_i)}(\mathbf{x}_i)) \\
        \mathbf{v}^{m+1} &= \varphi(\mathbf{M}^m(\mathbf{v}^m, \mathcal{E})) \\
        \mathbf{y}_i &= \mathbf{D}_{\phi(v_i)}(\mathbf{v}_i^{L}), \quad v_i \text{ a foot}

    with a linear encoder :math:`\mathbf{E}_A` per node type, :math:`L` layers
    :class:`MIHGNNConv` whose weights depend only on the edge type (so morphologically identical
    limbs share them), :math:`\varphi` = ReLU and a linear decoder per foot node type. Parameters:
    :math:`\sum_A (F_A h + h) + L\,|\mathcal{R}|\,(2h^2 + h) + \sum_F (h\,n_y + n_y)`.

    The engine (:mod:`morphgnn.models.engine`) runs a layer as one matmul by a constant 0/1
    gather matrix and one GEMM per node group with weights fused from the per-edge-type
    parameters: rebuilt on every forward with gradients, cached (per parameter version) for
    inference. Large inference batches run in chunks of ``chunk_size`` samples.

    Args:
        graph (MorphologyGraph): the robot's graph.
        in_channels (Mapping[str, int], optional): input size per node type, or per kind
            (``base``, ``joint``, ``foot``) as a fallback for every type of that kind
            (default: ``{"base": 900, "joint": 300, "foot": 900}``).
        hidden_channels (int, optional): embedding size :math:`h` (default: ``128``).
        num_layers (int, optional): message-passing layers :math:`L` (default: ``8``).
        out_channels (int, optional): outputs per foot :math:`n_y` (default: ``2``).
        chunk_size (int, optional): samples per chunk of a large inference batch
            (default: ``None``, about 2 MB of embeddings).

    Shapes:
        - **input:** dict node type -> :math:`(B, n_A, F_A)`, nodes in ``graph.nodes_of(A)``
          order
        - **output:** :math:`(B, n_\text{feet}, n_y)`, feet in ``graph.feet`` order
    """

    input_format = "graph"

    def __init__(
        self,
        graph: MorphologyGraph,
        in_channels: Mapping[str, int] | None = None,
        hidden_channels: int = 128,
        num_layers: int = 8,
        out_channels: int = 2,
        chunk_size: int | None = None,
    ) -> None:
        super().__init__()
        for name, v in (("hidden_channels", hidden_channels), ("out_channels", out_channels)):
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise ModelError(f"MIHGNN: {name} must be a positive integer, found {v!r}")
        if isinstance(num_layers, bool) or int(num_layers) != num_layers or num_layers < 0:
            raise ModelError(f"MIHGNN: num_layers must be an integer >= 0, found {num_layers!r}")
        self.graph = graph
        self.hidden_channels, self.num_layers = int(hidden_channels), int(num_layers)
        self.out_channels = int(out_channels)
        self.in_channels = _resolve_channels(graph, in_channels or DEFAULT_IN_CHANNELS)
        self.foot_types = tuple(t for t in graph.types if _kind(graph, t) == "foot")
        if not self.foot_types:
            raise ModelError(f"MIHGNN: the graph of {graph.robot} has no foot / end-effector node")
        _check_incoming(graph, self.num_layers)
        h = self.hidden_channels
        self.encoders = nn.ModuleDict({t: nn.Linear(c, h) for t, c in self.in_channels.items()})
        self.convs = nn.ModuleList(MIHGNNConv(graph.edge_types, h) for _ in range(self.num_layers))
        self.decoders = nn.ModuleDict({t: nn.Linear(h, self.out_channels) for t in self.foot_types})
        self.plans: dict[str, Plan | DensePlan] = build_plans(
            graph, self.foot_types, self.num_layers
        )
        for name, t in (kv for plan in self.plans.values() for kv in plan.tensors.items()):
            self.register_buffer(name, t, persistent=False)
        self.foot_sizes = tuple(graph.num_nodes_of(t) for t in self.foot_types)
        self._num_nodes = {t: graph.num_nodes_of(t) for t in graph.types}
        order = [(t, i) for t in self.foot_types for i in range(graph.num_nodes_of(t))]
        perm = [order.index(graph.local_index(f)) for f in graph.feet]
        self._reorder = perm != list(range(len(perm)))
        self.register_buffer("_feet_index", torch.tensor(perm, dtype=torch.long), persistent=False)
        #: One-node autograd kernels (hand-written backward) for batches with gradients.
        self.kernels = {
            name: TrainingKernel(self, self.plans[name]) for name in ("coarse", "fine")
        }
        #: Run batches with gradients through :attr:`kernels` (``False``: plain autograd, e.g.
        #: for double backward).
        self.training_kernel = True
        for name, t in (kv for k in self.kernels.values() for kv in k.tensors.items()):
            self.register_buffer(name, t, persistent=False)
        #: Samples per chunk of a large inference batch (keeps the embeddings in cache).
        self.chunk_size = (
            int(chunk_size) if chunk_size else max(16, (1 << 19) // (graph.num_nodes * h))
        )
        #: Batches up to this size run the ``coarse`` plan (one group per node type).
        self.small_batch = 4
        #: The plan of a batch of one: ``dense`` for small embeddings, else ``coarse``.
        self.single_plan = self._pick_single_plan()
        self._cache: dict = {}
        self._bag_cache: dict = {}

    def _pick_single_plan(self) -> str:
        """The cheaper one-sample plan by a cost model: ~3 us per kernel, ~50 GFLOP/s."""
        h = self.hidden_channels
        cost = {
            name: self.plans[name].flops(h) / 5e4 + 3.0 * self.plans[name].num_kernels()
            for name in ("coarse", "dense")
        }
        return min(cost, key=cost.get)

    # -- weights ------------------------------------------------------------------------------
    def fused_weights(self, plan: str = "fine") -> tuple[list, list, list]:
        """``(encoders, layers, decoders)`` in the engine's layout for ``plan`` (differentiable).

        Encoders and decoders are ``(W^T, b)`` pairs in ``graph.types`` / foot-type order; layers
        hold one ``(W^T, b)`` pair per group of the plan (:meth:`MIHGNNConv.fused`).
        """
        enc = [(m.weight.t(), m.bias) for m in self.encoders.values()]
        p, types = self.plans[plan], self.graph.types
        if plan == "dense":
            layers = [
                conv.fused_dense(types, self._buffers[lp.types])
                for conv, lp in zip(self.convs, p.layers)
            ]
        else:
            layers = [conv.fused(lp.groups) for conv, lp in zip(self.convs, p.layers)]
        dec = [(m.weight.t(), m.bias) for m in self.decoders.values()]
        return enc, layers, dec

    def _weights(self, plan: str) -> tuple[list, list, list]:
        params = self._param_list()
        if torch.is_grad_enabled() and any(p.requires_grad for p in params):
            return self.fused_weights(plan)
        key = (torch.is_inference_mode_enabled(), *(p._version for p in params))
        cached = self._cache.get(plan)
        if cached is None or cached[0] != key:
            with torch.no_grad():
                enc, layers, dec = self.fused_weights(plan)
                if plan == "dense":
                    layers = _contiguous(layers)
                else:
                    layers = [_contiguous(f) for f in layers]
                cached = (key, (_contiguous(enc), layers, _contiguous(dec)))
            self._cache[plan] = cached
        return cached[1]

    def _param_list(self) -> list[Tensor]:
        """Every parameter, in the training kernel's order (:func:`parameter_layout`)."""
        return self._derived("params", lambda: parameter_layout(self))

    def _unused(self, plan: str) -> list[Tensor]:
        """Layer parameters that ``plan`` never reads: they cannot reach a foot's output."""

        def find() -> list[Tensor]:
            if plan == "dense":
                return []
            layers = self.plans[plan].layers
            return [t for conv, lp in zip(self.convs, layers) for t in conv.unused(lp.groups)]

        return self._derived(("unused", plan), find)

    def _derived(self, key, make):
        """A value derived from the parameter objects, dropped when they may change."""
        cache = self.__dict__.setdefault("_derived_cache", {})
        if key not in cache:
            cache[key] = make()
        return cache[key]

    def _apply(self, fn, recurse: bool = True):
        self.__dict__.pop("_derived_cache", None)
        self._cache, self._bag_cache = {}, {}
        return super()._apply(fn, recurse)

    def __getstate__(self) -> dict:  # pickling / deepcopy: the caches are rebuilt on use
        state = self.__dict__.copy()
        state.pop("_derived_cache", None)
        state["_cache"], state["_bag_cache"] = {}, {}
        return state

    def load_state_dict(self, state_dict, strict: bool = True, assign: bool = False):
        self.__dict__.pop("_derived_cache", None)
        self._cache = {}
        return super().load_state_dict(state_dict, strict=strict, assign=assign)

    # -- forward ------------------------------------------------------------------------------
    def forward(self, x: Mapping[str, Tensor]) -> Tensor:
        feats = self.check_input(x)
        batch = feats[0].shape[0]
        if batch == 0:
            return feats[0].new_zeros(0, len(self.graph.feet), self.out_channels)
        name = self.single_plan if batch == 1 else "coarse" if batch <= self.small_batch else "fine"
        index = self._feet_index if self._reorder else None
        grad = torch.is_grad_enabled()
        if grad and batch > 1 and self.training_kernel:
            params = self._param_list()
            if any(p.requires_grad for p in params) or any(f.requires_grad for f in feats):
                return self.kernels[name](feats, params, self._buffers, index)
        plan, weights = self.plans[name], self._weights(name)
        args = (plan, self._buffers, self.foot_sizes, index)
        if batch == 1:
            one = [f[0] for f in feats]
            y = (run_dense_single if name == "dense" else run_single)(one, weights, *args)[None]
        elif grad or batch <= self.small_batch:
            y = run_batch(feats, weights, *args)
        else:
            chunks = [list(c) for c in zip(*(f.split(self.chunk_size) for f in feats))]
            ys = [run_nodes(c, weights, *args, self._bags(plan, len(c[0]))) for c in chunks]
            return torch.cat(ys) if len(ys) > 1 else ys[0]
        return _tie(y, self._unused(name)) if grad else y

    def _bags(self, plan: Plan, batch: int) -> dict[tuple[str, int], tuple]:
        """:func:`~morphgnn.models.engine.bag_index` of every gather of ``plan`` (cached)."""
        key = (plan.name, batch)
        bags = self._bag_cache.get(key)
        if bags is None:
            if len(self._bag_cache) >= 16:
                self._bag_cache.clear()
            pairs = dict.fromkeys(p for lp in plan.layers for p in zip(lp.gather, lp.sizes))
            bags = self._bag_cache[key] = {
                (name, n): bag_index(self._buffers[name], batch, n) for name, n in pairs
            }
        return bags

    def check_input(self, x: Mapping[str, Tensor]) -> list[Tensor]:
        """Validate ``x`` (node type -> ``[B, n, F]``); return the tensors in ``graph.types`` order."""
        if not isinstance(x, Mapping):
            raise ModelError(
                f"MIHGNN expects a dict node type -> [B, nodes, features], found {type(x).__name__}"
            )
        out, batch = [], None
        for t, c in self.in_channels.items():
            v = x.get(t)
            if v is None:
                raise ModelError(
                    f"MIHGNN({self.graph.robot}): no input for node type '{t}' (inputs given: "
                    f"{', '.join(map(str, x)) or 'none'}; expected: {', '.join(self.in_channels)})"
                )
            n = self._num_nodes[t]
            if (
                v.dim() != 3
                or v.shape[1] != n
                or v.shape[2] != c
                or (batch is not None and v.shape[0] != batch)
            ):
                want = f"[{'B' if batch is None else batch}, {n}, {c}]"
                raise ModelError(
                    f"MIHGNN({self.graph.robot}): input '{t}' must have shape {want} "
                    f"(batch, nodes, features), found {list(v.shape)}"
                )
            batch = v.shape[0]
            out.append(v)
        return out

    def flops_per_sample(self, plan: str = "fine") -> int:
        """FLOPs (2 per multiply-add) of one sample's forward on the GEMMs of ``plan``.

        ``fine`` and ``coarse`` count what the engine runs (with the gather matmuls); ``minimal``
        counts only the multiply-adds the feet's outputs need (the fine plan without the
        gathers); ``full`` counts eq. 4-5 at every node of every layer (each neighbour sum once).
        """
        if plan not in ("fine", "coarse", "minimal", "full"):
            raise ModelError(f"flops_per_sample: unknown plan {plan!r} (fine, coarse, minimal, full)")
        g, h = self.graph, self.hidden_channels
        enc = sum(2 * g.num_nodes_of(t) * c * h for t, c in self.in_channels.items())
        p = self.plans["coarse" if plan == "coarse" else "fine"]
        if plan == "full":
            layers = self.num_layers * 2 * p.num_rows() * h * h
        else:
            layers = p.flops(h, gathers=plan != "minimal")
        return enc + layers + 2 * len(g.feet) * h * self.out_channels

    def extra_repr(self) -> str:
        return (
            f"robot={self.graph.robot!r}, in_channels={dict(self.in_channels)}, "
            f"hidden_channels={self.hidden_channels}, num_layers={self.num_layers}, "
            f"out_channels={self.out_channels}"
        )

    # -- PyG interop --------------------------------------------------------------------------
    def to_pyg(self):
        """The same network as PyG modules (:class:`~morphgnn.models.pyg.PyGMIHGNN`), same weights."""
        from .pyg import PyGMIHGNN

        return PyGMIHGNN.from_mihgnn(self)

    @classmethod
    def from_pyg(cls, pyg_model, graph: MorphologyGraph | None = None) -> MIHGNN:
        """An :class:`MIHGNN` with the weights of a :class:`~morphgnn.models.pyg.PyGMIHGNN`."""
        from .pyg import to_mihgnn

        return to_mihgnn(pyg_model, graph)


def _tie(y: Tensor, unused: list[Tensor]) -> Tensor:
    """``y`` plus an exact zero that depends on ``unused``: their gradients become zeros (as
    in a network that computes every node) instead of ``None``, which optimizers and
    DistributedDataParallel expect of every parameter."""
    if not unused or not any(t.requires_grad for t in unused):
        return y
    return y + torch.cat([t.reshape(-1)[:0] for t in unused]).sum()


def _contiguous(pairs: list[tuple[Tensor, Tensor]]) -> list[tuple[Tensor, Tensor]]:
    return [(w.contiguous(), b) for w, b in pairs]


def _kind(graph: MorphologyGraph, node_type: str) -> str:
    return graph.kind_of(graph.nodes_of(node_type)[0])


def _check_incoming(graph: MorphologyGraph, num_layers: int) -> None:
    if not num_layers:
        return
    into = {et[2] for et in graph.edge_types}
    lonely = [t for t in graph.types if t not in into]
    if lonely:
        raise ModelError(
            f"MIHGNN: node type(s) {', '.join(lonely)} of {graph.robot} receive no edge, so message "
            "passing cannot update them; connect every node to a neighbour (or use num_layers=0)"
        )


def _resolve_channels(graph: MorphologyGraph, in_channels: Mapping[str, int]) -> dict[str, int]:
    unknown = [k for k in in_channels if k not in graph.types and k not in KINDS]
    if unknown:
        raise ModelError(
            f"MIHGNN: in_channels key(s) {', '.join(map(repr, unknown))} name neither a node type "
            f"of {graph.robot} ({', '.join(graph.types)}) nor a kind ({', '.join(KINDS)})"
        )
    out = {}
    for t in graph.types:
        c = in_channels.get(t, in_channels.get(_kind(graph, t)))
        if c is None:
            raise ModelError(
                f"MIHGNN: no in_channels for node type '{t}' of {graph.robot}; give it by type "
                f"('{t}') or by kind ('{_kind(graph, t)}')"
            )
        if isinstance(c, bool) or int(c) != c or c < 1:
            raise ModelError(f"MIHGNN: in_channels['{t}'] must be a positive integer, found {c!r}")
        out[t] = int(c)
    return out

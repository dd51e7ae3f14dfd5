r"""MI-HGNN as PyTorch Geometric modules: the reference implementation and its batches.

:class:`PyGMIHGNN` is the network of the paper written the way the original code writes it
(``HeteroDictLinear`` encoders, ``HeteroConv`` of ``GraphConv(aggr="add")`` summed with
``aggr="sum"``, a ``HeteroDictLinear`` decoder), running on ``HeteroData`` batches. It holds the
same parameters as :class:`~morphgnn.models.MIHGNN`, so weights convert both ways exactly.
``GraphConv`` computes :math:`\mathbf{W}_1 \mathbf{x}_i + \mathbf{W}_2 \sum_j \mathbf{x}_j`
with ``lin_root`` (:math:`\mathbf{W}_1`, no bias) and ``lin_rel`` (:math:`\mathbf{W}_2`, bias).
"""

from __future__ import annotations

from typing import Mapping

import torch
from torch import Tensor, nn

from ..errors import ModelError
from ..graph.morphology import MorphologyGraph
from .mihgnn import DEFAULT_IN_CHANNELS, MIHGNN, _kind, _resolve_channels, edge_key

__all__ = ["PyGMIHGNN", "to_mihgnn", "hetero_batch", "hetero_samples"]


class PyGMIHGNN(nn.Module):
    r"""MI-HGNN (Butterfield et al., eq. 4-5) in PyTorch Geometric modules:

    .. math::
        \mathbf{v}_i' = \varphi\Big(\sum_{\mathcal{R} = \langle A, \phi(v_i)\rangle}
        \mathbf{W}_{\mathcal{R},1}\mathbf{v}_i
        + \mathbf{W}_{\mathcal{R},2} \sum_{j \in N_A(i)} \mathbf{v}_j + \mathbf{b}_{\mathcal{R}}\Big)

    Args:
        graph (MorphologyGraph): the robot's graph (node and edge types, foot order).
        in_channels (Mapping[str, int], optional): input size per node type or per kind
            (default: ``{"base": 900, "joint": 300, "foot": 900}``).
        hidden_channels (int, optional): embedding size (default: ``128``).
        num_layers (int, optional): message-passing layers (default: ``8``).
        out_channels (int, optional): outputs per foot (default: ``2``).

    Shapes:
        - **input:** ``x_dict`` node type -> :math:`(\sum_b n_A, F_A)`, ``edge_index_dict``
          edge type -> :math:`(2, E)`
        - **output:** foot node type -> :math:`(\sum_b n_F, n_y)`; :meth:`predict` gives
          :math:`(B, n_\text{feet}, n_y)` in ``graph.feet`` order
    """

    input_format = "hetero_data"

    def __init__(
        self,
        graph: MorphologyGraph,
        in_channels: Mapping[str, int] | None = None,
        hidden_channels: int = 128,
        num_layers: int = 8,
        out_channels: int = 2,
    ) -> None:
        super().__init__()
        from torch_geometric.nn import GraphConv, HeteroConv, HeteroDictLinear

        self.graph = graph
        self.in_channels = _resolve_channels(graph, in_channels or DEFAULT_IN_CHANNELS)
        self.hidden_channels = int(hidden_channels)
        self.num_layers = int(num_layers)
        self.out_channels = int(out_channels)
        self.foot_types = tuple(t for t in graph.types if _kind(graph, t) == "foot")
        h = self.hidden_channels
        self.encoder = HeteroDictLinear(dict(self.in_channels), h)
        self.convs = nn.ModuleList(
            HeteroConv({et: GraphConv(h, h, aggr="add") for et in graph.edge_types}, aggr="sum")
            for _ in range(self.num_layers)
        )
        self.decoder = HeteroDictLinear({t: h for t in self.foot_types}, self.out_channels)

    def forward(self, x_dict: Mapping[str, Tensor], edge_index_dict: Mapping) -> dict[str, Tensor]:
        x = {t: v.relu() for t, v in self.encoder(dict(x_dict)).items()}
        for conv in self.convs:
            x = {t: v.relu() for t, v in conv(x, dict(edge_index_dict)).items()}
        return self.decoder({t: x[t] for t in self.foot_types})

    def predict(self, batch) -> Tensor:
        """Outputs ``[B, n_feet, out]`` in ``graph.feet`` order for a batch of identical graphs."""
        out = self(batch.x_dict, batch.edge_index_dict)
        g = self.graph
        size = batch.num_graphs if hasattr(batch, "num_graphs") else 1
        parts = [out[t].view(size, g.num_nodes_of(t), -1) for t in self.foot_types]
        y = torch.cat(parts, dim=1)
        pos, o = {}, 0
        for t in self.foot_types:
            for i in range(g.num_nodes_of(t)):
                pos[(t, i)] = o
                o += 1
        perm = [pos[g.local_index(f)] for f in g.feet]
        if perm != list(range(len(perm))):
            y = y[:, perm]
        return y

    # -- conversion ---------------------------------------------------------------------------
    @classmethod
    def from_mihgnn(cls, model: MIHGNN) -> PyGMIHGNN:
        """A PyG copy of ``model`` (same graph, configuration and weights)."""
        pyg = cls(
            model.graph,
            model.in_channels,
            model.hidden_channels,
            model.num_layers,
            model.out_channels,
        )
        pyg.load_state_dict(_to_pyg_state(model.state_dict(), model.graph))
        param = next(model.parameters())
        return pyg.to(device=param.device, dtype=param.dtype)

    def to_mihgnn(self, graph: MorphologyGraph | None = None) -> MIHGNN:
        """The fast :class:`~morphgnn.models.MIHGNN` with these weights."""
        return to_mihgnn(self, graph)


def to_mihgnn(pyg: PyGMIHGNN, graph: MorphologyGraph | None = None) -> MIHGNN:
    """Convert a :class:`PyGMIHGNN` into a :class:`~morphgnn.models.MIHGNN` with its weights."""
    graph = graph or pyg.graph
    if tuple(graph.edge_types) != tuple(pyg.graph.edge_types) or tuple(graph.types) != tuple(
        pyg.graph.types
    ):
        raise ModelError(
            f"to_mihgnn: the PyG model was built for {pyg.graph.robot} (types "
            f"{', '.join(pyg.graph.types)}), not for {graph.robot} ({', '.join(graph.types)})"
        )
    model = MIHGNN(graph, pyg.in_channels, pyg.hidden_channels, pyg.num_layers, pyg.out_channels)
    model.load_state_dict(_from_pyg_state(pyg.state_dict(), graph))
    param = next(pyg.parameters())
    return model.to(device=param.device, dtype=param.dtype)


def _key_pairs(graph: MorphologyGraph, sd: Mapping[str, Tensor]) -> list[tuple[str, str]]:
    """``(MIHGNN key, PyGMIHGNN key)`` for every parameter."""
    from torch_geometric.nn.module_dict import ModuleDict

    pairs = []
    for t in graph.types:
        for p in ("weight", "bias"):
            pairs.append((f"encoders.{t}.{p}", f"encoder.lins.{t}.{p}"))
    layers = sorted({int(k.split(".")[1]) for k in sd if k.startswith("convs.")})
    for layer in layers:
        for et in graph.edge_types:
            ours = f"convs.{layer}.edges.{edge_key(et)}"
            theirs = f"convs.{layer}.convs.{ModuleDict.to_internal_key(et)}"
            pairs += [
                (f"{ours}.lin_rel.weight", f"{theirs}.lin_rel.weight"),
                (f"{ours}.lin_rel.bias", f"{theirs}.lin_rel.bias"),
                (f"{ours}.lin_root.weight", f"{theirs}.lin_root.weight"),
            ]
    feet = [t for t in graph.types if _kind(graph, t) == "foot"]
    for t in feet:
        for p in ("weight", "bias"):
            pairs.append((f"decoders.{t}.{p}", f"decoder.lins.{t}.{p}"))
    return pairs


def _to_pyg_state(sd: Mapping[str, Tensor], graph: MorphologyGraph) -> dict[str, Tensor]:
    return {theirs: sd[ours].clone() for ours, theirs in _key_pairs(graph, sd)}


def _from_pyg_state(sd: Mapping[str, Tensor], graph: MorphologyGraph) -> dict[str, Tensor]:
    return {ours: sd[theirs].clone() for ours, theirs in _key_pairs(graph, sd)}


# -- HeteroData batches -----------------------------------------------------------------------
def hetero_samples(graph: MorphologyGraph, x: Mapping[str, Tensor], y: Tensor | None = None):
    """One ``HeteroData`` per sample of the dense batch ``x`` (node type -> ``[B, n, F]``).

    ``y`` (``[B, n_feet, ...]`` in ``graph.feet`` order), if given, is stored per foot type as
    ``data[foot_type].y`` in local order.
    """
    batch = next(iter(x.values())).shape[0]
    out = []
    for b in range(batch):
        data = graph.to_hetero_data({t: v[b] for t, v in x.items()})
        if y is not None:
            for t in x:
                if _kind(graph, t) == "foot":
                    idx = [graph.feet.index(n) for n in graph.nodes_of(t)]
                    data[t].y = y[b, idx]
        out.append(data)
    return out


def hetero_batch(graph: MorphologyGraph, x: Mapping[str, Tensor], y: Tensor | None = None):
    """The dense batch ``x`` as one collated PyG ``Batch`` of ``HeteroData``."""
    from torch_geometric.data import Batch

    return Batch.from_data_list(hetero_samples(graph, x, y))

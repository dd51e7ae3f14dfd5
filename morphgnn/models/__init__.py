"""Graph models: MI-HGNN (fast dense engine) and its PyTorch Geometric reference."""

from __future__ import annotations

from .mihgnn import MIHGNN, MIHGNNConv, num_parameters

__all__ = ["MIHGNN", "MIHGNNConv", "num_parameters", "PyGMIHGNN"]


def __getattr__(name: str):
    if name == "PyGMIHGNN":  # imports torch_geometric lazily
        from .pyg import PyGMIHGNN

        return PyGMIHGNN
    raise AttributeError(f"module 'morphgnn.models' has no attribute {name!r}")

"""Morphology graphs: from a robot's kinematic tree to a typed heterogeneous graph."""

from __future__ import annotations

from .build import build_graph
from .morphology import KINDS, RELATION, Branch, MorphologyGraph

__all__ = ["Branch", "MorphologyGraph", "build_graph", "KINDS", "RELATION"]

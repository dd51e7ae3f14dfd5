"""The first-party robot catalogue of morphgnn.

Registers, through the ``morphgnn.robots`` entry-point group, the MIT Mini-Cheetah (whose
description ships with morphgnn) and the quadrupeds, bipeds, humanoids and manipulators of
example-robot-data. Each robot is a YAML spec in ``specs/``.
"""

from __future__ import annotations

__version__ = "0.1.0"

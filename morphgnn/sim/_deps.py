"""Lazy import of the optional simulation dependency (MuJoCo)."""

from __future__ import annotations

from types import ModuleType

from ..errors import MorphGNNError

__all__ = ["require_mujoco", "SimulationError"]

INSTALL_HINT = "pip install 'morphgnn[sim]'"


class SimulationError(MorphGNNError):
    """The simulator is missing, or a simulation request cannot be carried out."""


def require_mujoco() -> ModuleType:
    """Import and return :mod:`mujoco`, or raise :class:`SimulationError` with the install hint."""
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - exercised only without mujoco
        raise SimulationError(
            f"simulation needs MuJoCo, which is not installed ({exc}); install it with "
            f"{INSTALL_HINT}"
        ) from None
    return mujoco

"""The exception family of morphgnn.

Every error a user can cause is a :class:`MorphGNNError`; the CLI prints its message on one line
and exits with status 2. Messages name the file, the element, the value found and the fix.
"""

from __future__ import annotations

__all__ = [
    "MorphGNNError",
    "DescriptionError",
    "RobotSpecError",
    "RecipeError",
    "PluginError",
    "DataError",
    "ModelError",
]


class MorphGNNError(Exception):
    """Base class of every user-facing morphgnn error."""


class DescriptionError(MorphGNNError):
    """A robot description (URDF / xacro) is missing, malformed or not a kinematic tree."""


class RobotSpecError(MorphGNNError):
    """A robot spec names a base, foot, joint or leg that its description does not have."""


class RecipeError(MorphGNNError):
    """A training recipe is malformed, incomplete or names an unknown component."""


class PluginError(MorphGNNError):
    """A plugin failed to load, or two distributions register the same name."""


class DataError(MorphGNNError):
    """A recording or dataset file is missing, malformed or inconsistent."""


class ModelError(MorphGNNError):
    """A model was given inputs that do not fit its graph or configuration."""


def collect(problems: list[str], error: type[MorphGNNError], header: str = "") -> None:
    """Raise ``error`` once with every collected problem, or do nothing if there are none."""
    if not problems:
        return
    if len(problems) == 1:
        raise error(f"{header}{problems[0]}")
    raise error(header + "; ".join(problems))

"""Training from recipes with Lightning: recipes, the module and datamodule, runs and sweeps.

Importing this package is cheap; Lightning is imported when a module that needs it is used.
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "Recipe",
    "load_recipe",
    "MorphGNNModule",
    "MorphGNNDataModule",
    "RunDir",
    "RunResult",
    "build",
    "fit",
    "evaluate",
    "predict",
    "load_sweep",
    "run_sweep",
]

_LAZY = {
    "Recipe": "recipe", "load_recipe": "recipe",
    "MorphGNNModule": "module", "MorphGNNDataModule": "datamodule",
    "RunDir": "rundir",
    "RunResult": "run", "build": "build", "fit": "run", "evaluate": "run", "predict": "run",
    "load_sweep": "sweep", "run_sweep": "sweep",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

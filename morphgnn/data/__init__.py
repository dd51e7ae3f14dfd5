"""Recordings, window datasets, normalisation, sensor maps, features and the dataset loaders.

Importing this package loads only :mod:`numpy`-level modules eagerly; the rest is imported on
first attribute access.
"""

from __future__ import annotations

import importlib
from typing import Any

from .recording import Recording

__all__ = [
    "Recording",
    "WindowStore",
    "WindowDataset",
    "window_count",
    "split_point",
    "SensorMap",
    "SensorLayout",
    "load_sensor_map",
    "get_sensor_map",
    "standard_map",
    "FeatureBuilder",
    "FeatureBatch",
    "WindowNormalizer",
    "DatasetNormalizer",
    "NoNormalizer",
    "make_normalizer",
    "window_zscore",
    "FootKinematics",
    "add_foot_features",
    "DatasetSpec",
    "RecordingInfo",
    "RecordingDataset",
    "MINI_CHEETAH_CONTACT",
    "A1_GRF",
    "folder_dataset",
    "write_manifest",
    "read_mat",
    "read_quadsdk_bag",
    "open_dataset",
]

_LAZY = {
    "WindowStore": "windows",
    "WindowDataset": "windows",
    "window_count": "windows",
    "split_point": "windows",
    "SensorMap": "sensor_map",
    "SensorLayout": "sensor_map",
    "load_sensor_map": "sensor_map",
    "get_sensor_map": "sensor_map",
    "standard_map": "sensor_map",
    "FeatureBuilder": "features",
    "FeatureBatch": "features",
    "WindowNormalizer": "normalize",
    "DatasetNormalizer": "normalize",
    "NoNormalizer": "normalize",
    "make_normalizer": "normalize",
    "window_zscore": "normalize",
    "FootKinematics": "kinematics",
    "add_foot_features": "kinematics",
    "DatasetSpec": "dataset",
    "RecordingInfo": "dataset",
    "RecordingDataset": "dataset",
    "MINI_CHEETAH_CONTACT": "catalogue",
    "A1_GRF": "catalogue",
    "folder_dataset": "folder",
    "write_manifest": "folder",
    "read_mat": "mini_cheetah",
    "read_quadsdk_bag": "a1_grf",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def open_dataset(name: str, root: Any = None, **options: Any) -> Any:
    """Open the dataset registered as ``name`` (``morphgnn.datasets`` entry points).

    ``mini_cheetah_contact`` and ``a1_grf`` are always known; ``folder`` needs ``root``.
    """
    from ..registry import DATASETS
    from .catalogue import SPECS

    if name in SPECS and name not in DATASETS:
        return SPECS[name](root, **options)
    factory = DATASETS.get(name)
    return factory(root, **options)

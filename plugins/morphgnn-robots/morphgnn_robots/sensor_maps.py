"""First-party sensor maps, loaded from the YAML files of ``morphgnn_robots/sensors/``.

Each function is an entry point of the group ``morphgnn.sensor_maps``; it reads its YAML file
on first call only.
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files

__all__ = ["mini_cheetah_contact", "a1_quadsdk", "path_of"]


def path_of(name: str):
    """The packaged YAML file of the sensor map ``name``."""
    return files(__package__).joinpath("sensors", f"{name}.yaml")


@cache
def _load(name: str):
    from morphgnn.data.sensor_map import load_sensor_map

    return load_sensor_map(path_of(name))


def mini_cheetah_contact():
    """The Mini-Cheetah contact dataset's map (``sensors/mini_cheetah_contact.yaml``)."""
    return _load("mini_cheetah_contact")


def a1_quadsdk():
    """The A1 Quad-SDK GRF dataset's map (``sensors/a1_quadsdk.yaml``)."""
    return _load("a1_quadsdk")

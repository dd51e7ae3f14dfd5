"""Robot specs of the catalogue, loaded on first access.

Every entry point ``NAME = morphgnn_robots.catalogue:NAME`` resolves through this module's
``__getattr__`` to the :class:`~morphgnn.RobotSpec` read from ``specs/NAME.yaml`` (or, for robots
whose description ships with morphgnn, from ``morphgnn._robots``).
"""

from __future__ import annotations

from functools import cache
from importlib import resources

from morphgnn import RobotSpec

#: Robots whose description and spec ship with morphgnn itself (``robots/``).
SHIPPED_WITH_MORPHGNN = {"mini_cheetah": "mini_cheetah_description/robot.yaml"}


def spec_names() -> list[str]:
    """Names of every spec in the catalogue."""
    own = [p.name[: -len(".yaml")] for p in resources.files(__package__).joinpath("specs").iterdir()
           if p.name.endswith(".yaml")]
    return sorted(set(own) | set(SHIPPED_WITH_MORPHGNN))


@cache
def _load(name: str) -> RobotSpec:
    if name in SHIPPED_WITH_MORPHGNN:
        path = resources.files("morphgnn._robots").joinpath(SHIPPED_WITH_MORPHGNN[name])
    else:
        path = resources.files(__package__).joinpath("specs", f"{name}.yaml")
    with resources.as_file(path) as file:
        return RobotSpec.from_yaml(file)


def __getattr__(name: str) -> RobotSpec:
    if name.startswith("__"):
        raise AttributeError(name)
    if name not in spec_names():
        raise AttributeError(f"the morphgnn-robots catalogue has no robot '{name}'")
    return _load(name)

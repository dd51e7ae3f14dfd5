"""An example morphgnn robot plugin: a hexapod whose xacro description ships in this package.

The entry point ``hexapod = morphgnn_hexapod:spec`` makes ``morphgnn.load_robot("hexapod")`` work
once this distribution is installed; ``spec`` is called on first use only.
"""

from __future__ import annotations

from importlib import resources

from morphgnn import RobotSpec


def spec() -> RobotSpec:
    """The hexapod's robot spec, its description path resolved inside this package."""
    path = resources.files(__package__).joinpath("hexapod.yaml")
    with resources.as_file(path) as file:
        return RobotSpec.from_yaml(file)

"""Packaging glue: the ``robots/`` folder is installed as the package ``morphgnn._robots``.

Everything else is declared in pyproject.toml.
"""

from setuptools import find_namespace_packages, find_packages, setup

robot_packages = ["morphgnn._robots"] + [
    "morphgnn._robots." + name for name in find_namespace_packages("robots")
]

setup(
    packages=find_packages(include=["morphgnn", "morphgnn.*"]) + robot_packages,
    package_dir={"morphgnn._robots": "robots"},
)

"""Robot descriptions: safe URDF / xacro loading and the parsed kinematic structure."""

from __future__ import annotations

from .loader import default_search_paths, load_description, resolve_uri
from .model import Description, Inertial, Joint, Link

__all__ = [
    "Description",
    "Inertial",
    "Joint",
    "Link",
    "default_search_paths",
    "load_description",
    "resolve_uri",
]

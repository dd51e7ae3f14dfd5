"""A dataset from a folder of project ``.npz`` recordings and a manifest.

The manifest (``manifest.yaml``, ``manifest.yml`` or ``manifest.json`` in the folder) assigns
each recording a role::

    name: go1_flat            # optional (default: the folder name)
    robot: go1                # optional (default: the first recording's robot)
    sensor_map: standard_contact  # registry name, or a YAML path relative to the manifest
    history: 150              # optional window length
    normalize: window         # optional: window | dataset | none
    imu_frame: body           # optional: body | world
    val_fraction: 0.15        # optional default for role 'train' recordings
    recordings:
      - file: run_000.npz     # relative to the folder
        role: train           # train (split in time) | val (whole) | test (whole)
      - file: run_001.npz
        role: train
        val_fraction: 0.2     # overrides the default
      - file: run_002.npz
        name: rough_test      # optional (default: the file stem)
        role: test
        groups: [unseen_terrain]   # optional test groups

:func:`write_manifest` writes one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

from ..errors import DataError, collect
from ..registry import closest
from .dataset import IMU_FRAMES, ROLES, DatasetSpec, RecordingDataset, RecordingInfo
from .normalize import NORMALIZE_MODES
from .recording import Recording

__all__ = ["folder_dataset", "read_manifest", "write_manifest", "MANIFEST_NAMES"]

#: File names looked for, in order.
MANIFEST_NAMES = ("manifest.yaml", "manifest.yml", "manifest.json")
_KEYS = (
    "name",
    "robot",
    "sensor_map",
    "history",
    "normalize",
    "imu_frame",
    "val_fraction",
    "recordings",
    "description",
)
_REC_KEYS = ("file", "name", "role", "val_fraction", "groups", "meta")


def _find(root: Path, manifest: str | os.PathLike[str] | None) -> Path:
    if manifest is not None:
        path = Path(manifest)
        path = path if path.is_absolute() or path.exists() else root / path
        if not path.is_file():
            raise DataError(f"{path}: manifest not found")
        return path
    for name in MANIFEST_NAMES:
        if (root / name).is_file():
            return root / name
    raise DataError(f"{root}: no manifest ({' or '.join(MANIFEST_NAMES)}); see docs/datasets.md")


def read_manifest(root: str | os.PathLike[str], manifest: Any = None) -> DatasetSpec:
    """The :class:`DatasetSpec` a folder's manifest describes (every problem reported at once)."""
    root = Path(root).expanduser()
    path = _find(root, manifest)
    text = path.read_text(encoding="utf-8")
    try:
        if path.suffix == ".json":
            doc = json.loads(text)
        else:
            import yaml

            doc = yaml.safe_load(text)
    except Exception as exc:  # json and yaml raise their own error families
        raise DataError(f"{path}: cannot parse the manifest ({str(exc).splitlines()[0]})") from None
    if not isinstance(doc, Mapping):
        raise DataError(f"{path}: the manifest must be a mapping")
    problems: list[str] = []
    for key in doc:
        if key not in _KEYS:
            problems.append(f"unknown key '{key}'{closest(str(key), _KEYS)}")
    default_vf = doc.get("val_fraction", 0.0)
    rows = doc.get("recordings")
    if not isinstance(rows, list) or not rows:
        problems.append("'recordings' must be a non-empty list")
        rows = []
    infos = []
    for i, row in enumerate(rows):
        at = f"recordings[{i}]"
        if not isinstance(row, Mapping) or "file" not in row:
            problems.append(f"{at}: needs at least 'file' and 'role'")
            continue
        extra = sorted(set(row) - set(_REC_KEYS))
        if extra:
            problems.append(f"{at}: unknown key(s) {', '.join(extra)}")
        role = row.get("role")
        if role not in ROLES:
            problems.append(f"{at}: role {role!r} is not one of {', '.join(ROLES)}")
            continue
        file = str(row["file"])
        if not (root / file).is_file():
            problems.append(f"{at}: file '{file}' not found in {root}")
        groups = row.get("groups", ())
        groups = [groups] if isinstance(groups, str) else list(groups or ())
        vf = row.get("val_fraction", default_vf if role == "train" else 0.0)
        try:
            infos.append(
                RecordingInfo(
                    name=str(row.get("name") or Path(file).stem),
                    file=file,
                    role=role,
                    val_fraction=float(vf),
                    groups=tuple(map(str, groups)),
                    meta=dict(row.get("meta") or {}),
                )
            )
        except DataError as exc:
            problems.append(f"{at}: {exc}")
    normalize = doc.get("normalize", "window")
    if normalize not in NORMALIZE_MODES:
        problems.append(f"normalize {normalize!r} is not one of {', '.join(NORMALIZE_MODES)}")
    imu_frame = doc.get("imu_frame", "body")
    if imu_frame not in IMU_FRAMES:
        problems.append(f"imu_frame {imu_frame!r} is not one of {', '.join(IMU_FRAMES)}")
    collect(problems, DataError, f"{path}: ")
    robot = doc.get("robot") or Recording.load(root / infos[0].file).robot
    if not robot:
        raise DataError(f"{path}: no 'robot' and the recordings do not name one")
    smap = str(doc.get("sensor_map") or "standard_contact")
    if smap.endswith((".yaml", ".yml")) and not Path(smap).is_absolute():
        smap = str(path.parent / smap)
    try:
        return DatasetSpec(
            name=str(doc.get("name") or root.name),
            robot=str(robot),
            sensor_map=smap,
            reader="npz",
            recordings=tuple(infos),
            history=int(doc.get("history", 150)),
            normalize=normalize,
            imu_frame=imu_frame,
            description=str(doc.get("description", "")),
        )
    except DataError as exc:
        raise DataError(f"{path}: {exc}") from None


def folder_dataset(
    root: str | os.PathLike[str], manifest: Any = None, **options: Any
) -> RecordingDataset:
    """Open a folder of recordings as a :class:`RecordingDataset` (entry point ``folder``)."""
    return RecordingDataset(read_manifest(root, manifest), root, **options)


def write_manifest(
    root: str | os.PathLike[str],
    recordings: Sequence[Mapping[str, Any]],
    **fields: Any,
) -> Path:
    """Write ``root/manifest.yaml`` for ``recordings`` (dicts with ``file``, ``role``, ...).

    Extra keyword arguments (``robot``, ``sensor_map``, ``val_fraction``, ...) become top-level
    keys. The manifest is checked by reading it back.
    """
    import yaml

    root = Path(root).expanduser()
    doc = {k: v for k, v in fields.items() if v is not None}
    doc["recordings"] = [dict(r) for r in recordings]
    path = root / "manifest.yaml"
    root.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    read_manifest(root, path)
    return path

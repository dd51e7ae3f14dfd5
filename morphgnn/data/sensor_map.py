r"""Declarative sensor-to-node maps: which recording columns feed which graph node, by name.

A sensor map is a YAML file (first-party maps ship in ``morphgnn_robots/sensors/``) loaded into a
frozen :class:`SensorMap`. It has up to five sections:

``source``
    how the fields of a raw file (``.mat`` keys, ROS message fields) become standard channels,
    naming every column by its joint / foot name in the description, in the file's order.
``inputs``
    the node inputs per node kind (``base``, ``joint``, ``foot``): a list of entries, each
    ``{channel: [column, ...]}`` or ``{constant: value}``; ``{joint}``, ``{foot}`` and
    ``{name}`` in a column stand for the node's description name.
``nodes``
    optional per-node overrides of ``inputs`` (keyed by node name).
``labels``
    one entry ``{channel: [template]}`` expanded over the feet, in ``graph.feet`` order.
``sequence``
    the flat per-step input of the sequence baselines, a list of entries; a template with
    ``{joint}`` / ``{foot}`` expands over the graph's joints / feet (graph order).

:meth:`SensorMap.bind` checks every name against a :class:`~morphgnn.graph.MorphologyGraph` and
returns a :class:`SensorLayout` with the index tensors the feature builder and the streaming
estimator use.

Sample vector (the column order of a window, ``C`` columns): the ``sequence`` columns first, in
their listed order, then every further node-input column in the order nodes are visited (graph
order) and their entries listed. Node features concatenate, over a node's entries in listed
order, each column's ``H`` steps oldest first, or a constant's single value.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping, Sequence

import numpy as np
import torch

from ..errors import DataError, collect
from ..registry import SENSOR_MAPS, closest
from .recording import Recording

__all__ = [
    "Entry",
    "SourceField",
    "SensorMap",
    "SensorLayout",
    "load_sensor_map",
    "get_sensor_map",
    "standard_map",
    "standard_contact",
    "standard_grf",
    "JOINT_CHANNELS",
    "FOOT_CHANNELS",
    "DERIVED_CHANNELS",
]

#: Channels whose columns are named by joint names.
JOINT_CHANNELS = frozenset({"q", "qd", "qdd", "tau"})
#: Channels whose columns are named by foot names (optionally with ``.x``/``.y``/``.z``).
FOOT_CHANNELS = frozenset({"contact", "foot_pos", "foot_vel", "grf"})
#: Channels a dataset can compute (by forward kinematics) when a recording lacks them.
DERIVED_CHANNELS = frozenset({"foot_pos", "foot_vel"})

_KINDS = ("base", "joint", "foot")
_SECTIONS = (
    "name",
    "robot",
    "description",
    "rate",
    "source",
    "inputs",
    "nodes",
    "labels",
    "sequence",
)
_PLACEHOLDER = re.compile(r"\{(joint|foot|name)\}")


@dataclass(frozen=True)
class Entry:
    """One input entry: columns of a channel, or a constant.

    Attributes:
        channel (str or None): the channel (``None`` for a constant).
        columns (tuple[str, ...]): column names or templates.
        value (float or None): the constant's value.
        where (str): where the entry was written (``inputs.joint[0]``), for messages.
    """

    channel: str | None
    columns: tuple[str, ...] = ()
    value: float | None = None
    where: str = ""

    @property
    def is_constant(self) -> bool:
        return self.channel is None


@dataclass(frozen=True)
class SourceField:
    """A raw field and the standard channel (with named columns) it becomes."""

    key: str
    channel: str
    columns: tuple[str, ...]
    optional: bool = False


@dataclass(frozen=True, eq=False)
class SensorMap:
    """A frozen, declarative sensor-to-node map (see the module docstring for the sections).

    Args:
        name (str): the map's name (``mini_cheetah_contact``).
        robot (str): registry name of the robot it is written for.
        inputs (Mapping[str, tuple[Entry, ...]]): node kind -> entries.
        labels (Entry or None): the label entry (expanded over the feet).
        sequence (tuple[Entry, ...]): the flat sequence entries.
        source (tuple[SourceField, ...]): raw field -> channel conversions.
        nodes (Mapping[str, tuple[Entry, ...]]): per-node overrides.
        rate (float or None): the nominal sample rate, Hz.
        description (str): free text.
        path (str): the YAML file (or ``<name>`` for maps built in code), used in messages.
    """

    name: str
    robot: str = ""
    inputs: Mapping[str, tuple[Entry, ...]] = field(default_factory=dict)
    labels: Entry | None = None
    sequence: tuple[Entry, ...] = ()
    source: tuple[SourceField, ...] = ()
    nodes: Mapping[str, tuple[Entry, ...]] = field(default_factory=dict)
    rate: float | None = None
    description: str = ""
    path: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "inputs", MappingProxyType(dict(self.inputs)))
        object.__setattr__(self, "nodes", MappingProxyType(dict(self.nodes)))
        object.__setattr__(self, "sequence", tuple(self.sequence))
        object.__setattr__(self, "source", tuple(self.source))
        object.__setattr__(self, "path", self.path or f"<sensor map {self.name}>")

    # -- raw files ----------------------------------------------------------------------------
    def source_field(self, key: str) -> SourceField:
        for f in self.source:
            if f.key == key:
                return f
        keys = [f.key for f in self.source]
        raise DataError(f"{self.path}: no source field '{key}'{closest(key, keys)}")

    def to_recording(
        self,
        name: str,
        fields: Mapping[str, np.ndarray],
        rate: float,
        *,
        source: str,
        extra: Mapping[str, tuple[np.ndarray, Sequence[str]]] | None = None,
        meta: Mapping[str, Any] | None = None,
    ) -> Recording:
        """Build a :class:`Recording` from raw ``fields`` as the ``source`` section says.

        Args:
            name (str): the recording name.
            fields (Mapping[str, ndarray]): raw field -> ``[T, k]`` (or ``[T]``) array.
            rate (float): sample rate, Hz.
            source (str): the raw file, for messages.
            extra (Mapping, optional): further channels ``name -> (array, columns)``.
            meta (Mapping, optional): recording metadata.
        """
        if not self.source:
            raise DataError(f"{self.path}: has no 'source' section to read raw files with")
        channels: dict[str, np.ndarray] = {}
        columns: dict[str, Sequence[str]] = {}
        problems = []
        for f in self.source:
            if f.key not in fields:
                if not f.optional:
                    problems.append(f"field '{f.key}' is missing (has: {', '.join(fields)})")
                continue
            arr = np.asarray(fields[f.key])
            arr = arr.reshape(len(arr), -1) if arr.ndim != 1 or len(f.columns) > 1 else arr
            k = arr.shape[1] if arr.ndim == 2 else 1
            if k != len(f.columns):
                problems.append(
                    f"field '{f.key}' has {k} column(s) but {self.path} names {len(f.columns)}"
                )
                continue
            channels[f.channel] = arr
            columns[f.channel] = f.columns
        for ch, (arr, cols) in dict(extra or {}).items():
            channels[ch] = arr
            columns[ch] = tuple(cols)
        collect(problems, DataError, f"{source}: ")
        return Recording(name, channels, columns, rate, self.robot, meta, source=source)

    # -- graph --------------------------------------------------------------------------------
    def bind(self, graph: Any) -> SensorLayout:
        """Check every name against ``graph`` and compute the index tensors."""
        return SensorLayout(self, graph)

    def with_labels(self, labels: Entry | None) -> SensorMap:
        """A copy with another label entry."""
        return _replace(self, labels=labels)

    def __repr__(self) -> str:
        return f"SensorMap({self.name!r}, robot={self.robot!r}, path={self.path!r})"


def _replace(m: SensorMap, **changes: Any) -> SensorMap:
    kw = {
        k: getattr(m, k)
        for k in (
            "name",
            "robot",
            "inputs",
            "labels",
            "sequence",
            "source",
            "nodes",
            "rate",
            "description",
            "path",
        )
    }
    kw.update(changes)
    return SensorMap(**kw)


# -- expanded layout --------------------------------------------------------------------------
Column = tuple[str, str]


class SensorLayout:
    r"""A sensor map bound to a graph: the sample vector and the index tensors.

    Attributes:
        columns (tuple[tuple[str, str], ...]): the sample vector, ``(channel, column)`` pairs.
        sequence_size (int): the flat sequence is ``columns[:sequence_size]``.
        label_columns (tuple[tuple[str, str], ...]): one label column per foot, in
            ``graph.feet`` order.
        node_columns (dict[str, LongTensor]): node type -> ``[n_nodes, c]`` positions in the
            sample vector of each node's inputs, in listed order, ``-1`` for a constant.
        node_constants (dict[str, Tensor]): node type -> ``[n_nodes, c]`` constant values
            (``0`` where the input is a column).

    Shapes:
        - **node_columns[t]:** :math:`(n_t, c_t)`
    """

    def __init__(self, sensor_map: SensorMap, graph: Any) -> None:
        self.sensor_map = sensor_map
        self.graph = graph
        problems: list[str] = []
        self._names = {
            "joint": {graph.description_names.get(n, n) for n in graph.joints},
            "foot": {graph.description_names.get(n, n) for n in graph.feet},
        }
        node_items = self._expand_nodes(problems)
        sequence = self._expand_sequence(problems)
        labels = self._expand_labels(problems)
        for ch, col, where in [*sequence, *labels] + [
            (it[0], it[1], it[2]) for items in node_items.values() for it in items if it[0]
        ]:
            self._check_name(ch, col, where, problems)
        for f in sensor_map.source:
            for col in f.columns:
                self._check_name(f.channel, col, f"source.{f.key}", problems)
        columns: list[Column] = []
        seen: dict[Column, int] = {}
        for ch, col, where in sequence:
            if (ch, col) in seen:
                problems.append(f"{where}: column {ch}[{col}] appears twice in the sequence")
                continue
            seen[(ch, col)] = len(columns)
            columns.append((ch, col))
        self.sequence_size = len(columns)
        for items in node_items.values():
            for ch, col, _ in items:
                if ch is not None and (ch, col) not in seen:
                    seen[(ch, col)] = len(columns)
                    columns.append((ch, col))
        self.columns: tuple[Column, ...] = tuple(columns)
        self.label_columns: tuple[Column, ...] = tuple((ch, col) for ch, col, _ in labels)
        self._check_source(problems)
        self.node_columns: dict[str, torch.Tensor] = {}
        self.node_constants: dict[str, torch.Tensor] = {}
        self._node_entries: dict[str, list[tuple]] = {}
        for t in graph.types:
            self._build_type(t, node_items, seen, problems)
        collect(problems, DataError, f"{sensor_map.path}: ")

    # -- expansion ----------------------------------------------------------------------------
    def _expand_nodes(self, problems: list[str]) -> dict[str, list[tuple]]:
        g, m = self.graph, self.sensor_map
        unknown = sorted(set(m.nodes) - set(g.node_names))
        for n in unknown:
            problems.append(f"nodes.{n}: not a node of {g.robot}{closest(n, g.node_names)}")
        out: dict[str, list[tuple]] = {}
        for name, kind in zip(g.node_names, g.node_kinds):
            entries = m.nodes.get(name)
            if entries is None:
                entries = m.inputs.get(kind)
                if entries is None:
                    problems.append(
                        f"inputs.{kind}: missing; every {kind} node needs inputs "
                        "(write '- constant: 1.0' for a node without sensors)"
                    )
                    out[name] = []
                    continue
            desc = g.description_names.get(name, name)
            items = []
            for e in entries:
                if e.is_constant:
                    items.append((None, float(e.value), e.where))
                else:
                    items.extend((e.channel, _fill(c, desc), e.where) for c in e.columns)
            out[name] = items
        return out

    def _expand_sequence(self, problems: list[str]) -> list[tuple[str, str, str]]:
        out = []
        for e in self.sensor_map.sequence:
            if e.is_constant:
                problems.append(f"{e.where}: a constant cannot be part of the sequence")
                continue
            out.extend((e.channel, col, e.where) for col in self._expand_over_graph(e.columns))
        return out

    def _expand_labels(self, problems: list[str]) -> list[tuple[str, str, str]]:
        e = self.sensor_map.labels
        if e is None:
            return []
        if e.is_constant or len(e.columns) != 1:
            problems.append(f"{e.where}: labels need one channel with one column template")
            return []
        g = self.graph
        return [
            (e.channel, _fill(e.columns[0], g.description_names.get(f, f)), e.where) for f in g.feet
        ]

    def _expand_over_graph(self, templates: Sequence[str]) -> list[str]:
        g = self.graph
        out: list[str] = []
        groups = {"joint": g.joints, "foot": g.feet}
        kinds = {m.group(1) for t in templates for m in _PLACEHOLDER.finditer(t)}
        if not kinds:
            return list(templates)
        kind = "joint" if "joint" in kinds else "foot"
        for node in groups[kind]:
            desc = g.description_names.get(node, node)
            out.extend(_fill(t, desc) for t in templates)
        return out

    # -- checks -------------------------------------------------------------------------------
    def _check_name(self, channel: str, column: str, where: str, problems: list[str]) -> None:
        kind = (
            "joint" if channel in JOINT_CHANNELS else "foot" if channel in FOOT_CHANNELS else None
        )
        if kind is None:
            return
        base = column
        if kind == "foot" and column not in self._names["foot"]:
            base = column.rsplit(".", 1)[0] if "." in column else column
        if base not in self._names[kind]:
            problems.append(
                f"{where}: '{base}' (column {channel}[{column}]) is not a {kind} of "
                f"{self.graph.robot}{closest(base, sorted(self._names[kind]))}"
            )

    def _check_source(self, problems: list[str]) -> None:
        m = self.sensor_map
        if not m.source:
            return
        produced: dict[str, set[str]] = {}
        for f in m.source:
            produced.setdefault(f.channel, set()).update(f.columns)
        for ch, col in (*self.columns, *self.label_columns):
            if ch in DERIVED_CHANNELS and ch not in produced:
                continue
            if col not in produced.get(ch, ()):
                have = sorted(produced.get(ch, ()))
                problems.append(
                    f"column {ch}[{col}] is used but no source field provides it"
                    + (closest(col, have) if have else f" (no source field gives channel '{ch}')")
                )

    def _build_type(self, t: str, node_items: dict, seen: dict, problems: list[str]) -> None:
        g = self.graph
        nodes = g.nodes_of(t)
        rows_idx, rows_val, pattern = [], [], None
        for n in nodes:
            items = node_items.get(n, [])
            idx = [-1 if ch is None else seen[(ch, col)] for ch, col, _ in items]
            val = [col if ch is None else 0.0 for ch, col, _ in items]
            shape = tuple(ch is None for ch, _, _ in items)
            if pattern is None:
                pattern = shape
            elif shape != pattern:
                problems.append(
                    f"node type '{t}': node '{n}' has {len(shape)} input(s) "
                    f"({sum(shape)} constant) but '{nodes[0]}' has {len(pattern)} "
                    f"({sum(pattern)} constant); nodes of one type need the same layout"
                )
                continue
            rows_idx.append(idx)
            rows_val.append(val)
        c = len(pattern or ())
        if c == 0 and nodes:
            problems.append(f"node type '{t}': its nodes have no inputs")
        self.node_columns[t] = torch.tensor(rows_idx, dtype=torch.long).reshape(len(rows_idx), c)
        self.node_constants[t] = torch.tensor(rows_val, dtype=torch.float32).reshape(
            len(rows_val), c
        )

    # -- views --------------------------------------------------------------------------------
    @property
    def num_columns(self) -> int:
        """Columns ``C`` of the sample vector."""
        return len(self.columns)

    @property
    def column_names(self) -> tuple[str, ...]:
        """The sample vector as ``channel[column]`` strings."""
        return tuple(f"{ch}[{col}]" for ch, col in self.columns)

    @property
    def sequence_columns(self) -> tuple[Column, ...]:
        """The flat sequence columns (a prefix of the sample vector)."""
        return self.columns[: self.sequence_size]

    def node_feature_sizes(self, history: int) -> dict[str, int]:
        """Node type -> feature size ``F``: ``H`` per column input, 1 per constant."""
        out = {}
        for t, cols in self.node_columns.items():
            row = cols[0].tolist() if cols.shape[0] else []
            out[t] = sum(history if c >= 0 else 1 for c in row)
        return out

    def channels(self) -> tuple[str, ...]:
        """Channels the sample vector and labels read."""
        return tuple(dict.fromkeys(ch for ch, _ in (*self.columns, *self.label_columns)))

    def sample(self, recording: Recording) -> np.ndarray:
        """The sample vectors of ``recording``, ``[T, C]`` float32."""
        return _gather(recording, self.columns)

    def targets(self, recording: Recording) -> np.ndarray:
        """The labels of ``recording`` in ``graph.feet`` order, ``[T, n_feet]`` float32."""
        if not self.label_columns:
            raise DataError(f"{self.sensor_map.path}: has no 'labels' section")
        return _gather(recording, self.label_columns)

    def __repr__(self) -> str:
        return (
            f"SensorLayout({self.sensor_map.name!r} on {self.graph.robot!r}, "
            f"C={self.num_columns}, sequence={self.sequence_size}, labels={len(self.label_columns)})"
        )


def _fill(template: str, name: str) -> str:
    return _PLACEHOLDER.sub(name, template)


def _gather(recording: Recording, columns: Sequence[Column]) -> np.ndarray:
    out = np.empty((recording.num_steps, len(columns)), dtype=np.float32)
    by_channel: dict[str, tuple[list[int], list[str]]] = {}
    for i, (ch, col) in enumerate(columns):
        pos, cols = by_channel.setdefault(ch, ([], []))
        pos.append(i)
        cols.append(col)
    for ch, (pos, cols) in by_channel.items():
        out[:, pos] = recording.select(ch, cols)
    return out


# -- YAML -------------------------------------------------------------------------------------
def load_sensor_map(path: str | os.PathLike[str]) -> SensorMap:
    """Read a sensor-map YAML file (every problem is reported at once)."""
    import yaml

    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise DataError(f"{path}: cannot read sensor map ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise DataError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    return sensor_map_from_dict(doc, str(path))


def sensor_map_from_dict(doc: Any, where: str) -> SensorMap:
    """Build a :class:`SensorMap` from a parsed YAML mapping; ``where`` names it in messages."""
    if not isinstance(doc, Mapping):
        raise DataError(f"{where}: a sensor map must be a mapping, found {type(doc).__name__}")
    problems: list[str] = []
    for key in doc:
        if key not in _SECTIONS:
            problems.append(f"unknown key '{key}'{closest(str(key), _SECTIONS)}")
    name = str(doc.get("name") or Path(where).stem)
    inputs: dict[str, tuple[Entry, ...]] = {}
    for kind, entries in dict(doc.get("inputs") or {}).items():
        if kind not in _KINDS:
            problems.append(f"inputs.{kind}: unknown node kind{closest(str(kind), _KINDS)}")
            continue
        inputs[kind] = _entries(entries, f"inputs.{kind}", problems)
    nodes = {
        str(n): _entries(e, f"nodes.{n}", problems) for n, e in dict(doc.get("nodes") or {}).items()
    }
    labels = None
    if doc.get("labels") is not None:
        got = _entries([doc["labels"]], "labels", problems)
        labels = got[0] if got else None
    sequence = _entries(doc.get("sequence") or [], "sequence", problems)
    source = _source(doc.get("source") or {}, problems)
    rate = doc.get("rate")
    if rate is not None and (not isinstance(rate, (int, float)) or rate <= 0):
        problems.append(f"rate: must be a positive number of Hz, found {rate!r}")
    collect(problems, DataError, f"{where}: ")
    return SensorMap(
        name=name,
        robot=str(doc.get("robot") or ""),
        inputs=inputs,
        labels=labels,
        sequence=sequence,
        source=source,
        nodes=nodes,
        rate=float(rate) if rate is not None else None,
        description=str(doc.get("description") or ""),
        path=where,
    )


def _entries(raw: Any, where: str, problems: list[str]) -> tuple[Entry, ...]:
    if not isinstance(raw, list):
        problems.append(f"{where}: must be a list of entries, found {type(raw).__name__}")
        return ()
    out = []
    for i, item in enumerate(raw):
        at = f"{where}[{i}]"
        if not isinstance(item, Mapping) or not item:
            problems.append(f"{at}: must be '{{channel: [columns]}}' or '{{constant: value}}'")
            continue
        if "channel" in item:
            ch, cols = item.get("channel"), item.get("columns")
            extra = set(item) - {"channel", "columns"}
        elif len(item) == 1:
            ch, cols = next(iter(item.items()))
            extra = set()
        else:
            problems.append(
                f"{at}: one entry per list item, found keys {', '.join(map(str, item))}"
            )
            continue
        if extra:
            problems.append(f"{at}: unknown key(s) {', '.join(sorted(map(str, extra)))}")
        if ch == "constant":
            if isinstance(cols, bool) or not isinstance(cols, (int, float)):
                problems.append(f"{at}: constant must be a number, found {cols!r}")
                continue
            out.append(Entry(None, (), float(cols), at))
            continue
        if isinstance(cols, str):
            cols = [cols]
        if not isinstance(cols, list) or not cols or not all(isinstance(c, str) for c in cols):
            problems.append(f"{at}: channel '{ch}' needs a non-empty list of column names")
            continue
        out.append(Entry(str(ch), tuple(cols), None, at))
    return tuple(out)


def _source(raw: Any, problems: list[str]) -> tuple[SourceField, ...]:
    if not isinstance(raw, Mapping):
        problems.append(f"source: must be a mapping of raw fields, found {type(raw).__name__}")
        return ()
    out = []
    for key, spec in raw.items():
        at = f"source.{key}"
        if not isinstance(spec, Mapping) or "channel" not in spec or "columns" not in spec:
            problems.append(f"{at}: needs 'channel' and 'columns'")
            continue
        extra = set(spec) - {"channel", "columns", "optional"}
        if extra:
            problems.append(f"{at}: unknown key(s) {', '.join(sorted(map(str, extra)))}")
        cols = spec["columns"]
        if not isinstance(cols, list) or not all(isinstance(c, str) for c in cols):
            problems.append(f"{at}: columns must be a list of names")
            continue
        if len(set(cols)) != len(cols):
            dup = sorted({c for c in cols if cols.count(c) > 1})
            problems.append(f"{at}: repeated column(s) {', '.join(dup)}")
            continue
        out.append(
            SourceField(
                str(key), str(spec["channel"]), tuple(cols), bool(spec.get("optional", False))
            )
        )
    channels = [f.channel for f in out]
    for ch in sorted({c for c in channels if channels.count(c) > 1}):
        problems.append(f"source: channel '{ch}' is produced by more than one field")
    return tuple(out)


# -- look-up and generic maps -----------------------------------------------------------------
def get_sensor_map(spec: Any) -> SensorMap:
    """A :class:`SensorMap` from an instance, a YAML path or a registry name."""
    if isinstance(spec, SensorMap):
        return spec
    if isinstance(spec, os.PathLike) or (
        isinstance(spec, str) and (spec.endswith((".yaml", ".yml")) or os.sep in spec)
    ):
        return load_sensor_map(spec)
    if not isinstance(spec, str):
        raise DataError(f"a sensor map is a name, a YAML path or a SensorMap, found {spec!r}")
    if spec in _BUILTIN and spec not in SENSOR_MAPS:
        return _BUILTIN[spec]()
    obj = SENSOR_MAPS.get(spec)
    if callable(obj) and not isinstance(obj, SensorMap):
        obj = obj()
    if isinstance(obj, (str, os.PathLike)):
        obj = load_sensor_map(obj)
    if not isinstance(obj, SensorMap):
        raise DataError(
            f"sensor map '{spec}' is registered as {type(obj).__name__}, not a SensorMap"
        )
    return obj


def standard_map(
    name: str = "standard_contact",
    labels: str | None = "contact",
    joint_channels: Sequence[str] = ("q", "qd"),
    foot_channels: Sequence[str] = ("foot_pos", "foot_vel"),
) -> SensorMap:
    """A map over the standard channels for any robot (columns named by description names).

    base = ``imu_acc`` + ``imu_omega``; joint = ``joint_channels``; foot = ``foot_channels``
    (x, y, z each; a constant 1 if empty); labels = ``contact`` per foot, ``grf`` z per foot
    (``labels="grf_z"``) or none; sequence = the joint channels, the IMU, the foot channels,
    in graph order.
    """
    xyz = ("{foot}.x", "{foot}.y", "{foot}.z")
    base = (
        Entry("imu_acc", ("x", "y", "z"), where="inputs.base[0]"),
        Entry("imu_omega", ("x", "y", "z"), where="inputs.base[1]"),
    )
    joint = tuple(
        Entry(c, ("{joint}",), where=f"inputs.joint[{i}]") for i, c in enumerate(joint_channels)
    )
    foot = tuple(Entry(c, xyz, where=f"inputs.foot[{i}]") for i, c in enumerate(foot_channels))
    if not foot:
        foot = (Entry(None, (), 1.0, "inputs.foot[0]"),)
    seq = [Entry(c, ("{joint}",), where="sequence") for c in joint_channels]
    seq += [
        Entry("imu_acc", ("x", "y", "z"), where="sequence"),
        Entry("imu_omega", ("x", "y", "z"), where="sequence"),
    ]
    seq += [Entry(c, xyz, where="sequence") for c in foot_channels]
    label = {
        "contact": Entry("contact", ("{foot}",), where="labels"),
        "grf_z": Entry("grf", ("{foot}.z",), where="labels"),
        None: None,
    }
    if labels not in label:
        raise DataError(
            f"standard sensor map: labels must be contact, grf_z or None, not {labels!r}"
        )
    return SensorMap(
        name=name,
        inputs={"base": base, "joint": joint, "foot": foot},
        labels=label[labels],
        sequence=tuple(seq),
        description="standard channels, columns named by description names",
        path=f"<sensor map {name}>",
    )


def standard_contact() -> SensorMap:
    """:func:`standard_map` with contact labels (entry point ``standard_contact``)."""
    return standard_map("standard_contact", "contact")


def standard_grf() -> SensorMap:
    """:func:`standard_map` with GRF z labels and q, qd, tau joint inputs, no foot inputs."""
    return standard_map("standard_grf", "grf_z", ("q", "qd", "tau"), ())


#: Maps of the core package, available even before entry points are installed.
_BUILTIN = {"standard_contact": standard_contact, "standard_grf": standard_grf}

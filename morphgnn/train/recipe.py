"""Training recipes: OmegaConf YAML files composed from a base plus small overrides.

A recipe names every component by registry key (``robot: mini_cheetah``,
``dataset: mini_cheetah_contact``, ``model: {name: mihgnn}``, ``head: contact``) and is composed
as follows:

1. :data:`DEFAULTS` (every known key, with its default);
2. the files listed under ``base:`` (a path or a list) or ``defaults:`` (a list that may contain
   ``_self_`` to place the file itself), resolved relative to the file that names them,
   recursively;
3. the file itself;
4. dotted overrides from the command line (``trainer.max_epochs=3``), values parsed as YAML;
   ``~model.dropout`` removes a key (back to the component's default).

``???`` marks a required value; a recipe that leaves one unset is an error naming the key.
Unknown keys are errors naming the closest known key; the keys of ``model``, ``head``,
``optim`` and ``data.options`` are checked against the component's constructor. Relative input
paths (``data.root``) written in a recipe file are relative to that file; on the command line,
to the current directory. Nothing in a recipe is evaluated as code: values are YAML scalars,
lists and mappings, plus OmegaConf interpolations (``${data.history}``, ``${oc.env:HOME}``).
"""

from __future__ import annotations

import copy
import inspect
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from ..errors import RecipeError
from ..registry import closest

__all__ = [
    "DEFAULTS",
    "BUILTINS",
    "resolve",
    "check_components",
    "Recipe",
    "load_recipe",
    "compose",
    "parse_overrides",
    "validate",
    "to_container",
    "check_component_args",
]

MISSING = "???"
_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")
_NAME = re.compile(r"[A-Za-z0-9_.,=+-]+(/[A-Za-z0-9_.,=+-]+)*")

#: Every key a recipe may set, with its default. ``model``, ``head``, ``optim`` and
#: ``data.options`` / ``data.simulate`` are open: their keys are checked against the component.
DEFAULTS: dict[str, Any] = {
    "name": None,
    "seed": 0,
    "robot": MISSING,
    "sharing": "paper",
    "dataset": MISSING,
    "data": {
        "root": None,
        "download": False,
        "simulate": None,
        "augment": None,
        "history": 150,
        "normalize": None,
        "batch_size": 30,
        "eval_batch_size": None,
        "num_workers": 0,
        "train_fraction": None,
        "train_subset": "random",
        "options": {},
    },
    "model": {"name": MISSING},
    "head": {"name": MISSING},
    "optim": {"name": "adam", "lr": 1.0e-4, "weight_decay": 0.0},
    "trainer": {
        "max_epochs": 100,
        "accelerator": "auto",
        "devices": 1,
        "num_nodes": 1,
        "strategy": "auto",
        "precision": "32-true",
        "deterministic": "warn",
        "log_every_n_steps": 50,
        "enable_progress_bar": True,
    },
    "early_stopping": {
        "enabled": True,
        "monitor": "val/loss",
        "mode": "min",
        "patience": 10,
        "min_delta": 0.0,
    },
    "checkpoint": {"monitor": "val/loss", "mode": "min", "save_last": True},
    "run": {"dir": "runs", "version": None},
    "predict": {"split": "test", "format": "both", "after_fit": False},
}

#: Sections whose keys belong to a component and are checked against its constructor.
OPEN_SECTIONS = ("model", "head", "optim", "data.options", "data.simulate", "data.augment")
#: Keys holding input paths: relative values are resolved against the file that sets them.
PATH_KEYS = ("data.root",)
#: Trainer arguments managed by morphgnn (set through other sections or the run folder).
MANAGED_TRAINER_ARGS = (
    "callbacks", "logger", "default_root_dir", "enable_checkpointing", "plugins",
)
#: Shorthand ``key: name`` for ``key: {name: name}``.
SHORTHANDS = ("model", "head", "optim")

OPTIMIZERS = {"adam": "Adam", "adamw": "AdamW", "sgd": "SGD", "rmsprop": "RMSprop"}


def _omegaconf():
    try:
        import omegaconf
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise RecipeError("recipes need omegaconf: pip install omegaconf") from exc
    return omegaconf


@dataclass
class Recipe:
    """A composed, validated recipe.

    Attributes:
        config (dict): the resolved configuration (plain containers).
        path (Path | None): the recipe file, if it came from one.
        overrides (tuple[str, ...]): the dotted overrides applied on top.
    """

    config: dict[str, Any]
    path: Path | None = None
    overrides: tuple[str, ...] = ()
    sources: tuple[Path, ...] = field(default_factory=tuple)

    def __getitem__(self, key: str) -> Any:
        return self.config[key]

    def select(self, dotted: str, default: Any = None) -> Any:
        """The value at ``a.b.c``, or ``default`` if a part is absent."""
        node: Any = self.config
        for part in dotted.split("."):
            if not isinstance(node, Mapping) or part not in node:
                return default
            node = node[part]
        return node

    @property
    def name(self) -> str:
        """The run name (folder under ``run.dir``)."""
        return str(self.config["name"])

    def to_yaml(self) -> str:
        """The resolved recipe as YAML."""
        oc = _omegaconf()
        return oc.OmegaConf.to_yaml(oc.OmegaConf.create(self.config))

    def with_overrides(self, overrides: Sequence[str]) -> Recipe:
        """A new recipe: this one's resolved config with more dotted overrides applied."""
        cfg = _apply_overrides(copy.deepcopy(self.config), overrides, Path.cwd())
        validate(cfg, str(self.path or "recipe"))
        return Recipe(cfg, self.path, self.overrides + tuple(overrides), self.sources)


# -- composition ----------------------------------------------------------------------------------
def _read(path: Path) -> dict[str, Any]:
    oc = _omegaconf()
    if not path.is_file():
        raise RecipeError(f"{path}: recipe file not found")
    try:
        node = oc.OmegaConf.load(path)
    except Exception as exc:  # yaml.YAMLError and OmegaConf grammar errors
        text = " ".join(str(exc).split())
        raise RecipeError(f"{path}: not valid YAML ({type(exc).__name__}: {text})") from None
    if not isinstance(node, oc.DictConfig):
        raise RecipeError(f"{path}: a recipe must be a mapping of keys, found a list")
    data = oc.OmegaConf.to_container(node, resolve=False)
    return _normalise(data, path.parent, str(path))


def _normalise(data: dict[str, Any], base_dir: Path, source: str) -> dict[str, Any]:
    """Expand shorthands and resolve relative input paths of one file."""
    for key in SHORTHANDS:
        if isinstance(data.get(key), str) and data[key] != MISSING:
            data[key] = {"name": data[key]}
    for dotted in PATH_KEYS:
        parent, leaf = _walk(data, dotted)
        if parent is not None and isinstance(parent.get(leaf), str):
            parent[leaf] = _resolve_path(parent[leaf], base_dir)
    return data


def _walk(data: dict[str, Any], dotted: str) -> tuple[dict[str, Any] | None, str]:
    parts = dotted.split(".")
    node: Any = data
    for part in parts[:-1]:
        node = node.get(part) if isinstance(node, dict) else None
        if node is None:
            return None, parts[-1]
    return (node if isinstance(node, dict) else None), parts[-1]


def _resolve_path(value: str, base_dir: Path) -> str:
    if value == MISSING or "${" in value:
        return value
    p = Path(os.path.expanduser(value))
    return str(p if p.is_absolute() else (base_dir / p).resolve())


def _parents(data: dict[str, Any], path: Path) -> list[str]:
    """The ``base`` / ``defaults`` entries of a file, ``_self_`` marking the file itself."""
    has_base, has_defaults = "base" in data, "defaults" in data
    if has_base and has_defaults:
        raise RecipeError(f"{path}: use either 'base' or 'defaults', not both")
    raw = data.pop("base", None) if has_base else data.pop("defaults", None)
    if raw is None:
        return ["_self_"]
    items = [raw] if isinstance(raw, str) else raw
    if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
        raise RecipeError(
            f"{path}: 'base'/'defaults' must be a file name or a list of file names, found {raw!r}"
        )
    return items if "_self_" in items else [*items, "_self_"]


def compose(path: str | os.PathLike[str], _stack: tuple[Path, ...] = ()) -> tuple[dict, list]:
    """Merge a recipe file with its bases (recursively); returns (config, files read)."""
    path = Path(path).expanduser().resolve()
    if path in _stack:
        chain = " -> ".join(str(p) for p in (*_stack, path))
        raise RecipeError(f"{path}: recipes include each other in a cycle ({chain})")
    data = _read(path)
    merged: dict[str, Any] = {}
    files: list[Path] = []
    for item in _parents(data, path):
        if item == "_self_":
            part, read = data, [path]
        else:
            ref = Path(os.path.expanduser(item))
            ref = ref if ref.suffix in (".yaml", ".yml") else ref.with_suffix(".yaml")
            ref = ref if ref.is_absolute() else path.parent / ref
            if not ref.is_file():
                raise RecipeError(f"{path}: base recipe '{item}' not found (looked for {ref})")
            part, read = compose(ref, (*_stack, path))
        merged = _merge(merged, part, path)
        files.extend(read)
    return merged, files


def _merge(a: Mapping[str, Any], b: Mapping[str, Any], source: Path | str = "") -> dict:
    """Deep-merge ``b`` over ``a``: mappings merge key by key, anything else is replaced
    (``???`` too, so an override file can make a key required again)."""
    out = copy.deepcopy(dict(a))
    for key, value in b.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value, source)
        else:
            out[key] = copy.deepcopy(value)
    return out


# -- overrides ------------------------------------------------------------------------------------
def parse_overrides(overrides: Iterable[str]) -> list[tuple[str, Any]]:
    """Parse ``key.sub=value`` strings; values are YAML (``3``, ``1e-4``, ``null``, ``[1, 2]``)."""
    import yaml

    out: list[tuple[str, Any]] = []
    for item in overrides:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key or any(not part for part in key.split(".")):
            raise RecipeError(
                f"override '{item}' is not of the form key.sub=value (e.g. trainer.max_epochs=3)"
            )
        try:
            value = yaml.safe_load(raw) if raw.strip() else ""
        except yaml.YAMLError as exc:
            first = str(exc).splitlines()[0]
            raise RecipeError(f"override '{item}': value is not valid YAML ({first})") from None
        if isinstance(value, str) and _FLOAT.fullmatch(raw.strip()):
            value = float(raw)  # YAML 1.1 reads 1e-4 as a string
        out.append((key, value))
    return out


def _delete(cfg: dict[str, Any], key: str) -> None:
    node: Any = cfg
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.get(part) if isinstance(node, dict) else None
    if not isinstance(node, dict) or parts[-1] not in node:
        raise RecipeError(f"override '~{key}': the recipe has no key '{key}' to remove")
    del node[parts[-1]]


def _apply_overrides(cfg: dict[str, Any], overrides: Iterable[str], cwd: Path) -> dict[str, Any]:
    overrides = list(overrides)
    for item in overrides:
        if item.startswith("~"):
            _delete(cfg, item[1:].strip())
    for key, value in parse_overrides(o for o in overrides if not o.startswith("~")):
        parts = key.split(".")
        if parts[0] in SHORTHANDS and len(parts) == 1 and isinstance(value, str):
            value = {**(cfg.get(parts[0]) or {}), "name": value}
        if key in PATH_KEYS and isinstance(value, str):
            value = _resolve_path(value, cwd)
        node = cfg
        for part in parts[:-1]:
            if not isinstance(node.get(part), dict):
                if part in node and node[part] is not None:
                    raise RecipeError(
                        f"override '{key}': '{part}' holds a value, not a section of keys"
                    )
                node[part] = {}
            node = node[part]
        node[parts[-1]] = value
    return cfg


# -- validation -----------------------------------------------------------------------------------
def _flat_keys(d: Mapping[str, Any], prefix: str = "") -> list[str]:
    out: list[str] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        out.append(key)
        if isinstance(v, Mapping) and key not in OPEN_SECTIONS:
            out.extend(_flat_keys(v, key + "."))
    return out


def _unknown_keys(cfg: Mapping[str, Any], schema: Mapping[str, Any], prefix: str,
                  problems: list[str]) -> None:
    known_all = _flat_keys(DEFAULTS)
    for key, value in cfg.items():
        dotted = f"{prefix}{key}"
        if key not in schema:
            problems.append(f"unknown key '{dotted}'{closest(dotted, known_all)}")
            continue
        if dotted in OPEN_SECTIONS:
            continue
        if isinstance(schema[key], Mapping):
            if isinstance(value, Mapping):
                _unknown_keys(value, schema[key], dotted + ".", problems)
            elif value is not None:
                problems.append(f"'{dotted}' must be a section of keys, found {value!r}")


def _missing(cfg: Any, prefix: str = "") -> list[str]:
    out: list[str] = []
    if isinstance(cfg, Mapping):
        for k, v in cfg.items():
            out.extend(_missing(v, f"{prefix}{k}."))
    elif cfg == MISSING:
        out.append(prefix[:-1])
    return out


def _check_values(cfg: Mapping[str, Any], problems: list[str]) -> None:
    data = cfg.get("data") or {}

    def number(key: str, value: Any, *, integer: bool, low: float, high: float | None = None,
               open_low: bool = False) -> None:
        ok_type = isinstance(value, int) if integer else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok_type:
            kind = "an integer" if integer else "a number"
            problems.append(f"'{key}' must be {kind}, found {value!r}")
            return
        if (value <= low if open_low else value < low) or (high is not None and value > high):
            rng = f"{'(' if open_low else '['}{low}, {high if high is not None else 'inf'}]"
            problems.append(f"'{key}' must be in {rng}, found {value!r}")

    number("seed", cfg.get("seed"), integer=True, low=0)
    number("data.history", data.get("history"), integer=True, low=1)
    number("data.batch_size", data.get("batch_size"), integer=True, low=1)
    if data.get("eval_batch_size") is not None:
        number("data.eval_batch_size", data.get("eval_batch_size"), integer=True, low=1)
    number("data.num_workers", data.get("num_workers"), integer=True, low=0)
    if data.get("train_fraction") is not None:
        number("data.train_fraction", data.get("train_fraction"), integer=False, low=0.0,
               high=1.0, open_low=True)
    optim = cfg.get("optim") or {}
    number("optim.lr", optim.get("lr"), integer=False, low=0.0, open_low=True)
    stop = cfg.get("early_stopping") or {}
    number("early_stopping.patience", stop.get("patience"), integer=True, low=0)
    for key, section in (("early_stopping.mode", stop), ("checkpoint.mode", cfg["checkpoint"])):
        if section.get("mode") not in ("min", "max"):
            problems.append(f"'{key}' must be 'min' or 'max', found {section.get('mode')!r}")
    if data.get("train_subset") not in ("random", "first"):
        problems.append(f"'data.train_subset' must be random or first, found "
                        f"{data.get('train_subset')!r}")
    if data.get("normalize") not in (None, "window", "dataset", "none"):
        problems.append(f"'data.normalize' must be window, dataset, none or null (the dataset's "
                        f"default), found {data.get('normalize')!r}")
    pred = cfg.get("predict") or {}
    if pred.get("format") not in ("csv", "npz", "both"):
        problems.append(f"'predict.format' must be csv, npz or both, found {pred.get('format')!r}")
    if pred.get("split") not in ("train", "val", "test"):
        problems.append(f"'predict.split' must be train, val or test, found {pred.get('split')!r}")
    for key in ("robot", "dataset"):
        if not isinstance(cfg.get(key), str):
            problems.append(f"'{key}' must be a registry name, found {cfg.get(key)!r}")
    for key in ("model", "head", "optim"):
        section = cfg.get(key)
        if not isinstance(section, Mapping) or not isinstance(section.get("name"), str):
            problems.append(f"'{key}.name' must name a registered {key}")
    opt_name = str(optim.get("name"))
    if opt_name not in OPTIMIZERS:
        problems.append(
            f"'optim.name' is {opt_name!r}{closest(opt_name, list(OPTIMIZERS))}; "
            f"known: {', '.join(OPTIMIZERS)}"
        )
    name = cfg.get("name")
    if not isinstance(name, str) or not _NAME.fullmatch(name) or name.startswith(".") \
            or ".." in name:
        problems.append(f"'name' must be a relative folder name of letters, digits and _.,=+- "
                        f"such as 'mini_cheetah/mihgnn', found {name!r}")


def _trainer_args() -> set[str]:
    import lightning

    params = inspect.signature(lightning.Trainer.__init__).parameters
    return {p for p in params if p != "self"} - set(MANAGED_TRAINER_ARGS)


def validate(cfg: dict[str, Any], source: str = "recipe") -> None:
    """Check keys and values of a composed recipe; raises one :class:`RecipeError` for all."""
    problems: list[str] = []
    _unknown_keys({k: v for k, v in cfg.items() if k != "trainer"},
                  {k: v for k, v in DEFAULTS.items() if k != "trainer"}, "", problems)
    trainer = cfg.get("trainer") or {}
    if not isinstance(trainer, Mapping):
        problems.append(f"'trainer' must be a section of keys, found {trainer!r}")
    else:
        allowed = _trainer_args()
        for key in trainer:
            if key not in allowed:
                hint = (" (set by morphgnn; see the 'checkpoint', 'early_stopping' and 'run' "
                        "sections)") if key in MANAGED_TRAINER_ARGS else closest(
                            f"trainer.{key}", sorted(f"trainer.{a}" for a in allowed))
                problems.append(f"unknown key 'trainer.{key}'{hint}")
    missing = _missing(cfg)
    for key in missing:
        problems.append(f"required key '{key}' is not set (???); set it in the recipe or "
                        f"on the command line ({key}=...)")
    if not problems:
        _check_values(cfg, problems)
    if problems:
        raise RecipeError(f"{source}: " + "; ".join(problems))


def check_component_args(kind: str, obj: Any, args: Mapping[str, Any],
                         provided: Iterable[str] = (), source: str = "recipe") -> None:
    """Check ``args`` against the parameters of ``obj`` (a class or function).

    Args:
        kind (str): the recipe section, for messages (``"model"``).
        obj: the component.
        args (Mapping): the recipe's arguments (without ``name``).
        provided (Iterable[str]): parameters morphgnn fills in itself (``graph``, ...); setting
            them in a recipe is an error.
    """
    target = obj.__init__ if inspect.isclass(obj) else obj
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return
    names = [p for p in params if p not in ("self", "cls")]
    var_kw = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
    provided = set(provided)
    problems = []
    for key in args:
        if key in provided:
            problems.append(f"'{kind}.{key}' is set by morphgnn from the robot and data; remove it")
        elif key not in names and not var_kw:
            accepted = [n for n in names if n not in provided and
                        params[n].kind not in (inspect.Parameter.VAR_POSITIONAL,
                                               inspect.Parameter.VAR_KEYWORD)]
            problems.append(
                f"unknown key '{kind}.{key}' for {getattr(obj, '__name__', obj)}"
                f"{closest(key, accepted)}; accepted: {', '.join(accepted) or 'none'}"
            )
    if problems:
        raise RecipeError(f"{source}: " + "; ".join(problems))


# -- registry keys --------------------------------------------------------------------------------
#: First-party components, used when the entry points of an uninstalled checkout are absent.
BUILTINS: dict[str, dict[str, str]] = {
    "model": {
        "mihgnn": "morphgnn.models:MIHGNN",
        "mlp": "morphgnn.baselines:MLP",
        "cnn": "morphgnn.baselines:CNN",
        "ecnn": "morphgnn.baselines:ECNN",
        "fbd": "morphgnn.baselines:FloatingBaseDynamics",
    },
    "head": {"contact": "morphgnn.tasks:ContactHead", "grf": "morphgnn.tasks:GRFHead"},
    "dataset": {
        "mini_cheetah_contact": "morphgnn.data.catalogue:mini_cheetah_contact",
        "a1_grf": "morphgnn.data.catalogue:a1_grf",
        "folder": "morphgnn.data.folder:folder_dataset",
    },
}


def _registry(kind: str):
    from .. import registry

    return {"model": registry.MODELS, "head": registry.HEADS, "dataset": registry.DATASETS,
            "robot": registry.ROBOTS}[kind]


def resolve(kind: str, name: str) -> Any:
    """The component ``name`` of ``kind`` (``model``, ``head``, ``dataset``) from its registry.

    Unknown names raise :class:`~morphgnn.errors.PluginError` listing the known ones and the
    closest.
    """
    import importlib

    reg = _registry(kind)
    builtin = BUILTINS.get(kind, {})
    if name not in reg and name in builtin:
        module, attr = builtin[name].split(":")
        return getattr(importlib.import_module(module), attr)
    if name not in reg:
        from ..errors import PluginError

        known = sorted(set(reg.names()) | set(builtin))
        raise PluginError(f"unknown {reg.kind} '{name}'{closest(name, known)}; "
                          f"known: {', '.join(known) or 'none'}")
    return reg.get(name)


def check_components(cfg: Mapping[str, Any], source: str = "recipe") -> None:
    """Check that the robot, dataset, model and head of ``cfg`` exist (one error for all)."""
    from ..errors import MorphGNNError

    problems: list[str] = []
    robot = str(cfg.get("robot"))
    robots = _registry("robot")
    if robot not in robots and not Path(os.path.expanduser(robot)).exists():
        problems.append(f"robot '{robot}' is neither a registered robot{closest(robot, robots.names())}"
                        " nor an existing file")
    for key, kind in (("dataset", "dataset"), ("model.name", "model"), ("head.name", "head")):
        name = cfg["dataset"] if key == "dataset" else cfg[key.split(".")[0]]["name"]
        try:
            resolve(kind, str(name))
        except MorphGNNError as exc:
            problems.append(f"'{key}': {exc}")
    if problems:
        raise RecipeError(f"{source}: " + "; ".join(problems))


# -- entry point ------------------------------------------------------------------------------------
def to_container(cfg: Any) -> dict[str, Any]:
    """Resolve interpolations; errors name the key."""
    oc = _omegaconf()
    try:
        node = oc.OmegaConf.create(cfg)
        return oc.OmegaConf.to_container(node, resolve=True)
    except Exception as exc:
        raise RecipeError(f"cannot resolve an interpolation ({type(exc).__name__}: {exc})") from None


def load_recipe(path: str | os.PathLike[str] | None = None,
                overrides: Sequence[str] = (),
                config: Mapping[str, Any] | None = None,
                check: bool = True) -> Recipe:
    """Compose, override, resolve and validate a recipe.

    Args:
        path (str or PathLike, optional): the recipe file (default: ``None``, use ``config``).
        overrides (Sequence[str]): dotted ``key=value`` overrides (default: none).
        config (Mapping, optional): a recipe given as a mapping, merged after the file
            (default: ``None``).
        check (bool, optional): also check that the named components exist
            (default: ``True``).
    """
    files: list[Path] = []
    merged: dict[str, Any] = copy.deepcopy(DEFAULTS)
    source = "recipe"
    if path is not None:
        data, files = compose(path)
        merged = _merge(merged, data, path)
        source = str(path)
    if config is not None:
        extra = _normalise(copy.deepcopy(dict(config)), Path.cwd(), source)
        extra.pop("base", None)
        merged = _merge(merged, extra, source)
    cfg = _apply_overrides(merged, overrides, Path.cwd())
    if not cfg.get("name") and path is not None:
        cfg["name"] = Path(path).stem
    missing_first = _missing(cfg)
    if not missing_first:
        cfg = to_container(cfg)
        base_dir = Path(path).resolve().parent if path is not None else Path.cwd()
        for dotted in PATH_KEYS:  # values that came through an interpolation
            parent, leaf = _walk(cfg, dotted)
            if parent is not None and isinstance(parent.get(leaf), str):
                parent[leaf] = _resolve_path(parent[leaf], base_dir)
    validate(cfg, source)
    if check:
        check_components(cfg, source)
    return Recipe(cfg, Path(path).resolve() if path is not None else None, tuple(overrides),
                  tuple(files))

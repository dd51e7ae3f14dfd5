"""Fit, validate, test and predict from a recipe, in a run folder (see :mod:`.rundir`).

:func:`build` turns a recipe into its components (robot, graph, datamodule, head, network);
:func:`fit` trains in a new run folder (or resumes one), then tests the best checkpoint;
:func:`evaluate` scores a trained run on the validation or test split; :func:`predict` writes
per-sample predictions. Networks without trainable parameters (``input_format = "channels"``,
such as the floating-base-dynamics baseline) are evaluated directly: ``fit`` runs their test.

Evaluation (test, validate after training, predict) always runs in one process on one device,
so every sample is counted exactly once whatever the training strategy.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import torch

from ..errors import RecipeError
from .build import Components, build
from .build import num_parameters as _num_parameters
from .build import published_parameters as _published_parameters
from .recipe import Recipe
from .rundir import ENV_RUN_DIR, RunDir, flatten_keys, process_rank

__all__ = ["Components", "RunResult", "build", "fit", "evaluate", "predict", "find_run_for"]

#: Recipe sections that must match between a run and the recipe that tests or resumes it.
_IDENTITY = ("robot", "sharing", "dataset", "model", "head")
#: Keys that may change when a run is resumed.
_RESUMABLE = ("trainer", "run", "data.num_workers", "data.root", "data.eval_batch_size",
              "predict", "data.download")


@dataclass
class RunResult:
    """What a command produced: the run folder and the metrics it wrote."""

    run: RunDir
    metrics: dict[str, Any] = field(default_factory=dict)


# -- runs -----------------------------------------------------------------------------------------
def find_run_for(recipe: Recipe) -> RunDir | None:
    """The latest run of ``recipe``'s name (or its ``run.version``), if any."""
    run_cfg = recipe["run"]
    try:
        return RunDir.find(run_cfg["dir"], recipe.name, run_cfg.get("version"))
    except RecipeError:
        return None




def _check_same(run: RunDir, recipe: Recipe, keys: tuple[str, ...], allowed: tuple[str, ...],
                what: str) -> None:
    """Error if the run's saved recipe differs from ``recipe`` in ``keys``."""
    from omegaconf import OmegaConf

    if not run.config.is_file():
        return
    saved = OmegaConf.to_container(OmegaConf.load(run.config), resolve=False)
    a, b = flatten_keys(saved), flatten_keys(recipe.config)
    diff = []
    for key in sorted(set(a) | set(b)):
        if keys and not any(key == k or key.startswith(k + ".") for k in keys):
            continue
        if any(key == k or key.startswith(k + ".") for k in allowed):
            continue
        if a.get(key) != b.get(key):
            diff.append(f"{key}: run has {a.get(key)!r}, recipe {b.get(key)!r}")
    if diff:
        raise RecipeError(
            f"{run.path}: the recipe differs from the one the run was started with, so it cannot "
            f"{what} it ({'; '.join(diff[:6])}{'; ...' if len(diff) > 6 else ''}); start a new "
            "run, or pass --run for the matching one"
        )


def _run_for_fit(recipe: Recipe, resume: bool | str | os.PathLike[str]) -> tuple[RunDir, bool]:
    run_cfg = recipe["run"]
    if resume:
        path = None if resume is True else resume
        run = RunDir.find(run_cfg["dir"], recipe.name, run_cfg.get("version"), path)
        if not run.last.is_file():
            raise RecipeError(f"{run.path}: nothing to resume (no checkpoints/last.ckpt)")
        _check_same(run, recipe, (), _RESUMABLE, "resume")
        return run, True
    return RunDir.create(run_cfg["dir"], recipe.name, run_cfg.get("version")), False


@contextlib.contextmanager
def _shared_run_dir(run: RunDir):
    """Hand the run folder to launched worker processes (``ddp`` re-runs the command)."""
    old = os.environ.get(ENV_RUN_DIR)
    os.environ[ENV_RUN_DIR] = str(run.path)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(ENV_RUN_DIR, None)
        else:
            os.environ[ENV_RUN_DIR] = old


# -- trainers -------------------------------------------------------------------------------------
def _trainer(recipe: Recipe, run: RunDir | None, stage: str, has_val: bool = True):
    import lightning as L
    from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint

    cfg = dict(recipe["trainer"])
    callbacks: list[Any] = []
    loggers: Any = False
    if stage == "fit":
        ck, stop = recipe["checkpoint"], recipe["early_stopping"]
        monitor = ck["monitor"] if has_val else None
        callbacks.append(ModelCheckpoint(
            dirpath=run.checkpoints, filename="best", monitor=monitor, mode=ck["mode"],
            save_top_k=1, save_last=bool(ck["save_last"]), auto_insert_metric_name=False,
            enable_version_counter=False,
        ))
        if stop["enabled"] and has_val:
            callbacks.append(EarlyStopping(monitor=stop["monitor"], mode=stop["mode"],
                                           patience=int(stop["patience"]),
                                           min_delta=float(stop["min_delta"])))
        from lightning.pytorch.loggers import CSVLogger, TensorBoardLogger

        loggers = [CSVLogger(run.logs, name="csv", version="")]
        try:
            loggers.append(TensorBoardLogger(run.logs, name="tensorboard", version="",
                                             default_hp_metric=False))
        except ModuleNotFoundError:  # tensorboard is a dependency, but keep training without it
            pass
        if not has_val:
            cfg["limit_val_batches"] = 0
    else:  # evaluation: one process, one device, every sample once
        cfg.update(devices=1, num_nodes=1, strategy="auto")
        for key in ("max_epochs", "max_steps", "min_epochs", "accumulate_grad_batches",
                    "gradient_clip_val", "val_check_interval", "check_val_every_n_epoch"):
            cfg.pop(key, None)
    from lightning.fabric.utilities.exceptions import MisconfigurationException

    try:
        return L.Trainer(callbacks=callbacks, logger=loggers, enable_checkpointing=stage == "fit",
                         default_root_dir=str(run.path) if run else None, **cfg)
    except (TypeError, ValueError, MisconfigurationException) as exc:
        text = " ".join(str(exc).split())
        raise RecipeError(f"{recipe.path or 'recipe'}: trainer: {text}") from None


def _module(comps: Components, with_trivial: bool = True):
    from .module import MorphGNNModule

    trivial = None
    if with_trivial and "train" in comps.datamodule.splits:
        trivial = comps.head.trivial(comps.datamodule.train_targets())
    return MorphGNNModule(comps.network, comps.head, comps.recipe["optim"], trivial)


def _write_config(run: RunDir, recipe: Recipe) -> None:
    run.path.mkdir(parents=True, exist_ok=True)
    tmp = run.config.with_name("config.yaml.part")
    tmp.write_text(recipe.to_yaml())
    os.replace(tmp, run.config)


def _describe(comps: Components) -> dict[str, Any]:
    r = comps.recipe
    return {
        "name": r.name,
        "recipe": str(r.path) if r.path else None,
        "overrides": list(r.overrides),
        "robot": r["robot"],
        "dataset": r["dataset"],
        "model": r["model"]["name"],
        "head": r["head"]["name"],
        "seed": r["seed"],
        "num_parameters": _num_parameters(comps.network),
        "num_parameters_published": _published_parameters(comps.network),
        "windows": comps.datamodule.num_windows(),
        "train_windows_full": comps.datamodule.train_size_full,
        "feet": list(comps.graph.feet),
    }


# -- commands -------------------------------------------------------------------------------------
def fit(recipe: Recipe, resume: bool | str | os.PathLike[str] = False, test: bool = True,
        echo: Callable[[str], Any] = print) -> RunResult:
    """Train ``recipe`` in a new run folder (or resume one), then test its best checkpoint."""
    run, resumed = _run_for_fit(recipe, resume)
    rank = process_rank()
    try:
        comps = build(recipe, prepare=rank == 0)
        if comps.trainable:
            has_val = "val" in comps.datamodule.splits and \
                recipe["trainer"].get("limit_val_batches", 1) not in (0, 0.0)
            trainer = _trainer(recipe, run, "fit", has_val)
    except BaseException:
        if not resumed and rank == 0 and run.path.is_dir() and not any(run.path.iterdir()):
            run.path.rmdir()  # do not leave an empty version behind a recipe error
        raise
    if not comps.trainable:
        if rank == 0:
            _write_config(run, recipe)
            run.update_summary(**_describe(comps), trained=False)
            echo(f"model '{recipe['model']['name']}' has no trainable parameters: "
                 "nothing to fit, running its test")
        return _test(comps, run, None, echo) if rank == 0 else RunResult(run)
    if rank == 0 and not resumed:
        _write_config(run, recipe)
        run.update_summary(**_describe(comps), trained=False)
    csv_dir = run.logs / "csv"
    earlier_dir = run.logs / "csv.before-resume"
    if resumed and rank == 0 and csv_dir.is_dir():
        os.replace(csv_dir, earlier_dir)  # Lightning's CSV logger would delete its file
    module = _module(comps, with_trivial=False)
    start = time.time()
    if rank == 0:
        echo(f"run folder: {run.path}" + (" (resumed)" if resumed else ""))
    try:
        with _shared_run_dir(run), warnings.catch_warnings():
            if resumed:
                warnings.filterwarnings("ignore", message=r"Checkpoint directory .* not empty")
            trainer.fit(module, datamodule=comps.datamodule,
                        ckpt_path=str(run.last) if resumed else None,
                        weights_only=_weights_only())
    except BaseException as exc:
        if rank == 0:
            run.update_summary(status=f"failed: {type(exc).__name__}: {exc}"[:500])
        raise
    if not trainer.is_global_zero:
        return RunResult(run)
    _leave_process_group()
    if earlier_dir.is_dir():
        _join_csv(earlier_dir / "metrics.csv", csv_dir / "metrics.csv")
        shutil.rmtree(earlier_dir)
    if not has_val and run.last.is_file():
        shutil.copyfile(run.last, run.best)
    callback = trainer.checkpoint_callback
    score = getattr(callback, "best_model_score", None)
    stopper = getattr(trainer, "early_stopping_callback", None)
    run.update_summary(
        status="trained",
        trained=True,
        epochs=int(trainer.current_epoch),
        stopped_epoch=int(getattr(stopper, "stopped_epoch", 0) or 0),
        best_val_loss=float(score) if score is not None else None,
        fit_seconds=round(time.time() - start, 2) + float(run.read_json("summary.json")
                                                           .get("fit_seconds", 0.0) or 0.0),
        world_size=int(trainer.world_size),
    )
    if not test:
        return RunResult(run)
    return _test(comps, run, run.checkpoint("best"), echo)


def _join_csv(earlier: Path, later: Path) -> None:
    """Prepend the rows of ``earlier`` to ``later`` (union of the columns)."""
    import csv

    def rows(p: Path) -> tuple[list[str], list[dict[str, str]]]:
        if not p.is_file():
            return [], []
        with open(p, newline="") as fh:
            reader = csv.DictReader(fh)
            return list(reader.fieldnames or []), list(reader)

    (ka, a), (kb, b) = rows(earlier), rows(later)
    keys = list(dict.fromkeys(ka + kb))
    tmp = later.with_name(later.name + ".part")
    with open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys)
        writer.writeheader()
        writer.writerows(a + b)
    os.replace(tmp, later)


def _leave_process_group() -> None:
    dist = torch.distributed
    if dist.is_available() and dist.is_initialized():
        dist.destroy_process_group()


def _weights_only() -> bool:
    return True


def _load_weights(module: Any, ckpt: Path | None) -> None:
    """Load a checkpoint's weights into ``module`` (``torch.load(weights_only=True)``)."""
    if ckpt is None:
        return
    try:
        state = torch.load(ckpt, map_location="cpu", weights_only=True)
    except Exception as exc:  # unpickling errors of damaged or foreign files
        raise RecipeError(f"{ckpt}: cannot read the checkpoint ({type(exc).__name__}: {exc})") \
            from None
    weights = state.get("state_dict", state) if isinstance(state, Mapping) else None
    if not isinstance(weights, Mapping):
        raise RecipeError(f"{ckpt}: not a morphgnn checkpoint (no state_dict)")
    try:
        module.load_state_dict(weights)
    except RuntimeError as exc:
        first = str(exc).strip().splitlines()[0]
        raise RecipeError(
            f"{ckpt}: the checkpoint does not fit the recipe's network ({first}); test it with "
            "the recipe it was trained with"
        ) from None


@contextlib.contextmanager
def _quiet_lightning():
    """Hide Lightning's device banners during evaluation (warnings still show)."""
    import logging

    loggers = [logging.getLogger(n) for n in ("lightning.pytorch", "lightning.fabric",
                                                 "lightning.pytorch.utilities.rank_zero")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.WARNING)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def _resolve_run(recipe: Recipe, run: str | os.PathLike[str] | None, untrained: bool,
                 what: str) -> RunDir:
    run_cfg = recipe["run"]
    if run is None and untrained:
        found = find_run_for(recipe)
        return found if found is not None else RunDir.create(run_cfg["dir"], recipe.name,
                                                              run_cfg.get("version"))
    found = RunDir.find(run_cfg["dir"], recipe.name, run_cfg.get("version"), run)
    _check_same(found, recipe, _IDENTITY, (), what)
    return found


def evaluate(recipe: Recipe, stage: str = "test", run: str | os.PathLike[str] | None = None,
             ckpt: str = "best", echo: Callable[[str], Any] = print) -> RunResult:
    """Score a trained run (``stage`` = ``test`` or ``validate``); writes its metrics files."""
    if stage not in ("test", "validate"):
        raise RecipeError(f"unknown stage '{stage}'; expected test or validate")
    comps = build(recipe)
    target = _resolve_run(recipe, run, not comps.trainable, stage)
    if not target.config.is_file():
        _write_config(target, recipe)
        target.update_summary(**_describe(comps), trained=comps.trainable)
    path = target.checkpoint(ckpt) if comps.trainable else None
    if stage == "test":
        return _test(comps, target, path, echo)
    return _validate(comps, target, path, echo)


def _test(comps: Components, run: RunDir, ckpt: Path | None,
          echo: Callable[[str], Any]) -> RunResult:
    if comps.input_format == "channels":
        result = _test_channels(comps)
    else:
        module = _module(comps)
        _load_weights(module, ckpt)
        keep = comps.recipe["predict"].get("after_fit") and comps.recipe["predict"]["split"] == "test"
        module.collect_predictions = bool(keep)
        with _quiet_lightning():
            trainer = _trainer(comps.recipe, run, "test")
            trainer.test(module, datamodule=comps.datamodule, verbose=False)
        result = module.results["test"]
        if keep:
            _save_predictions(comps, run, "test", module.predictions, echo)
    result = {
        "name": comps.recipe.name,
        "model": comps.recipe["model"]["name"],
        "head": comps.recipe["head"]["name"],
        "checkpoint": str(ckpt) if ckpt else None,
        "num_parameters": _num_parameters(comps.network),
        "num_parameters_published": _published_parameters(comps.network),
        "metric_keys": list(comps.head.metric_keys),
        "feet": list(comps.head.feet),
        "group_sets": {k: list(v) for k, v in comps.head.group_sets.items()},
        **result,
    }
    run.write_json("test_metrics.json", result)
    from ..report import metrics_markdown, plot_run

    text = metrics_markdown(result)
    (run.path / "test_metrics.md").write_text(text + "\n")
    echo(f"\ntest metrics of {comps.recipe.name} ({run.path}):\n{text}")
    split = comps.recipe["predict"]["split"]
    if comps.recipe["predict"].get("after_fit") and comps.input_format != "channels" \
            and split != "test":
        _predict(comps, run, ckpt, split, echo)
    plots = plot_run(run)
    echo(f"\nrun folder: {run.path}")
    if ckpt is not None:
        echo(f"checkpoint: {ckpt}")
    if plots:
        echo("plots: " + ", ".join(str(p) for p in plots))
    return RunResult(run, result)


def _validate(comps: Components, run: RunDir, ckpt: Path | None,
              echo: Callable[[str], Any]) -> RunResult:
    module = _module(comps, with_trivial=False)
    _load_weights(module, ckpt)
    with _quiet_lightning():
        trainer = _trainer(comps.recipe, run, "validate")
        trainer.validate(module, datamodule=comps.datamodule, verbose=False)
    result = module.results.get("val", {})
    run.write_json("val_metrics.json", result)
    from ..report import flat_markdown

    echo(f"\nvalidation metrics of {comps.recipe.name} ({run.path}):\n{flat_markdown(result)}")
    return RunResult(run, result)


def _test_channels(comps: Components) -> dict[str, Any]:
    """Score a model that works on whole recordings (``input_format = "channels"``)."""
    import numpy as np

    dm, head, net = comps.datamodule, comps.head, comps.network
    ds = dm.dataset
    test = dm.splits["test"]
    metrics, trivial_metrics = head.new_metrics(), head.new_metrics()
    trivial = head.trivial(dm.train_targets()) if "train" in dm.splits else None
    feet = list(getattr(net, "feet", head.feet))
    order = [feet.index(f) for f in head.feet]
    for seg in test.segments:
        if not seg.count:
            continue
        rec = ds.recording(seg.recording)
        ends = np.arange(seg.first_end, seg.last_end + 1, ds.stride)
        target = torch.as_tensor(ds.layout.targets(rec)[ends])
        pred = torch.as_tensor(_channel_predictions(net, rec, head)[ends][:, order])
        group = torch.full((len(ends),), head.groups.index(seg.recording), dtype=torch.long)
        metrics.update(pred, target, group)
        if trivial is not None:
            head.update_constant(trivial_metrics, trivial, target, group)
    out = {"loss": None, "overall": metrics.compute(),
           "groups": metrics.compute_groups(head.group_sets)}
    if trivial:
        out["trivial"] = {"overall": trivial_metrics.compute(),
                          "groups": trivial_metrics.compute_groups(head.group_sets)}
    return out


def _channel_predictions(net: Any, rec: Any, head: Any):
    if head.target != "grf_z" or not hasattr(net, "forces_from_channels"):
        raise RecipeError(
            f"model {type(net).__name__} works on whole recordings and is only supported with "
            "the grf head (it needs forces_from_channels)"
        )
    return net.forces_from_channels(rec)[..., 2]


def predict(recipe: Recipe, run: str | os.PathLike[str] | None = None, ckpt: str = "best",
            split: str | None = None, echo: Callable[[str], Any] = print) -> RunResult:
    """Write per-sample predictions of ``split`` to ``predictions/<split>.{csv,npz}``."""
    comps = build(recipe)
    if comps.input_format == "channels":
        raise RecipeError(f"{recipe.path or 'recipe'}: predict supports trained networks; "
                          "use morphgnn test for this model")
    target = _resolve_run(recipe, run, False, "predict")
    path = target.checkpoint(ckpt)
    files = _predict(comps, target, path, split or recipe["predict"]["split"], echo)
    return RunResult(target, {"files": [str(f) for f in files]})


def _predict(comps: Components, run: RunDir, ckpt: Path | None, split: str,
             echo: Callable[[str], Any]) -> list[Path]:

    dm = comps.datamodule
    dm.predict_split = split
    module = _module(comps, with_trivial=False)
    _load_weights(module, ckpt)
    with _quiet_lightning():
        trainer = _trainer(comps.recipe, run, "predict")
        outs = trainer.predict(module, datamodule=dm)
    return _save_predictions(comps, run, split, outs, echo)


def _save_predictions(comps: Components, run: RunDir, split: str, outs: list[Mapping[str, Any]],
                      echo: Callable[[str], Any]) -> list[Path]:
    import numpy as np

    dm = comps.datamodule
    merged = {k: torch.cat([o[k] for o in outs]).numpy() for k in outs[0]} if outs else {}
    if not merged:
        return []
    windows = dm.splits[split]
    names = dm.group_names(split)
    ends = windows.ends.numpy()[merged["index"]]
    offsets = np.asarray(windows.store.offsets)
    rec_pos = np.searchsorted(offsets, ends, side="right") - 1
    merged["step"] = ends - offsets[rec_pos]
    recordings = np.asarray(windows.store.names)[rec_pos]
    files = _write_predictions(run, split, merged, recordings, list(comps.head.feet), names,
                               comps.recipe["predict"]["format"])
    echo("predictions: " + ", ".join(str(f) for f in files))
    return files


def _write_predictions(run: RunDir, split: str, data: Mapping[str, Any], recordings: Any,
                       feet: list[str], groups: tuple[str, ...], fmt: str) -> list[Path]:
    import csv

    import numpy as np

    run.predictions.mkdir(parents=True, exist_ok=True)
    stem = split.replace("/", "_")
    files = []
    if fmt in ("npz", "both"):
        path = run.predictions / f"{stem}.npz"
        np.savez(path, recording=np.asarray(recordings, dtype=str), feet=np.asarray(feet),
                 **{k: np.asarray(v) for k, v in data.items()})
        files.append(path)
    if fmt in ("csv", "both"):
        path = run.predictions / f"{stem}.csv"
        per_foot = [k for k, v in data.items() if np.ndim(v) == 2]
        scalar = [k for k in ("index", "step", "state") if k in data]
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["recording", *scalar,
                        *[f"{k}/{f}" for k in per_foot for f in feet]])
            for i in range(len(recordings)):
                row = [recordings[i], *[int(data[k][i]) for k in scalar]]
                for k in per_foot:
                    row.extend(_fmt(v) for v in data[k][i])
                w.writerow(row)
        files.append(path)
    return files


def _fmt(v: Any) -> str:
    f = float(v)
    return str(int(f)) if f.is_integer() and abs(f) < 1e15 else f"{f:.6g}"

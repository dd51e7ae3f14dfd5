"""Regenerate docs/results.md: the simulated benchmarks, every model, several seeds, the report.

Usage::

    python benchmarks/results.py [--out docs/results] [--seeds 5] [--only NAME ...]
                                 [--data ROOT] [--work DIR] [--workers 2] [--records DIR]
                                 [--shard K/N] [--quick] [--estimate] [--report-only]

For every benchmark (``mini_cheetah_contact``, ``a1_grf``, ``hexapod_contact``,
``panda_contact``; see ``recipes/bench/*/sweep.yaml``) it

1. generates the benchmark's suite (``morphgnn.sim.ensure_suite``: ``<data>/<suite>-<hash12>``,
   reused when complete, an interrupted generation completed);
2. runs its sweep (``morphgnn.train.sweep.run_sweep``): every trained model with ``--seeds``
   seeds, the closed-form baselines (foot-velocity rule, majority, FBD) once; runs already
   tested are skipped and interrupted ones resumed, so a killed results run continues where it
   stopped when started again;
3. writes the tables of ``morphgnn report`` for its runs under ``<out>/<benchmark>/`` and
   assembles ``<out>.md`` (``docs/results.md``): how the numbers were made, then every
   benchmark's tables, each followed by the best network against the best one-sample
   heuristic per test group, saying where a heuristic comes within the seeds' spread.

Before starting it prints the estimated time of what is left to do (suite generation and every
run not yet tested, each run at its epoch cap: an upper bound) from throughputs measured on the
development machine (2 cores); ``--estimate`` prints it and stops.

Every finished run is *recorded*: the files the report reads (its recipe, ``summary.json``,
``test_metrics.json``; a GRF model's first seed also its test predictions) are copied to
``<out>/runs`` (``docs/results/runs``), the same layout as the runs folder, and the tables are made
from the records. The records are committed with the page, so a results run continued on another
machine (empty runs folder, suites regenerated) skips every recorded run and the page keeps
them. The SHA-256 of every suite recording file is kept beside them
(``<out>/runs/suites/<suite>.json``); a regenerated suite whose files differ stops the command
with one line naming the first file, so runs on different data are never mixed in one table.
``--shard K/N`` runs the K-th of N parts of each benchmark's runs only: N processes (one core
each) or machines share a benchmark without touching each other's runs, and their records merge.
The parts are balanced by each run's estimated time (longest first, each to the part with the
least time so far); the split depends on the sweep and its recipes alone, not on what is
recorded, so shards started apart in time or on other machines still never overlap.

``--quick`` runs the same pipeline on the tiny suites (``<suite>-tiny``, 4 s recordings), with 2
epochs of at most 20 batches and 2 seeds: a few minutes end to end, to see the layout (its
numbers mean nothing). Its runs go to their own folder, and ``--out`` defaults to
``<work>/quick/results`` instead of ``docs/results``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "recipes" / "bench"
COMMAND = "python benchmarks/results.py --out docs/results --seeds 5"


@dataclass(frozen=True)
class Benchmark:
    """One benchmark: its recipe folder (``recipes/bench/<name>``), suite and what it needs."""

    name: str
    title: str
    suite: str
    robot: str
    task: str
    needs: str = ""  # the install command of a plugin or extra it needs
    symmetry: bool = False  # measure every run's equivariance error on the test set
    seeds: int | None = None  # seeds of its trained models, in place of --seeds


BENCHMARKS = (
    Benchmark("mini_cheetah_contact", "Contact detection: simulated Mini-Cheetah",
              "mini-cheetah-contact-bench", "mini_cheetah", "contact"),
    Benchmark("a1_grf", "Ground reaction forces: simulated A1", "a1-grf-bench", "a1", "grf",
              "pip install 'morphgnn[dynamics]' (Pinocchio, for the FBD)"),
    Benchmark("hexapod_contact", "Contact detection: simulated hexapod", "hexapod-contact-bench",
              "hexapod", "contact", "pip install ./plugins/example-robot-plugin"),
    Benchmark("panda_contact", "Contact and contact force: simulated Franka Panda arm",
              "panda-contact-bench", "panda", "contact", "pip install ./plugins/morphgnn-robots"),
    Benchmark("mini_cheetah_symmetry", "Symmetry and sample efficiency: simulated Mini-Cheetah "
              "contact (MI-HGNN, MS-HGNN, MI-HGNN with mirror augmentation)",
              "mini-cheetah-contact-bench", "mini_cheetah", "contact", symmetry=True, seeds=3),
)

#: Training and evaluation throughput, windows per second, on the development machine (2 cores)
#: with the cores to itself: training at batch 30 through the whole pipeline, evaluation at batch
#: 512. The MI-HGNN contact model's rate is that of docs/performance.md less the pipeline's
#: overhead; the others follow from their cost relative to it (measured side by side on the
#: shared machine, and from their multiply-adds and parameter counts: the CNN's 10.9 M parameters
#: make its Adam step alone cost as much as the whole MI-HGNN step). See docs/results.md, *Time*.
TRAIN_RATE = {
    ("mini_cheetah_contact", "mihgnn"): 1500.0,
    ("mini_cheetah_contact", "cnn"): 215.0,
    ("mini_cheetah_contact", "cnn_aug"): 200.0,
    ("mini_cheetah_contact", "ecnn"): 315.0,
    ("a1_grf", "mihgnn"): 1200.0,
    ("a1_grf", "mlp"): 5000.0,
    ("hexapod_contact", "mihgnn"): 1000.0,
    ("panda_contact", "mihgnn"): 2500.0,
    ("panda_contact", "mihgnn_force"): 2500.0,
    ("mini_cheetah_symmetry", "mihgnn"): 1500.0,
    ("mini_cheetah_symmetry", "mihgnn_mirror"): 1400.0,
    ("mini_cheetah_symmetry", "mshgnn"): 900.0,
}
#: Linear models, closed-form fits and evaluation.
LINEAR_RATE, EVAL_RATE = 15000.0, 6000.0
#: FBD samples per second (the oracle, the estimated base state), whole test recordings.
FBD_RATE = {"oracle": 6000.0, "estimated": 2200.0}
#: Simulated seconds per CPU second (realistic sensors, every option), one worker per core.
SIM_RATE = {"mini_cheetah": 1.4, "a1": 1.6, "hexapod": 1.4, "panda": 2.6}
#: Start-up of one run (building, data, Lightning), seconds.
STARTUP = 8.0


def _say(text: str = "") -> None:
    print(text, flush=True)


# -- records: what the page is made from ----------------------------------------------------------
#: The files of a finished run the report reads (``morphgnn report``); a GRF run's first seed
#: keeps its test predictions too (the force trace).
RECORD_FILES = ("config.yaml", "summary.json", "test_metrics.json")


def _records(args: argparse.Namespace) -> Path:
    """The records folder: ``<out>/runs``, mirroring the runs folder (``bench/<benchmark>/...``)."""
    return Path(args.records) if args.records else Path(args.out) / "runs"


def record_run(run: Path, runs: Path, records: Path) -> Path | None:
    """Copy the files the report reads of the finished run ``run`` (a folder under ``runs``)
    to the same place under ``records``; returns the record (None when the run is not tested).

    The records are what the tables are made from, kept beside them (``docs/results/runs``), so
    a results run continued on another machine, whose runs folder is empty, skips what is
    recorded and the page covers every run done so far."""
    import shutil

    if not (run / "test_metrics.json").is_file():
        return None
    dest = records / run.relative_to(runs)
    dest.mkdir(parents=True, exist_ok=True)
    for name in RECORD_FILES:
        shutil.copy2(run / name, dest / name)
    pred = run / "predictions" / "test.npz"
    if pred.is_file() and "seed=0" in str(run.relative_to(runs)):
        (dest / "predictions").mkdir(exist_ok=True)
        shutil.copy2(pred, dest / "predictions" / "test.npz")
    return dest


def sync_records(runs: Path, records: Path) -> int:
    """Record every tested run under ``runs`` whose record is missing or older; returns how
    many were recorded."""
    n = 0
    for test in sorted(runs.rglob("test_metrics.json")) if runs.is_dir() else []:
        run = test.parent
        if not (run / "config.yaml").is_file():
            continue
        rec = records / run.relative_to(runs)
        newest = max((run / f).stat().st_mtime for f in RECORD_FILES if (run / f).is_file())
        if not (rec / "summary.json").is_file() or (rec / "summary.json").stat().st_mtime < newest:
            record_run(run, runs, records)
            n += 1
    return n


def suite_hashes(folder: Path) -> dict[str, str]:
    """The SHA-256 of every recording file of a generated suite folder (``suite.json``), from
    the folder's hash cache, which the runs' data fingerprints share."""
    from morphgnn.data.fingerprint import file_hashes

    info = json.loads((folder / "suite.json").read_text())
    return file_hashes(folder, sorted(r["file"] for r in info.get("recordings", [])))


def check_suite_records(suite: str, folder: Path, records: Path, benches: list[str]) -> None:
    """The records of ``benches`` were made on this suite's data: the hashes of its recording
    files are written beside the records the first time (``records/suites/<suite>.json``) and
    compared afterwards; records of other data stop the run with one line."""
    path = records / "suites" / f"{suite}.json"
    found = suite_hashes(folder)
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"suite": suite, "folder": folder.name, "files": found},
                                   indent=1) + "\n")
        return
    saved = json.loads(path.read_text()).get("files", {})
    differ = sorted(f for f in set(saved) | set(found) if saved.get(f) != found.get(f))
    if differ:
        kept = " and ".join(str(records / "bench" / b) for b in benches)
        raise SystemExit(
            f"results: the records of suite {suite} ({path}) were made on other data than "
            f"{folder} ({len(differ)} recording file(s) differ, first {differ[0]}); remove "
            f"{path} and {kept} to start these benchmarks afresh, or pass --records DIR")


# -- sweeps ---------------------------------------------------------------------------------------
def _sweep_file(bench: Benchmark, seeds: int, work: Path, quick: bool = False) -> Path:
    """The benchmark's sweep with ``seeds`` seeds (at most the benchmark's own number, if it
    has one) for its trained models (the blocks that list several seeds), written with absolute
    recipe paths under ``work/sweeps``; ``quick`` keeps the first and the last training
    fraction of a grid that lists several."""
    import yaml

    src = BENCH / bench.name / "sweep.yaml"
    doc = yaml.safe_load(src.read_text())
    blocks = doc["grid"] if isinstance(doc["grid"], list) else [doc["grid"]]
    for block in blocks:
        block["recipe"] = [str((src.parent / r).resolve()) for r in block["recipe"]]
        if len(block.get("seed", [0])) > 1:
            block["seed"] = list(range(min(bench.seeds, seeds) if bench.seeds else seeds))
        fractions = block.get("data.train_fraction")
        if quick and isinstance(fractions, list) and len(fractions) > 2:
            block["data.train_fraction"] = [fractions[0], fractions[-1]]
    doc["grid"] = blocks
    out = work / "sweeps" / f"{bench.name}.yaml"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(f"# written by benchmarks/results.py from {src.relative_to(ROOT)}\n"
                   + yaml.safe_dump(doc, sort_keys=False))
    return out


def _overrides(bench: Benchmark, args: argparse.Namespace, runs: Path) -> list[str]:
    out = [f"run.dir={runs}", f"data.root={args.data}", "trainer.enable_progress_bar=false"]
    if bench.task == "grf":
        out.append("predict.after_fit=true")  # the force trace of the report
    if args.quick:
        out += [f"data.simulate.suite={bench.suite}-tiny", "trainer.max_epochs=2",
                "trainer.limit_train_batches=20", "trainer.limit_val_batches=4"]
    return out


# -- estimates ------------------------------------------------------------------------------------
def _windows(spec: Any, seconds: float | None, stride: int, history: int) -> dict[str, int]:
    """Windows per split of a suite (no falls), from its table."""
    from morphgnn.sim.suite import _plan_for

    out = {"train": 0, "val": 0, "test": 0}
    for info, job in zip(spec.recordings, _plan_for(spec, seconds)):
        rows = job["seconds"] * spec.rate
        if info.role == "test":
            parts = {"test": rows}
        else:
            vf = info.val_fraction if info.role == "train" else 1.0
            parts = {"train": rows * (1 - vf), "val": rows * vf}
        for split, n in parts.items():
            out[split] += max(0, int((n - history) // stride) + 1)
    return out


def _point_seconds(bench: Benchmark, recipe: Any, windows: dict[str, int], spec: Any,
                   seconds: float | None) -> float:
    from morphgnn.sim.suite import _plan_for

    model = recipe["model"]["name"]
    key = recipe.path.stem if recipe.path is not None else model
    if model == "fbd":
        test_rows = sum(j["seconds"] * spec.rate for i, j in
                        zip(spec.recordings, _plan_for(spec, seconds)) if i.role == "test")
        return STARTUP + test_rows / FBD_RATE[recipe["model"].get("base_state", "oracle")]
    evaluation = (windows["test"] + windows["val"]) / EVAL_RATE
    if model in ("foot_velocity_rule", "majority"):
        return STARTUP + windows["train"] / LINEAR_RATE + evaluation
    epochs = int(recipe["trainer"]["max_epochs"])
    limit = recipe["trainer"].get("limit_train_batches")
    train = windows["train"]
    fraction = recipe["data"].get("train_fraction")
    if fraction is not None:  # a fraction of train + val
        train = min(train, int(float(fraction) * (windows["train"] + windows["val"])))
    if limit is not None:
        train = min(train, int(limit) * int(recipe["data"]["batch_size"]))
    rate = LINEAR_RATE if model == "last_step_linear" else TRAIN_RATE.get(
        (bench.name, key), TRAIN_RATE.get((bench.name, model), 1000.0))
    val = windows["val"] / EVAL_RATE
    return STARTUP + epochs * (train / rate + val) + windows["test"] / EVAL_RATE


def _estimate(plan: list[dict[str, Any]], args: argparse.Namespace) -> float:
    from morphgnn.report.format import markdown_table
    from morphgnn.sim.suite import _plan_for, get_suite, is_generated

    rows, total, seen = [], 0.0, set()
    for item in plan:
        bench, spec = item["bench"], get_suite(item["suite"])
        gen = 0.0
        if item["suite"] not in seen and not is_generated(spec, args.data):
            sim = sum(j["seconds"] for j in _plan_for(spec, None))
            gen = sim / SIM_RATE.get(bench.robot, 1.3) / max(1, min(args.workers, 2)) + 10.0
        seen.add(item["suite"])
        runs = sum(p["seconds"] for p in item["points"] if p["state"] != "done")
        left = sum(p["state"] != "done" for p in item["points"])
        total += gen + runs
        rows.append([bench.name, item["suite"], f"{gen / 60:.1f}",
                     f"{left} of {len(item['points'])}", f"{runs / 60:.1f}",
                     f"{(gen + runs) / 60:.1f}"])
    _say(markdown_table(["benchmark", "suite", "generation (min)", "runs left",
                         "runs (min, at the epoch cap)", "total (min)"], rows))
    _say(f"estimated time left: {total / 3600:.2f} h (an upper bound: every run at its epoch cap; "
         "throughputs of the development machine, 2 cores)")
    return total


def _plan(benches: list[Benchmark], args: argparse.Namespace, work: Path, runs: Path
          ) -> list[dict[str, Any]]:
    from morphgnn.sim.suite import get_suite
    from morphgnn.train.recipe import load_recipe
    from morphgnn.train.run import find_run_for
    from morphgnn.train.sweep import load_sweep

    plan = []
    for bench in benches:
        sweep = load_sweep(_sweep_file(bench, args.seeds, work, args.quick),
                           _overrides(bench, args, runs))
        suite = f"{bench.suite}-tiny" if args.quick else bench.suite
        spec = get_suite(suite)
        points = []
        for point in sweep.points:
            recipe = load_recipe(point.recipe, point.overrides)
            stride = int((recipe["data"].get("options") or {}).get("stride", 1))
            windows = _windows(spec, None, stride, int(recipe["data"]["history"]))
            run = find_run_for(recipe)
            state = "done" if run is not None and run.test_file.is_file() else (
                "resume" if run is not None and run.last.is_file() else "new")
            recorded = state != "done" and _recorded(recipe, _records(args))
            points.append({"name": point.name, "state": "done" if recorded else state,
                           "recorded": recorded, "windows": windows,
                           "seconds": _point_seconds(bench, recipe, windows, spec, None)})
        plan.append({"bench": bench, "suite": suite, "sweep": sweep, "points": points})
    return plan


def _recorded(recipe: Any, records: Path) -> bool:
    """A record of ``recipe``'s run (its latest version) exists under ``records``."""
    from morphgnn.errors import RecipeError
    from morphgnn.train.rundir import RunDir

    try:
        return RunDir.find(records, recipe.name, recipe["run"].get("version")).test_file.is_file()
    except RecipeError:
        return False


# -- checks ---------------------------------------------------------------------------------------
def _check(benches: list[Benchmark]) -> None:
    """Every robot (and Pinocchio for the FBD) is installed: one line per missing piece."""
    from morphgnn.registry import ROBOTS

    problems = []
    for b in benches:
        if b.robot not in ROBOTS.names():
            problems.append(f"{b.name}: robot '{b.robot}' is not installed ({b.needs})")
        if b.task == "grf":
            try:
                import pinocchio  # noqa: F401
            except ImportError:
                problems.append(f"{b.name}: the FBD baseline needs Pinocchio ({b.needs})")
    try:
        import mujoco  # noqa: F401
    except ImportError:
        problems.append("the suites need MuJoCo: pip install 'morphgnn[sim]'")
    if problems:
        raise SystemExit("results: " + "; ".join(problems) + "; or leave those benchmarks out "
                         "with --only")


# -- the document ---------------------------------------------------------------------------------
def _machine() -> str:
    import torch

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "?"
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, torch "
            f"{torch.__version__}; load average at the end {load}")


def _suite_rows(plan: list[dict[str, Any]], args: argparse.Namespace) -> list[list[Any]]:
    from morphgnn.sim.suite import get_suite, suite_folder

    rows = []
    for item in plan:
        spec = get_suite(item["suite"])
        info_path = suite_folder(spec, args.data) / "suite.json"
        wall, falls = "-", "-"
        if info_path.is_file():
            info = json.loads(info_path.read_text())
            wall = f"{info.get('elapsed', info.get('wall', 0)) / 60:.1f}"
            falls = str(sum(r.get("falls", 0) for r in info.get("recordings", [])))
        roles = [r.role for r in spec.recordings]
        groups = sorted({g for r in spec.recordings for g in r.groups})
        w = _measured_windows(args, item) or (item["points"][0]["windows"] if item["points"]
                                               else {})
        rows.append([f"`{item['suite']}`", spec.robot, f"{roles.count('train')} + "
                     f"{roles.count('test')}", f"{spec.simulation['seconds']:g} s",
                     ", ".join(groups), " / ".join(f"{w.get(k, 0):,}" for k in
                                                   ("train", "val", "test")), wall, falls])
    return rows


def _measured_windows(args: argparse.Namespace, item: dict[str, Any]) -> dict[str, int]:
    """The windows per split of the benchmark's finished runs, of the run with the most
    training windows (a run on a fraction of the training split has fewer; none: ``{}``)."""
    folder = _records(args) / "bench" / item["bench"].name
    found = [json.loads(path.read_text()).get("windows") or {}
             for path in (sorted(folder.rglob("summary.json")) if folder.is_dir() else [])]
    return max(found, key=lambda w: w.get("train", 0), default={})


def _settings(plan: list[dict[str, Any]], args: argparse.Namespace) -> list[list[Any]]:
    from morphgnn.train.recipe import load_recipe

    rows = []
    for item in plan:
        sweep = item["sweep"]
        recipe = load_recipe(sweep.points[0].recipe, sweep.points[0].overrides)
        stride = (recipe["data"].get("options") or {}).get("stride", 1)
        models = []
        for p in sweep.points:
            stem = p.recipe.stem
            if stem not in models:
                models.append(stem)
        rows.append([item["bench"].name, ", ".join(models), recipe["data"]["history"],
                     stride, recipe["trainer"]["max_epochs"],
                     recipe["early_stopping"]["patience"], recipe["data"]["batch_size"]])
    return rows


def _header(plan: list[dict[str, Any]], args: argparse.Namespace, elapsed: float) -> list[str]:
    from morphgnn.report.format import markdown_table

    quick = args.quick
    lines = ["# Results on the simulated benchmarks", ""]
    if quick:
        lines += ["> **QUICK RUN: these numbers mean nothing.** They come from `python "
                  "benchmarks/results.py --quick` (tiny suites of 4 s recordings, 2 epochs of at "
                  "most 20 batches, 2 seeds) and only show the layout of the tables. Regenerate "
                  f"this page with `{COMMAND}` (see *Time*).", ""]
    done = sum(p["state"] == "done" for item in plan for p in item["points"])
    total = sum(len(item["points"]) for item in plan)
    if not quick and done < total:
        per = ", ".join(f"{item['bench'].name} {sum(p['state'] == 'done' for p in item['points'])}"
                        f" of {len(item['points'])}" for item in plan)
        lines += [f"> **Partial: {done} of {total} runs are done** ({per}). The tables show "
                  "the runs done so far, each with its number of seeds; run the command again "
                  "to continue (runs already tested are skipped, an interrupted one resumes).",
                  ""]
    lines += [
        "Every table below is written by `benchmarks/results.py`, the one command that "
        "regenerates this page:", "", "```bash", COMMAND, "```", "",
        "It generates the four benchmark suites of `morphgnn.sim` (or reuses them: each lives in "
        "`<data root>/<suite>-<hash12>` of its parameters), runs each benchmark's sweep "
        "(`recipes/bench/<benchmark>/sweep.yaml`: every model of the paper for its task and the "
        "heuristic baselines of [baselines.md](baselines.md)), every trained model with "
        f"{args.seeds} seeds and the deterministic baselines once, and writes the tables through "
        "`morphgnn report` (mean +- std over seeds, per test group; files under `results/`). "
        "Runs already tested are skipped and interrupted ones resumed, so a killed results run "
        "continues where it stopped when started again. Every finished run is recorded in "
        "`results/runs/` (its recipe, `summary.json` and `test_metrics.json`, kept with this "
        "page) and the tables are made from the records, so the command continued on another "
        "machine skips what is recorded; the hashes of the suites' files are recorded too "
        "(`results/runs/suites/`) and a regenerated suite whose files differ is refused. "
        "`--shard K/N` splits each benchmark's runs between N processes or machines, in parts "
        "of about equal estimated time. "
        "`--estimate` prints the time left "
        "without running anything; `--quick` runs the whole pipeline on tiny suites in a few "
        "minutes.", "",
        "The symmetry benchmark (`mini_cheetah_symmetry`, on the Mini-Cheetah contact suite) "
        "trains MI-HGNN, MS-HGNN (exactly equivariant under the group found for the robot, "
        "[symmetry.md](symmetry.md)) and MI-HGNN with mirror augmentation on fractions 0.025 to "
        "0.85 of the training windows, 3 seeds each, and measures every trained model's "
        "equivariance error on the test windows (`morphgnn.symmetry.equivariance`).", "",
        "The data are simulated (MuJoCo and morphgnn's own controllers, "
        "[simulation.md](simulation.md)), measured by realistic sensors while the gait, the "
        "commands and the load vary and the robot is pushed: not the paper's datasets. The "
        "heuristic rows (the foot-velocity rule and the logistic regression on the last sample) "
        "show how much of each task one sample decides.", "",
        "## Suites", "",
        markdown_table(["suite", "robot", "train + test recordings", "length", "test groups",
                        "train / val / test windows", "generation (min)", "falls"],
                       _suite_rows(plan, args)), "",
        "## Settings", "",
        markdown_table(["benchmark", "models (recipes)", "history", "window stride",
                        "epoch cap", "patience", "batch"], _settings(plan, args)), "",
        "Deviations from the paper, for every model alike: the window stride (every k-th window "
        "of every split; the windows per split are in the suites' table), the epoch cap (the "
        "paper: 100), 5 seeds (the paper: 8). The optimiser is the paper's (Adam, lr 1e-4 for "
        "MI-HGNN, CNN, CNN-aug and the MLP, 1e-5 for the ECNN; the logistic / linear regression "
        "on the last sample: 1e-3), early stopping on the validation loss with patience 10. The "
        "FBD and the closed-form baselines see the same test windows as the networks. The arm's "
        "force models (`mihgnn_force`, `linear_force`) have no paper setting: their inputs are "
        "normalised over the dataset (a steady press is a level of the joint torques, which a "
        "per-window z-score removes) and their loss is the Huber loss of the error vector "
        "(delta 10 N; docs/arms.md, *Loss*), the contact models' settings otherwise.", "",
        "Models (the report's row labels): `mihgnn` MI-HGNN (h = 128, L = 8, the paper's "
        "size); `cnn`, `cnn-aug`, `ecnn` the contact baselines of the paper; `mlp` and `fbd` the "
        "GRF baselines, `fbd (base_state=oracle)` with the simulator's true base state and `fbd "
        "(base_state=estimated)` with the state a robot estimates from its IMU and leg odometry; "
        "`foot_velocity_rule` contact iff the last sample's forward foot velocity is below a "
        "per-foot threshold fitted on the training windows; `last_step_linear` a per-foot "
        "logistic (contact) or linear (GRF, force) regression on the last sample; `majority` the "
        "majority label (contact) or mean force (GRF, force) of every foot or end effector in "
        "the training windows; "
        "`mshgnn` MS-HGNN (|G| c = 128, L = 8) and `mihgnn-aug` MI-HGNN trained with mirror "
        "augmentation (p = 0.5).", "",
        "## Time", "",
        *_time_lines(args, elapsed),
    ]
    return lines


def _time_lines(args: argparse.Namespace, elapsed: float) -> list[str]:
    """The estimate of the full command, and what this one took."""
    import contextlib
    import io

    full = argparse.Namespace(**{**vars(args), "quick": False, "seeds": 5})
    benches = [b for b in BENCHMARKS if not args.only or b.name in args.only]
    with contextlib.redirect_stdout(io.StringIO()) as text:
        plan = _plan(benches, full, Path(args.work_full), Path(args.work_full) / "runs")
        fresh = argparse.Namespace(**{**vars(full), "data": Path(args.work_full) / "no-data"})
        for item in plan:
            for point in item["points"]:
                point["state"] = "new"
        _estimate(plan, fresh)
    table = [line for line in text.getvalue().splitlines() if line.startswith("|")]
    total = text.getvalue().split("estimated time left: ")[-1].split(" h")[0]
    return [
        f"Estimated time of `{COMMAND}` from nothing (every suite generated, every run at its "
        f"epoch cap, so an upper bound), as `--estimate` prints it: **{total} h** on the "
        "development machine (2 cores to itself):", "", *table, "",
        "The estimate uses throughputs of that machine (`TRAIN_RATE`, `SIM_RATE` in "
        "`benchmarks/results.py`): MI-HGNN trains 1,500 contact windows per second (the "
        "end-to-end rate of docs/performance.md less the pipeline's overhead), the CNN, "
        "CNN-aug and ECNN 7, 7.5 and 4.8 times fewer (their cost relative to MI-HGNN measured "
        "side by side), the simulator runs 1.4-2.6 simulated seconds per CPU second. On a "
        "machine shared with other jobs everything takes several times longer. Early stopping "
        "ends most runs before the cap.", "",
        f"This page: {_runs_hours(args):.2f} h of wall time for all its runs (the sum of the "
        f"*Runs* tables), {elapsed / 3600:.2f} h for the command that wrote it (runs done by "
        f"earlier, interrupted commands not counted); machine: {_machine()}.", "",
    ]


def _runs_hours(args: argparse.Namespace) -> float:
    """The wall time of every recorded run, hours (``command_seconds``)."""
    total = 0.0
    folder = _records(args) / "bench"
    for path in folder.rglob("summary.json") if folder.is_dir() else []:
        try:
            total += float(json.loads(path.read_text()).get("command_seconds") or 0.0)
        except (OSError, ValueError):
            continue
    return total / 3600


# -- heuristics against the networks ---------------------------------------------------------
#: One-sample heuristics (report labels): what a model that sees no history achieves.
HEURISTICS = ("foot_velocity_rule", "last_step_linear")
#: Neither networks nor one-sample heuristics: constant predictors and the physics baseline.
OTHERS = ("majority", "fbd", "trivial")


def _base(label: str) -> str:
    """A report row label's model name (``fbd (base_state=oracle)`` -> ``fbd``)."""
    return label.split(" ")[0]


def _kind(label: str) -> str:
    base = _base(label)
    return "heuristic" if base in HEURISTICS else "other" if base in OTHERS else "network"


def _read_csv(path: Path) -> list[dict[str, str]]:
    import csv

    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _best(entries: list[tuple], lower: bool) -> tuple:
    return (min if lower else max)(entries, key=lambda e: e[1])


def _margin(best: tuple, other: tuple, lower: bool) -> float:
    """How much better ``best``'s mean is than ``other``'s (positive: better)."""
    return (other[1] - best[1]) if lower else (best[1] - other[1])


def _comparison(rows: list[tuple[str, list[tuple]]], metric: str, lower: bool,
                title: str = "Heuristics against the networks") -> list[str]:
    """Per group the best network against the best one-sample heuristic (entries ``(label,
    mean, std[, seeds])`` over seeds) and a sentence: clearly beaten (by more than the two
    spreads together) or not; a network of one seed is marked, its spread being unknown."""
    from morphgnn.report.format import markdown_table

    table, close, constant = [], [], []
    for group, entries in rows:
        nets = [e for e in entries if _kind(e[0]) == "network"]
        heur = [e for e in entries if _kind(e[0]) == "heuristic"]
        if not nets or not heur:
            continue
        n, h = _best(nets, lower), _best(heur, lower)
        margin = _margin(n, h, lower)
        clear = margin > n[2] + h[2]
        single = len(n) > 3 and n[3] == 1  # one seed: no spread to compare with
        constant += [f"{group} ({c[0]} {c[1]:.3f})" for c in entries
                     if _base(c[0]) == "majority" and _margin(n, c, lower) <= n[2] + c[2]]
        if not clear:
            close.append(group)
        table.append([group, f"{n[0]} {n[1]:.3f} +- {n[2]:.3f}", f"{h[0]} {h[1]:.3f} +- "
                      f"{h[2]:.3f}", f"{margin:+.3f}",
                      ("yes" if clear else "**no**") + (" (1 seed)" if single else "")])
    if not table:
        return []
    better = "lower" if lower else "higher"
    text = (f"The best network beats the best one-sample heuristic in every group by more than "
            f"the seeds' spread ({metric}, {better} is better)." if not close else
            f"In {', '.join(close)} a one-sample heuristic comes within the seeds' spread of the "
            f"best network or beats it ({metric}, {better} is better): there, the history the "
            "networks see adds little.")
    if constant:
        text += (" The constant predictor (the training set's majority label or mean value) "
                 "comes within the spread of the best network or beats it in "
                 f"{', '.join(constant)}.")
    if any(row[-1].endswith("(1 seed)") for row in table):
        text += (" Rows marked *1 seed*: the network has one seed so far, so its spread is not "
                 "known yet.")
    return [f"### {title}", "", text, "",
            markdown_table(["group", "best network", "best one-sample heuristic",
                            "margin", "clearly beaten"], table), ""]


def verdict_lines(tables: Path) -> list[str]:
    """The comparison of the networks with the one-sample heuristics from a benchmark's report
    tables (``contact_groups.csv``: state accuracy per group; ``grf.csv``: RMSE per group;
    ``force_groups.csv``: the force heads' RMSE per group)."""
    out: list[str] = []
    path = tables / "contact_groups.csv"
    if path.is_file():
        out += _comparison(_group_rows(_read_csv(path), "state_acc"), "state accuracy",
                           lower=False)
    path = tables / "grf.csv"
    if path.is_file():
        data = _read_csv(path)
        labels = [k[:-len(" mean")] for k in (data[0] if data else {}) if k.endswith(" mean")]
        rows = [(r["group"], [(lab, float(r[f"{lab} mean"]), float(r[f"{lab} std"] or 0.0))
                              for lab in labels if r.get(f"{lab} mean")]) for r in data]
        out += _comparison(rows, "RMSE, N", lower=True)
    path = tables / "force_groups.csv"
    if path.is_file():
        out += _comparison(_group_rows(_read_csv(path), "rmse"), "force RMSE, N", lower=True,
                           title="Heuristics against the networks: contact force")
    return out


def _group_rows(data: list[dict[str, str]], key: str) -> list[tuple[str, list[tuple]]]:
    """Per test group of a per-group table (columns ``<key>_<group>_mean`` / ``_std``), the
    entries ``(model, mean, std, seeds)`` of the models that have it."""
    groups = [k[len(key) + 1:-len("_mean")] for k in (data[0] if data else {})
              if k.startswith(f"{key}_") and k.endswith("_mean")]
    return [(g, [(r["model"], float(r[f"{key}_{g}_mean"]), float(r[f"{key}_{g}_std"] or 0.0),
                  int(r.get("seeds") or 0)) for r in data if r.get(f"{key}_{g}_mean")])
            for g in groups]


def _document(plan: list[dict[str, Any]], args: argparse.Namespace, runs: Path,
              elapsed: float) -> Path:
    from morphgnn.report import report

    out = Path(args.out)
    lines = _header(plan, args, elapsed)
    for item in plan:
        bench = item["bench"]
        folder = _records(args) / "bench" / bench.name
        lines += [f"## {bench.title} (`{item['suite']}`)", ""]
        if not folder.is_dir():
            lines += ["No runs yet.", ""]
            continue
        files = report(folder, out=out / bench.name, echo=lambda *_: None)
        text = files["report"].read_text().splitlines()
        body = [line.replace("## ", "### ", 1) if line.startswith("## ") else line
                for line in text[1:]]
        body = [line.replace("](", f"]({out.name}/{bench.name}/", 1)
                if line.startswith("![") else line for line in body]
        lines += body + [""] + verdict_lines(out / bench.name)
    doc = out.with_suffix(".md")
    doc.parent.mkdir(parents=True, exist_ok=True)
    doc.write_text("\n".join(lines).rstrip() + "\n")
    return doc


def _seed_of(point: Any) -> int:
    for item in point.overrides:
        key, _, value = str(item).partition("=")
        if key == "seed":
            return int(value)
    return 0


def seed_major(points: Any) -> list[Any]:
    """The points with every model's first seed before any model's second, and within a seed
    the models of one setting (e.g. one training fraction) next to each other: a results run
    stopped early has all models with the same number of seeds (give or take one), compared at
    the same settings."""
    def setting(point: Any) -> tuple[str, ...]:
        return tuple(o for o in point.overrides if not str(o).startswith(("seed=", "name=")))

    order = {}
    for p in points:
        order.setdefault(setting(p), len(order))
    return [p for _, p in sorted(enumerate(points),
                                 key=lambda ip: (_seed_of(ip[1]), order[setting(ip[1])], ip[0]))]


def _add_command_seconds(run: Any, seconds: float) -> None:
    """Add ``seconds`` to the ``command_seconds`` of ``run`` (a ``RunDir``): the time of every
    command that worked on it, interrupted ones included."""
    earlier = float(run.read_json("summary.json").get("command_seconds", 0.0) or 0.0)
    run.update_summary(command_seconds=round(earlier + seconds, 2))


def _add_seconds(point: Any, seconds: float) -> None:
    """Add ``seconds`` to the ``command_seconds`` of ``point``'s run (an interrupted run)."""
    from morphgnn.train.recipe import load_recipe
    from morphgnn.train.run import find_run_for

    run = find_run_for(load_recipe(point.recipe, point.overrides))
    if run is not None and (run.path / "summary.json").is_file():
        _add_command_seconds(run, seconds)


def shard_parts(seconds: list[float], n: int) -> list[int]:
    """The part (0 .. n - 1) of every run given its estimated ``seconds``: longest first, each
    to the part with the least time so far (ties: the earlier run, the lower part), so that n
    parts of a sweep whose runs differ a lot in cost (an MI-HGNN run against a linear fit) end
    at about the same time."""
    load, part = [0.0] * n, [0] * len(seconds)
    for i in sorted(range(len(seconds)), key=lambda i: (-seconds[i], i)):
        k = min(range(n), key=lambda k: (load[k], k))
        part[i], load[k] = k, load[k] + seconds[i]
    return part


def _run_timed(sweep: Any, echo: Callable[[str], None], run_sweep: Callable,
               symmetry: bool = False, skip: frozenset[str] = frozenset(),
               done: Callable[[Path], Any] = lambda run: None,
               shard: tuple[int, int] = (0, 1), cost: Mapping[str, float] | None = None) -> None:
    """Run the sweep point by point (seed-major) and add each run's wall time (building,
    fitting, testing) to its ``summary.json`` as ``command_seconds`` (what the report's *Runs*
    table shows); with ``symmetry``, also its equivariance error on the test set
    (:func:`morphgnn.symmetry.equivariance.run_equivariance`, in ``summary.json``). Points
    named in ``skip`` (recorded by an earlier results run) are left out; ``done`` is called
    with every finished run's folder (to record it). ``shard`` ``(k, n)`` runs the k-th of n
    parts only (:func:`shard_parts` of the points' estimated seconds ``cost``, by name; without
    it, every run costs the same), so n processes or machines share a benchmark without
    touching each other's runs."""
    from dataclasses import replace

    from morphgnn.train.rundir import RunDir

    points = seed_major(sweep.points)
    parts = shard_parts([float((cost or {}).get(p.name, 1.0)) for p in points], shard[1])
    for i, point in enumerate(points, 1):
        if parts[i - 1] != shard[0]:
            continue
        if point.name in skip:
            echo(f"[{i}/{len(points)}] {point.name}: recorded, skipped")
            continue
        t0 = time.time()
        try:
            entry = run_sweep(replace(sweep, points=(point,)),
                              echo=lambda line, i=i: echo(str(line).replace(
                                  "[1/1]", f"[{i}/{len(points)}]")))[0]
        except KeyboardInterrupt:
            _add_seconds(point, time.time() - t0)  # the time so far counts when it resumes
            raise
        if not entry.get("run"):
            continue
        run = RunDir(entry["run"])
        if entry["state"] != "done":
            _add_command_seconds(run, time.time() - t0)
        if symmetry and run.test_file.is_file() and \
                "equivariance" not in run.read_json("summary.json"):
            from morphgnn.symmetry.equivariance import summary_of
            from morphgnn.train.equivariance import run_equivariance

            err = run_equivariance(run.path)
            echo(f"    equivariance error ({err['group']}, {err['windows']} test windows): "
                 f"{summary_of(err):.4f}")
        done(run.path)


# -- main -----------------------------------------------------------------------------------------
def main(argv: list[str] | None = None, echo: Callable[[str], None] = _say) -> int:
    from morphgnn.sim.suite import default_root

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=None, help="tables folder; the document is OUT.md "
                        "(default: docs/results, with --quick WORK/quick/results)")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per trained model "
                        "(default: 5, with --quick 2)")
    parser.add_argument("--only", nargs="+", choices=[b.name for b in BENCHMARKS],
                        help="run these benchmarks only")
    parser.add_argument("--data", type=Path, default=default_root(),
                        help=f"root of the suites (default: {default_root()})")
    parser.add_argument("--work", type=Path, default=default_root().parent / "results",
                        help="runs and sweeps (default: the cache's results folder)")
    parser.add_argument("--workers", type=int, default=2, help="simulation processes")
    parser.add_argument("--quick", action="store_true", help="tiny suites, 2 short epochs")
    parser.add_argument("--estimate", action="store_true", help="print the estimate and stop")
    parser.add_argument("--report-only", action="store_true", help="write the document from "
                        "the runs done so far, run nothing (benchmarks without runs say so)")
    parser.add_argument("--shard", default="0/1", metavar="K/N", help="run the K-th of N parts "
                        "of the runs only (K from 0; parts balanced by estimated time), so N "
                        "processes or machines share the work; their records merge (default: "
                        "0/1, every run)")
    parser.add_argument("--records", type=Path, default=None, help="where the finished runs' "
                        "records are kept, the tables' source (default: OUT/runs)")
    args = parser.parse_args(argv)
    args.seeds = args.seeds or (2 if args.quick else 5)
    try:
        shard = tuple(int(x) for x in args.shard.split("/"))
        if len(shard) != 2 or not 0 <= shard[0] < shard[1]:
            raise ValueError
    except ValueError:
        parser.error(f"--shard {args.shard}: expected K/N with 0 <= K < N, e.g. 0/2 and 1/2")
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    work = args.work.expanduser() / ("quick" if args.quick else "full")
    args.out = args.out or str((work / "results") if args.quick else ROOT / "docs" / "results")
    args.data = args.data.expanduser()
    runs = work / "runs"
    args.runs = str(runs)
    args.work_full = str(args.work.expanduser() / "full")
    benches = [b for b in BENCHMARKS if not args.only or b.name in args.only]
    _check(benches)
    records = _records(args)
    synced = sync_records(runs, records)
    if synced:
        echo(f"recorded {synced} finished run(s) of {runs} in {records}")
    plan = _plan(benches, args, work, runs)
    _estimate(plan, args)
    if args.estimate:
        return 0
    if args.report_only:
        doc = _document(plan, args, runs, 0.0)
        echo(f"wrote {doc} (tables in {args.out}) from the runs done so far")
        return 0
    from morphgnn.sim.suite import ensure_suite
    from morphgnn.train.sweep import run_sweep

    start = time.time()
    for suite in dict.fromkeys(item["suite"] for item in plan):  # a shared suite: checked once
        folder = ensure_suite(suite, args.data, workers=args.workers, log=echo)
        check_suite_records(suite, folder, records,
                            [i["bench"].name for i in plan if i["suite"] == suite])
    def status(line: str) -> None:  # quick mode: the sweeps' one line per run only
        if str(line).startswith("["):
            echo(line)

    for item in plan:
        echo(f"== {item['bench'].name}: {len(item['points'])} runs")
        recorded = frozenset(p["name"] for p in item["points"] if p["recorded"])
        _run_timed(item["sweep"], echo if not args.quick else status, run_sweep,
                   item["bench"].symmetry, skip=recorded,
                   done=lambda run: record_run(run, runs, records), shard=shard,
                   cost={p["name"]: p["seconds"] for p in item["points"]})
    doc = _document(plan, args, runs, time.time() - start)
    echo(f"wrote {doc} (tables in {args.out}) in {(time.time() - start) / 60:.1f} min")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("results: interrupted; the runs done so far are kept and an interrupted run is "
              "saved: run the same command again to continue", file=sys.stderr)
        sys.exit(130)

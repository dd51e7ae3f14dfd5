"""The paper's tables and figures over many runs: :func:`report`.

:func:`report` searches a folder for runs (folders with ``config.yaml`` and
``test_metrics.json``), groups runs that differ only in their seed into one *variant*, and
writes, as Markdown (``report.md``) and CSV:

- ``contact.csv``: per variant, state accuracy, mean F1 and per-foot F1 (mean +- std over seeds)
  and the parameter count (the paper's Fig. 4a and Table I);
- ``contact_groups.csv``: per variant, state accuracy and mean F1 per test group (mean +- std
  over seeds);
- ``grf.csv``: RMSE per test group and variant (Table III);
- ``ablation.csv``: MI-HGNN layers x hidden size, parameters, state accuracy (Table II);
- ``sample_efficiency.csv``: mean F1 against the fraction of the training set (Fig. 4b);
- ``ee_contact.csv``: the end-effector contact head's table, like ``contact.csv``;
- ``force.csv``: the end-effector force heads (``force``, ``wrench``): RMSE, RMSE of the
  magnitude and the angle error of the force's direction per variant; ``force_groups.csv``:
  their RMSE per test group (mean +- std over seeds);

and the figures (PNG, matplotlib's Agg backend): ``sample_efficiency.png``, ``per_leg_f1.png``
and ``grf_trace.png`` (predicted vs ground-truth z-GRF on a stretch of a test recording, from the
runs' ``predictions/test.npz``, written by ``morphgnn predict``).

The contact and GRF tables also hold the trivial predictor (majority class per foot for contact,
mean force per foot for GRF, fitted on the training split), read from the ``trivial`` entry of
the runs' ``test_metrics.json``: one row (or GRF column) per dataset, left out for a dataset that
has runs of the ``majority`` model (the same predictor, as a run of its own). Every model run is
a row, the heuristic baselines (``foot_velocity_rule``, ``last_step_linear``, ``majority``) and
the FBD (``fbd (base_state=...)``) included. A test group made of one recording is labelled with
it (``Unseen Gait (pronk_flat)``). ``runs.csv`` (and the *Runs* section) gives per model the
windows, the epochs trained and the wall time per run (mean +- std over seeds): the summary's
``command_seconds`` (the whole run, timed by ``benchmarks/results.py``), else its
``fit_seconds``, else the time from the recipe to the test metrics.
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from ..errors import MorphGNNError
from ..nested import flatten_keys
from .format import GROUP_LABELS, markdown_table, ordered_sets
from .plots import grf_trace, pyplot, save
from .run import read_json

__all__ = ["report", "collect_runs", "RunRecord", "Variant", "IGNORED"]

#: Recipe keys that do not make two runs different experiments.
IGNORED = ("seed", "name", "run", "trainer", "predict", "data.root", "data.num_workers",
           "data.download", "data.eval_batch_size", "data.simulate", "early_stopping.enabled",
           "checkpoint")
_TRIVIAL = {"contact": "majority per foot", "grf": "mean per foot",
            "ee_contact": "majority per end effector", "force": "mean per end effector"}
#: The headline metrics of the end-effector force table: (key, column title).
_FORCE_KEYS = (("rmse", "RMSE (N)"), ("rmse_norm", "RMSE of |f| (N)"),
               ("angle_mean", "angle error (deg)"))


@dataclass
class RunRecord:
    """One finished run: where it is, its resolved recipe, test metrics and summary."""

    path: Path
    config: dict[str, Any]
    test: dict[str, Any]
    summary: dict[str, Any]

    def flat(self) -> dict[str, Any]:
        return flatten_keys(self.config)


@dataclass
class Variant:
    """Runs that differ only in their seed."""

    key: tuple
    runs: list[RunRecord] = field(default_factory=list)
    label: str = ""

    @property
    def config(self) -> dict[str, Any]:
        return self.runs[0].config

    def values(self, getter) -> list[float]:
        out = []
        for r in self.runs:
            v = getter(r.test)
            if v is not None and not (isinstance(v, float) and math.isnan(v)):
                out.append(float(v))
        return out




def _ignored(key: str) -> bool:
    return any(key == k or key.startswith(k + ".") for k in IGNORED)


def collect_runs(root: str | os.PathLike[str]) -> list[RunRecord]:
    """Every run folder under ``root`` with a resolved recipe and test metrics."""
    from omegaconf import OmegaConf

    root = Path(root)
    if not root.is_dir():
        raise MorphGNNError(f"{root}: not a folder of runs")
    records = []
    for cfg in sorted(root.rglob("config.yaml")):
        test = cfg.parent / "test_metrics.json"
        if not test.is_file():
            continue
        config = OmegaConf.to_container(OmegaConf.load(cfg), resolve=False)
        records.append(RunRecord(cfg.parent, config, read_json(test),
                                 read_json(cfg.parent / "summary.json")))
    return records


def _variants(records: Sequence[RunRecord]) -> list[Variant]:
    by_key: dict[tuple, Variant] = {}
    for r in records:
        flat = r.flat()
        key = tuple(sorted((k, json.dumps(v, sort_keys=True)) for k, v in flat.items()
                           if not _ignored(k) and v is not None))
        by_key.setdefault(key, Variant(key)).runs.append(r)
    variants = list(by_key.values())
    for v in variants:
        v.label = _label(v, variants)
    return sorted(variants, key=lambda v: v.label)


def _model_name(v: Variant) -> str:
    aug = (v.config.get("data") or {}).get("augment") or {}
    return v.config["model"]["name"] + ("-aug" if aug else "")


def _label(v: Variant, variants: Sequence[Variant]) -> str:
    """The model's name (``-aug`` with augmentation) and the keys its sibling variants vary."""
    name = _model_name(v)
    same = [o for o in variants if _model_name(o) == name
            and o.config["head"]["name"] == v.config["head"]["name"]]
    mine = dict(v.key)
    keys = {k for o in same for k in dict(o.key)} | set(mine)
    shown = sorted(k for k in keys if not k.startswith(("data.augment", "data.train_fraction"))
                   and any(dict(o.key).get(k) != mine.get(k) for o in same))
    parts = [f"{k.split('.')[-1]}={json.loads(mine[k]) if k in mine else '-'}" for k in shown]
    return name + (f" ({', '.join(parts)})" if parts else "")


def _stats(values: Sequence[float]) -> tuple[float | None, float | None]:
    if not values:
        return None, None
    mean = sum(values) / len(values)
    if len(values) < 2:
        return mean, 0.0
    var = sum((x - mean) ** 2 for x in values) / (len(values) - 1)
    return mean, math.sqrt(var)


def _pm(values: Sequence[float], digits: int = 3) -> str:
    mean, std = _stats(values)
    if mean is None:
        return ""
    return f"{mean:.{digits}f} +- {std:.{digits}f}" if len(values) > 1 else f"{mean:.{digits}f}"


def _pm_same(values: Sequence[float], digits: int = 3) -> str:
    """:func:`_pm`, with one value where all runs agree (the trivial predictor of one dataset)."""
    return _pm(values[:1] if len(set(values)) == 1 else values, digits)


def _dataset(r: RunRecord) -> str:
    """The data a run used: its dataset's name, or the simulated suite's."""
    sim = (r.config.get("data") or {}).get("simulate") or {}
    return str(sim.get("suite") or r.config.get("dataset"))


def _trivial_variants(variants: Sequence[Variant], task: str) -> list[Variant]:
    """The trivial predictor's test metrics of the runs of ``variants``, one variant per dataset.

    Each run's ``test`` is the ``trivial`` entry of its ``test_metrics.json`` (``overall`` and
    ``groups``, like the network's); runs without one are left out, and so are datasets with
    runs of the ``majority`` model (the same predictor, already a row).
    """
    majority = {_dataset(r) for v in variants if v.config["model"]["name"] == "majority"
                for r in v.runs}
    by_data: dict[str, Variant] = {}
    for v in variants:
        for r in v.runs:
            triv = r.test.get("trivial") or {}
            name = _dataset(r)
            if triv.get("overall") and name not in majority:
                by_data.setdefault(name, Variant(("trivial", name))).runs.append(
                    RunRecord(r.path, r.config, triv, r.summary))
    for name, t in by_data.items():
        t.label = f"trivial ({_TRIVIAL[task]}" + (f", {name})" if len(by_data) > 1 else ")")
    return list(by_data.values())


def _group_names(variants: Sequence[Variant]) -> list[str]:
    """The test groups of ``variants`` (group sets if recorded, ``unseen_total`` last)."""
    groups: list[str] = []
    for v in variants:
        sets = (ordered_sets(v.runs[0].test.get("group_sets") or {})
                or list(v.runs[0].test.get("groups") or {}))
        groups += [g for g in sets if g not in groups]
    return groups


def _group_label(group: str, variants: Sequence[Variant]) -> str:
    """A group's display name; a group of one recording names it (``Unseen Gait (pronk)``)."""
    label = GROUP_LABELS.get(group, group)
    for v in variants:
        members = (v.runs[0].test.get("group_sets") or {}).get(group)
        if members is not None:
            return f"{label} ({members[0]})" if len(members) == 1 else label
    return label


def _group_getter(group: str, key: str):
    return lambda t: (t.get("overall") if group == "overall" else
                      (t.get("groups") or {}).get(group, {})).get(key)


def _params(v: Variant) -> int | None:
    t = v.runs[0].test
    return t.get("num_parameters_published") or t.get("num_parameters")


def _write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def _contact_table(variants: Sequence[Variant], out: Path, md: list[str],
                   task: str = "contact", title: str = "Contact detection") -> None:
    rows, csv_rows = [], []
    feet: list[str] = []
    for v in variants:
        feet = feet or list(v.runs[0].test.get("feet") or [])
    for v in variants:
        acc = v.values(lambda t: t["overall"].get("state_acc"))
        f1 = v.values(lambda t: t["overall"].get("f1_mean"))
        legs = [v.values(lambda t, f=f: t["overall"].get(f"f1/{f}")) for f in feet]
        rows.append([v.label, _params(v), len(v.runs), _pm(acc), _pm(f1), *[_pm(x) for x in legs]])
        csv_rows.append([v.label, _params(v), len(v.runs), *_stats(acc), *_stats(f1),
                         *[s for x in legs for s in _stats(x)]])
    for triv in _trivial_variants(variants, task):
        acc = triv.values(lambda t: t["overall"].get("state_acc"))
        f1 = triv.values(lambda t: t["overall"].get("f1_mean"))
        legs = [triv.values(lambda t, f=f: t["overall"].get(f"f1/{f}")) for f in feet]
        rows.append([triv.label, "-", "-", _pm_same(acc), _pm_same(f1),
                     *[_pm_same(x) for x in legs]])
        csv_rows.append([triv.label, None, None, *_stats(acc), *_stats(f1),
                         *[s for x in legs for s in _stats(x)]])
    md += [f"## {title} (test set)", "",
           markdown_table(["model", "parameters", "seeds", "state accuracy", "mean F1",
                           *[f"F1 {f}" for f in feet]], rows), ""]
    _write_csv(out / f"{task}.csv",
               ["model", "parameters", "seeds", "state_acc_mean", "state_acc_std", "f1_mean_mean",
                "f1_mean_std", *[f"f1_{f}_{s}" for f in feet for s in ("mean", "std")]], csv_rows)


def _group_table(variants: Sequence[Variant], out: Path, md: list[str], task: str,
                 keys: Sequence[tuple[str, str | None]], title: str, csv_name: str) -> None:
    """Per variant (and the trivial predictor of ``task``) each metric of ``keys`` (its key and
    the caption of its table, or None for a single table) per test group and overall, mean +-
    std over seeds; the CSV has the columns ``<key>_<group>_mean`` / ``_std``."""
    groups = _group_names(variants)
    if not groups:
        return
    groups.append("overall")
    trivials = _trivial_variants(variants, task)
    md += [f"## {title}", ""]
    for key, caption in keys:
        rows = [[v.label, len(v.runs), *[_pm(v.values(_group_getter(g, key))) for g in groups]]
                for v in variants]
        rows += [[t.label, "-", *[_pm_same(t.values(_group_getter(g, key))) for g in groups]]
                 for t in trivials]
        md += [*([f"{caption}:", ""] if caption else []), markdown_table(
            ["model", "seeds", *[_group_label(g, variants) for g in groups]], rows), ""]
    _write_csv(out / csv_name,
               ["model", "seeds", *[f"{key}_{g}_{s}" for key, _ in keys for g in groups
                                    for s in ("mean", "std")]],
               [[v.label, seeds, *[s for key, _ in keys for g in groups
                                   for s in _stats(v.values(_group_getter(g, key)))]]
                for v, seeds in [*[(v, len(v.runs)) for v in variants],
                                 *[(t, None) for t in trivials]]])


def _contact_group_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    _group_table(variants, out, md, "contact",
                 (("state_acc", "State accuracy"), ("f1_mean", "Mean F1")),
                 "Contact detection per test group (test set)", "contact_groups.csv")


def _grf_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    groups = _group_names(variants) + ["overall"]
    trivials = _trivial_variants(variants, "grf")

    def getter(g):
        return _group_getter(g, "rmse")

    rows = [[_group_label(g, variants), *[_pm(v.values(getter(g))) for v in variants],
             *[_pm_same(t.values(getter(g))) for t in trivials]] for g in groups]
    md += ["## Ground reaction force estimation, RMSE in N (test set)", "",
           markdown_table(["test group", *[f"{v.label} ({len(v.runs)} runs)" for v in variants],
                           *[t.label for t in trivials]], rows), ""]
    _write_csv(out / "grf.csv", ["group", *[f"{v.label} {s}" for v in [*variants, *trivials]
                                            for s in ("mean", "std")]],
               [[g, *[s for v in [*variants, *trivials] for s in _stats(v.values(getter(g)))]]
                for g in groups])


def _force_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    """The end-effector force heads (``force``, ``wrench``): RMSE, RMSE of the magnitude and the
    direction's angle error per variant, and the trivial predictor's."""
    rows, csv_rows = [], []
    for v in [*variants, *_trivial_variants(variants, "force")]:
        stats = [v.values(lambda t, k=k: t["overall"].get(k)) for k, _ in _FORCE_KEYS]
        trivial = v.label.startswith("trivial")
        rows.append([v.label, "-" if trivial else _params(v), "-" if trivial else len(v.runs),
                     *[(_pm_same if trivial else _pm)(x) for x in stats]])
        csv_rows.append([v.label, None if trivial else _params(v),
                         None if trivial else len(v.runs), *[s for x in stats for s in _stats(x)]])
    md += ["## End-effector force estimation (test set)", "",
           markdown_table(["model", "parameters", "seeds", *[t for _, t in _FORCE_KEYS]], rows),
           ""]
    _write_csv(out / "force.csv", ["model", "parameters", "seeds",
                                   *[f"{k}_{s}" for k, _ in _FORCE_KEYS for s in ("mean", "std")]],
               csv_rows)


def _force_group_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    """The force heads' RMSE per test group (and overall) per variant and the trivial
    predictor's, like the contact table per group."""
    _group_table(variants, out, md, "force", (("rmse", None),),
                 "End-effector force estimation per test group, RMSE in N (test set)",
                 "force_groups.csv")


def _ablation_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    cand = [v for v in variants if v.config["model"]["name"] == "mihgnn"
            and v.config["data"].get("train_fraction") is None]
    if len({(v.config["model"].get("num_layers"), v.config["model"].get("hidden_channels"))
            for v in cand}) < 2:
        return
    cand.sort(key=lambda v: (v.config["model"].get("num_layers", 0),
                             v.config["model"].get("hidden_channels", 0)))
    rows = [[v.config["model"].get("num_layers"), v.config["model"].get("hidden_channels"),
             _params(v), _pm(v.values(lambda t: t["overall"].get("state_acc")), 4)] for v in cand]
    md += ["## Ablation: MI-HGNN layers x hidden size", "",
           markdown_table(["layers", "hidden size", "parameters", "test state accuracy"], rows),
           ""]
    _write_csv(out / "ablation.csv", ["layers", "hidden", "parameters", "state_acc_mean",
                                      "state_acc_std"],
               [[r[0], r[1], r[2], *_stats(v.values(lambda t: t["overall"].get("state_acc")))]
                for r, v in zip(rows, cand)])


def _fraction(v: Variant) -> float | None:
    frac = v.config["data"].get("train_fraction")
    if frac is not None:
        return float(frac)
    s = v.runs[0].summary
    windows = s.get("windows") or {}
    if windows.get("train") and "val" in windows:
        return windows["train"] / (s.get("train_windows_full", windows["train"]) + windows["val"])
    return None


def _sample_efficiency(variants: Sequence[Variant], out: Path, md: list[str], plt) -> list[Path]:
    series: dict[str, list[tuple[float, list[float]]]] = {}
    for v in variants:
        if v.config["data"].get("train_fraction") is None and not any(
                o.config["data"].get("train_fraction") is not None
                and o.config["model"]["name"] == v.config["model"]["name"] for o in variants):
            continue
        frac = _fraction(v)
        if frac is None:
            continue
        name = _model_name(v)
        series.setdefault(name, []).append((frac, v.values(lambda t: t["overall"].get("f1_mean"))))
    series = {k: sorted(pts, key=lambda p: p[0]) for k, pts in series.items() if len(pts) > 1}
    if not series:
        return []
    rows = [[name, f"{frac:.4g}", len(vals), _pm(vals)] for name, pts in series.items()
            for frac, vals in pts]
    md += ["## Sample efficiency: mean F1 against the training fraction", "",
           markdown_table(["model", "fraction of train + val", "seeds", "mean F1"], rows), ""]
    _write_csv(out / "sample_efficiency.csv", ["model", "fraction", "seeds", "f1_mean", "f1_std"],
               [[name, frac, len(vals), *_stats(vals)] for name, pts in series.items()
                for frac, vals in pts])
    _symmetry_table(variants, out, md)
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for name, pts in series.items():
        xs = [p[0] for p in pts]
        means = [_stats(p[1])[0] for p in pts]
        stds = [_stats(p[1])[1] for p in pts]
        ax.errorbar(xs, means, yerr=stds, marker="o", ms=4, capsize=3, label=name)
    ax.set_xscale("log")
    ax.set_xlabel("fraction of the training set")
    ax.set_ylabel("mean F1 (test)")
    ax.legend()
    return [save(fig, out / "sample_efficiency.png")]


def _equivariance(v: Variant) -> list[float]:
    """The equivariance error of each seed's run (``summary.json``, see
    :mod:`morphgnn.symmetry.equivariance`)."""
    from ..symmetry.equivariance import summary_of

    out = []
    for r in v.runs:
        err = r.summary.get("equivariance")
        value = summary_of(err) if isinstance(err, dict) else None
        if value is not None:
            out.append(float(value))
    return out


def _symmetry_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    """Per model and training fraction: mean F1 overall and per test group, and the
    equivariance error on the test set, when the runs were measured for it."""
    cand = [v for v in variants if _equivariance(v) and _fraction(v) is not None]
    if not cand:
        return
    cand.sort(key=lambda v: (_model_name(v), _fraction(v)))
    groups = _group_names(cand)
    group_of = {g: _group_label(g, cand) for g in groups}
    err = cand[0].runs[0].summary["equivariance"]
    rows, csv_rows = [], []
    for v in cand:
        f1 = v.values(lambda t: t["overall"].get("f1_mean"))
        per_group = [v.values(_group_getter(g, "f1_mean")) for g in groups]
        eq = _equivariance(v)
        rows.append([_model_name(v), f"{_fraction(v):.4g}", len(v.runs), _pm(f1),
                     *[_pm(x) for x in per_group], _pm(eq, 4)])
        csv_rows.append([_model_name(v), _fraction(v), len(v.runs), *_stats(f1),
                         *[s for x in per_group for s in _stats(x)], *_stats(eq)])
    what = ("fraction of (window, foot) pairs whose contact state under f(g x) and g f(x) "
            "differs" if err.get("max_flip") is not None else "mean |f(g x) - g f(x)|")
    md += [f"## Symmetry: mean F1 per test group and equivariance error ({err.get('group')})",
           "", f"Equivariance error: the {what} on the test windows, the largest over the "
           "elements g other than the identity (mean +- std over seeds).", "",
           markdown_table(["model", "fraction", "seeds", "mean F1",
                           *[f"F1 {group_of[g]}" for g in groups], "equivariance error"], rows),
           ""]
    _write_csv(out / "symmetry.csv",
               ["model", "fraction", "seeds", "f1_mean", "f1_std",
                *[f"f1_{g}_{s}" for g in groups for s in ("mean", "std")],
                "equivariance_mean", "equivariance_std"], csv_rows)


def _per_leg(variants: Sequence[Variant], out: Path, plt) -> list[Path]:
    if not variants:
        return []
    feet = list(variants[0].runs[0].test.get("feet") or [])
    if not feet:
        return []
    fig, ax = plt.subplots(figsize=(6, 3.5))
    width = 0.8 / len(variants)
    for i, v in enumerate(variants):
        stats = [_stats(v.values(lambda t, f=f: t["overall"].get(f"f1/{f}"))) for f in feet]
        xs = [j + (i - (len(variants) - 1) / 2) * width for j in range(len(feet))]
        ax.bar(xs, [s[0] or 0 for s in stats], width=width, yerr=[s[1] or 0 for s in stats],
               capsize=2, label=v.label)
    ax.set_xticks(range(len(feet)), feet)
    ax.set_ylabel("F1 (test)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7)
    return [save(fig, out / "per_leg_f1.png")]


def _wall_seconds(r: RunRecord) -> float | None:
    """The run's wall time: ``command_seconds`` (building, fitting and testing, recorded by
    ``benchmarks/results.py``), else its training time (``fit_seconds``), else the time from its
    recipe being written to its test metrics."""
    for key in ("command_seconds", "fit_seconds"):
        if r.summary.get(key) is not None:
            return float(r.summary[key])
    try:
        return (r.path / "test_metrics.json").stat().st_mtime - (r.path / "config.yaml").stat(
        ).st_mtime
    except OSError:
        return None


def _windows(v: Variant) -> str:
    w = v.runs[0].summary.get("windows") or {}
    return " / ".join(f"{w[k]:,}" if isinstance(w.get(k), int) else "-"
                      for k in ("train", "val", "test"))


def _runs_table(variants: Sequence[Variant], out: Path, md: list[str]) -> None:
    rows, csv_rows = [], []
    for v in variants:
        wall = [w for w in map(_wall_seconds, v.runs) if w is not None]
        epochs = [float(r.summary["epochs"]) for r in v.runs if r.summary.get("epochs") is not None]
        early = sum(1 for r in v.runs if r.summary.get("stopped_epoch"))
        task = v.config["head"]["name"]
        trained = any(r.summary.get("trained") for r in v.runs)
        rows.append([task, v.label, len(v.runs), _windows(v),
                     _pm(epochs, 1) if epochs else "-", f"{early} of {len(v.runs)}" if trained
                     else "-", _pm(wall, 1) if wall else "-"])
        csv_rows.append([task, v.label, len(v.runs), *_stats(epochs), early, *_stats(wall)])
    md += ["## Runs", "", "Wall time per run: the whole run (building, fitting, testing) where "
           "benchmarks/results.py timed it, else the training with validation (trained "
           "models) or the test (the others).", "",
           markdown_table(["task", "model", "runs", "train / val / test windows", "epochs",
                           "stopped early", "wall time per run (s)"], rows), ""]
    _write_csv(out / "runs.csv", ["task", "model", "runs", "epochs_mean", "epochs_std",
                                  "stopped_early", "wall_s_mean", "wall_s_std"], csv_rows)


def report(runs: str | os.PathLike[str], out: str | os.PathLike[str] | None = None,
           echo=print) -> dict[str, Path]:
    """Aggregate every run under ``runs`` into ``out`` (default ``runs/report``)."""
    records = collect_runs(runs)
    if not records:
        raise MorphGNNError(f"{runs}: no finished runs (folders with config.yaml and "
                            "test_metrics.json); train and test some first")
    out = Path(out) if out is not None else Path(runs) / "report"
    out.mkdir(parents=True, exist_ok=True)
    plt = pyplot()
    variants = _variants(records)
    md = [f"# Report of {len(records)} runs under {Path(runs).resolve()}", ""]
    made: list[Path] = []
    contact = [v for v in variants if v.config["head"]["name"] == "contact"]
    grf = [v for v in variants if v.config["head"]["name"] == "grf"]
    full_contact = [v for v in contact if v.config["data"].get("train_fraction") is None]
    if full_contact:
        _contact_table(full_contact, out, md)
        _contact_group_table(full_contact, out, md)
        _ablation_table(contact, out, md)
        made += _per_leg(full_contact, out, plt)
    made += _sample_efficiency(contact, out, md, plt)
    ee_contact = [v for v in variants if v.config["head"]["name"] == "ee_contact"]
    if ee_contact:
        _contact_table(ee_contact, out, md, "ee_contact", "End-effector contact detection")
    force = [v for v in variants if v.config["head"]["name"] in ("force", "wrench")]
    if force:
        _force_table(force, out, md)
        _force_group_table(force, out, md)
    if grf:
        _grf_table(grf, out, md)
        sources = [(v.label, r.path / "predictions" / "test.npz") for v in grf for r in v.runs[:1]
                   if (r.path / "predictions" / "test.npz").is_file()]
        if sources:
            trace = grf_trace(plt, sources, out / "grf_trace.png", recording="Uniform")
            if trace is not None:
                made.append(trace)
    _runs_table(variants, out, md)
    sizes = list({(v.config["head"]["name"], v.label): [v.config["head"]["name"], v.label,
                                                        _params(v)] for v in variants}.values())
    md += ["## Model sizes", "", markdown_table(["task", "model", "parameters"], sizes), ""]
    _write_csv(out / "model_sizes.csv", ["task", "model", "parameters"], sizes)
    if made:
        md += ["## Figures", ""] + [f"![{p.stem}]({p.name})" for p in made] + [""]
    (out / "report.md").write_text("\n".join(md))
    echo("\n".join(md))
    echo(f"report written to {out}")
    files = {p.stem: p for p in made}
    files["report"] = out / "report.md"
    return files

"""Suites: folders of simulated recordings with a manifest, generated in a process pool.

A suite is a table of recordings (name, parameters, role, test groups). ``generate_suite``
simulates every row (in parallel, one line of progress per finished recording), saves the
recordings as project ``.npz`` files and writes ``manifest.yaml`` (read by
:func:`morphgnn.data.folder.folder_dataset`) and ``suite.json`` (the suite's parameters, their
hash and the measured physics checks). ``ensure_suite`` reuses a folder whose ``suite.json``
hash matches.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

from ..errors import DataError
from ..registry import closest

__all__ = [
    "SuiteRow",
    "Suite",
    "SUITES",
    "get_suite",
    "generate_suite",
    "ensure_suite",
    "SUITE_VERSION",
]

#: Bumped whenever the simulator changes what it records; part of the parameter hash.
SUITE_VERSION = 1


@dataclass(frozen=True)
class SuiteRow:
    """One recording of a suite.

    Args:
        name (str): recording name (also the file stem).
        role (str): ``train`` (split 85 / 15 in time into train / val) or ``test``.
        params (dict): keyword arguments of :func:`morphgnn.sim.simulate` (without
            ``seconds``, ``robot`` and ``rate``).
        groups (tuple[str, ...], optional): test groups (default: ``()``).
        seconds (float, optional): this row's duration at the suite's default length, s
            (default: ``None``: the suite's).
    """

    name: str
    role: str
    params: dict
    groups: tuple[str, ...] = ()
    seconds: float | None = None


@dataclass(frozen=True)
class Suite:
    """A named table of recordings of one robot, with the dataset fields of its manifest."""

    name: str
    robot: str
    rows: tuple[SuiteRow, ...]
    seconds: float
    sensor_map: str
    normalize: str
    imu_frame: str
    description: str
    rate: float | None = None
    val_fraction: float = 0.15
    extra: dict = field(default_factory=dict)


def _a1_rows() -> tuple[SuiteRow, ...]:
    # the A1 GRF dataset's design (Alpha..Uniform): speed, terrain, friction, role, groups
    table = (
        ("Alpha", 0.5, "flat", 0.5, "test", ("unseen_friction",)),
        ("Bravo", 0.5, "flat", 0.75, "train", ()),
        ("Charlie", 0.5, "flat", 1.0, "train", ()),
        ("Delta", 0.5, "slope:20", 0.5, "test", ("unseen_friction",)),
        ("Echo", 0.5, "slope:20", 0.75, "train", ()),
        ("Foxtrot", 0.5, "slope:20", 1.0, "train", ()),
        ("Golf", 0.5, "rough", 0.75, "test", ("unseen_terrain",)),
        ("Hotel", 0.5, "rough", 1.0, "test", ("unseen_terrain",)),
        ("India", 0.75, "flat", 0.5, "test", ("unseen_friction",)),
        ("Juliett", 0.75, "flat", 0.75, "train", ()),
        ("Kilo", 0.75, "flat", 1.0, "train", ()),
        ("Lima", 0.75, "slope:20", 0.5, "test", ("unseen_friction",)),
        ("Mike", 0.75, "slope:20", 0.75, "train", ()),
        ("November", 0.75, "slope:20", 1.0, "train", ()),
        ("Oscar", 0.75, "rough", 0.75, "test", ("unseen_terrain",)),
        ("Papa", 0.75, "rough", 1.0, "test", ("unseen_terrain",)),
        ("Quebec", 1.0, "flat", 0.75, "test", ("unseen_speed",)),
        ("Romeo", 1.0, "flat", 1.0, "test", ("unseen_speed",)),
        ("Sierra", 1.0, "slope:20", 0.75, "test", ("unseen_speed",)),
        ("Tango", 1.0, "slope:20", 1.0, "test", ("unseen_speed",)),
        ("Uniform", 1.0, "rough", 0.5, "test", ("unseen_all",)),
    )
    return tuple(
        SuiteRow(
            name,
            role,
            dict(speed=v, terrain=t, friction=mu, gait="trot", path="mixed", seed=i),
            groups,
        )
        for i, (name, v, t, mu, role, groups) in enumerate(table)
    )


def _mc(name, role, gait, terrain, speed, friction=1.0, path="figure8", seed=0, groups=()):
    return SuiteRow(
        name,
        role,
        dict(gait=gait, terrain=terrain, speed=speed, friction=friction, path=path, seed=seed),
        tuple(groups),
    )


def _mc_rows() -> tuple[SuiteRow, ...]:
    return (
        _mc("trot_flat", "train", "trot", "flat", 0.75, seed=1),
        _mc("trot_slow_flat", "train", "trot", "flat", 0.4, seed=2),
        _mc("trot_left_circle", "train", "trot", "flat", 0.6, path="circle_left", seed=3),
        _mc("trot_rough", "train", "trot", "rough:0.04", 0.5, 0.8, seed=4),
        _mc("trot_slippery", "train", "trot", "flat", 0.5, 0.4, seed=5),
        _mc("trot_slope", "train", "trot", "slope:10", 0.6, seed=6),
        _mc("walk_flat", "train", "walk", "flat", 0.4, seed=7),
        _mc("walk_rough", "train", "walk", "rough:0.04", 0.3, 0.8, seed=8),
        _mc("bound_flat", "train", "bound", "flat", 0.6, seed=9),
        _mc("pace_flat", "train", "pace", "flat", 0.5, seed=10),
        _mc("pronk_flat", "test", "pronk", "flat", 0.4, groups=("unseen_gait",), seed=11),
        _mc("gallop_flat", "test", "gallop", "flat", 0.8, groups=("unseen_gait",), seed=12),
        _mc(
            "trot_right_circle",
            "test",
            "trot",
            "flat",
            0.6,
            path="circle_right",
            groups=("unseen_path",),
            seed=13,
        ),
        _mc(
            "trot_rough_high",
            "test",
            "trot",
            "rough:0.07",
            0.5,
            groups=("unseen_terrain",),
            seed=14,
        ),
        _mc("walk_slope", "test", "walk", "slope:15", 0.4, groups=("unseen_terrain",), seed=15),
    )


def _mc_small_rows() -> tuple[SuiteRow, ...]:
    return (
        _mc("trot_flat", "train", "trot", "flat", 0.75, seed=1),
        _mc("walk_flat", "train", "walk", "flat", 0.4, seed=7),
        _mc("trot_rough", "train", "trot", "rough:0.04", 0.5, 0.8, seed=4),
        _mc("pronk_flat", "test", "pronk", "flat", 0.4, groups=("unseen_gait",), seed=11),
        _mc(
            "trot_right_circle",
            "test",
            "trot",
            "flat",
            0.6,
            path="circle_right",
            groups=("unseen_path",),
            seed=13,
        ),
    )


def _a1_small_rows() -> tuple[SuiteRow, ...]:
    pick = {"Charlie", "Echo", "Juliett", "Alpha", "Romeo", "Uniform"}
    rows = []
    for row in _a1_rows():
        if row.name in pick:
            rows.append(replace(row, params={**row.params, "path": "figure8"}))
    return tuple(rows)


def _g1_rows() -> tuple[SuiteRow, ...]:
    def r(name, role, speed, terrain="flat", groups=(), seed=0):
        return SuiteRow(
            name,
            role,
            dict(
                gait="biped_step",
                terrain=terrain,
                speed=speed,
                friction=1.0,
                path="straight",
                seed=seed,
            ),
            groups,
        )

    return (
        r("step_in_place", "train", 0.0, seed=1),
        r("walk_slow", "train", 0.04, seed=2),
        r("walk", "test", 0.06, groups=("unseen_speed",), seed=3),
    )


SUITES: dict[str, Suite] = {
    s.name: s
    for s in (
        Suite(
            "a1-grf",
            "a1",
            _a1_rows(),
            55.0,
            "standard_grf",
            "none",
            "world",
            "Simulated A1 GRF estimation (MuJoCo): the design of the paper's Quad-SDK dataset, "
            "8 train/val recordings (friction 0.75 / 1.0 x flat / 20 degree slope x 0.5 / "
            "0.75 m/s) and 13 test recordings with unseen friction 0.5, speed 1.0 m/s and "
            "rough terrain; trot following the dataset's ~55 s plan.",
            rate=500.0,
        ),
        Suite(
            "a1-grf-small",
            "a1",
            _a1_small_rows(),
            15.0,
            "standard_grf",
            "none",
            "world",
            "A small a1-grf: 3 train/val and 3 test recordings of 15 s (figure-8 paths).",
            rate=500.0,
        ),
        Suite(
            "mini-cheetah-contact",
            "mini_cheetah",
            _mc_rows(),
            60.0,
            "standard_contact",
            "window",
            "body",
            "Simulated Mini-Cheetah contact detection (MuJoCo, 1000 Hz): 10 train/val "
            "recordings of trot, walk, bound and pace on flat, rough, slippery and sloped "
            "ground; 5 test recordings of unseen gaits (pronk, gallop), an unseen path "
            "(right circle) and unseen terrains.",
            rate=1000.0,
        ),
        Suite(
            "mini-cheetah-contact-small",
            "mini_cheetah",
            _mc_small_rows(),
            15.0,
            "standard_contact",
            "window",
            "body",
            "A quick Mini-Cheetah contact suite: 3 train/val and 2 test recordings of 15 s at "
            "1000 Hz (generation about a minute on 2 cores).",
            rate=1000.0,
        ),
        Suite(
            "g1-stepping",
            "g1",
            _g1_rows(),
            60.0,
            "standard_contact",
            "window",
            "body",
            "Simulated Unitree G1 humanoid stepping in place and walking slowly (contact per "
            "foot; hands are end-effectors without contact).",
            rate=500.0,
        ),
    )
}


def get_suite(name: str | Suite) -> Suite:
    """The suite called ``name``.

    Raises:
        DataError: unknown name.
    """
    if isinstance(name, Suite):
        return name
    if name not in SUITES:
        raise DataError(
            f"suite '{name}' is not known{closest(name, tuple(SUITES))}; suites: "
            f"{', '.join(SUITES)}"
        )
    return SUITES[name]


def _plan_for(suite: Suite, seconds: float | None) -> list[dict[str, Any]]:
    total = suite.seconds if seconds is None else float(seconds)
    jobs = []
    for row in suite.rows:
        length = row.seconds if row.seconds is not None and seconds is None else total
        jobs.append(
            dict(robot=suite.robot, name=row.name, seconds=length, rate=suite.rate, **row.params)
        )
    return jobs


def parameters_hash(suite: Suite, seconds: float | None = None) -> str:
    """A hash of everything that determines the suite's files."""
    doc = {
        "version": SUITE_VERSION,
        "suite": suite.name,
        "jobs": _plan_for(suite, seconds),
        "val_fraction": suite.val_fraction,
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:16]


def _run_job(job: dict[str, Any], out_dir: str, fmt: str) -> dict[str, Any]:
    import warnings

    from .engine import SimulationFall, simulate
    from .recorder import save_mini_cheetah_mat

    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SimulationFall)
        rec = simulate(**job)
    path = rec.save(Path(out_dir) / f"{job['name']}.npz")
    if fmt == "mat":
        save_mini_cheetah_mat(rec, Path(out_dir) / f"{job['name']}.mat")
    meta = rec.meta
    return {
        "name": job["name"],
        "file": path.name,
        "wall": time.perf_counter() - start,
        "steps": rec.num_steps,
        "seconds": rec.duration,
        "falls": len(meta["falls"]),
        "grf_z_over_weight": meta["grf_z_over_weight"],
        "forward_speed": meta["forward_speed"],
        "realtime_factor": meta["realtime_factor"],
    }


def _refuse_other_suite(out: Path, name: str) -> None:
    """Never write one suite over another one's manifest in the same folder."""
    info_path = out / "suite.json"
    if not info_path.is_file():
        return
    try:
        found = json.loads(info_path.read_text(encoding="utf-8")).get("suite")
    except ValueError:
        return
    if found and found != name:
        raise DataError(
            f"{out}: the folder already holds suite '{found}'; give suite '{name}' its own "
            f"folder (e.g. {out.parent / name})"
        )


def generate_suite(
    name: str | Suite,
    out: str | os.PathLike[str],
    seconds: float | None = None,
    workers: int = 2,
    fmt: str = "npz",
    log: Callable[[str], None] | None = print,
) -> Path:
    """Simulate every recording of suite ``name`` into the folder ``out`` (created).

    Args:
        name (str | Suite): a name of :data:`SUITES`.
        out (path): the suite folder.
        seconds (float, optional): length of every recording (default: the suite's).
        workers (int, optional): processes (default: ``2``).
        fmt (str, optional): ``npz``, or ``mat`` to also write the Mini-Cheetah ``.mat``
            layout next to each ``.npz`` (default: ``"npz"``).
        log (callable, optional): receives one line per finished recording (default:
            :func:`print`; ``None``: silent).

    Returns:
        Path: the suite folder.

    Raises:
        DataError: unknown suite, bad arguments, or a simulation failed.
    """
    suite = get_suite(name)
    if workers < 1:
        raise DataError(f"workers must be at least 1, not {workers}")
    if seconds is not None and not 1.0 <= float(seconds) <= 3600.0:
        raise DataError(f"seconds {seconds} is outside 1..3600")
    if fmt not in ("npz", "mat"):
        raise DataError(f"format '{fmt}' is not npz or mat")
    out = Path(out)
    _refuse_other_suite(out, suite.name)
    out.mkdir(parents=True, exist_ok=True)
    jobs = _plan_for(suite, seconds)
    say = log or (lambda line: None)
    say(
        f"suite {suite.name}: {len(jobs)} recordings of {suite.robot} into {out} "
        f"({workers} worker{'s' if workers > 1 else ''})"
    )
    results = _run_all(jobs, str(out), fmt, workers, say)
    _write_manifest(suite, out, results, seconds)
    return out


def _run_all(jobs, out_dir, fmt, workers, say) -> dict[str, dict[str, Any]]:
    t0 = time.perf_counter()
    results: dict[str, dict[str, Any]] = {}

    def report(res: dict[str, Any]) -> None:
        results[res["name"]] = res
        say(
            f"[{len(results)}/{len(jobs)}] {res['name']}: {res['seconds']:.1f} s simulated in "
            f"{res['wall']:.1f} s (elapsed {time.perf_counter() - t0:.0f} s); falls "
            f"{res['falls']}, mean vertical GRF / weight {res['grf_z_over_weight']:.3f}"
        )

    if workers == 1 or len(jobs) == 1:
        for job in jobs:
            report(_run_job(job, out_dir, fmt))
        return results
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    saved = {
        k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    }
    os.environ.update({k: "1" for k in saved})
    try:
        with ProcessPoolExecutor(
            min(workers, len(jobs)), mp_context=mp.get_context("spawn")
        ) as pool:
            futures = {pool.submit(_run_job, job, out_dir, fmt): job["name"] for job in jobs}
            for fut in as_completed(futures):
                try:
                    report(fut.result())
                except Exception as exc:  # a worker's error, re-raised in the project family
                    for other in futures:
                        other.cancel()
                    raise DataError(
                        f"suite recording '{futures[fut]}' failed: {type(exc).__name__}: {exc}"
                    ) from exc
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return results


def _write_manifest(
    suite: Suite, out: Path, results: dict[str, dict[str, Any]], seconds: float | None
) -> None:
    from ..data.folder import write_manifest

    rows = []
    for row in suite.rows:
        entry: dict[str, Any] = {
            "file": results[row.name]["file"],
            "name": row.name,
            "role": row.role,
        }
        if row.groups:
            entry["groups"] = list(row.groups)
        entry["meta"] = {**row.params, "robot": suite.robot}
        rows.append(entry)
    digest = parameters_hash(suite, seconds)
    write_manifest(
        out,
        rows,
        name=suite.name,
        robot=suite.robot,
        sensor_map=suite.sensor_map,
        history=150,
        normalize=suite.normalize,
        imu_frame=suite.imu_frame,
        val_fraction=suite.val_fraction,
        description=f"{suite.description} (morphgnn.sim suite, parameters {digest})",
    )
    info = {
        "suite": suite.name,
        "params_hash": digest,
        "version": SUITE_VERSION,
        "seconds": seconds if seconds is not None else suite.seconds,
        "python": sys.version.split()[0],
        "recordings": [results[r.name] for r in suite.rows],
    }
    (out / "suite.json").write_text(json.dumps(info, indent=2), encoding="utf-8")


def ensure_suite(
    name: str | Suite,
    root: str | os.PathLike[str],
    seconds: float | None = None,
    workers: int = 2,
    log: Callable[[str], None] | None = print,
) -> Path:
    """The folder ``root/<name>`` holding suite ``name``, generated unless a previous run with
    the same parameters (hash in ``suite.json``) left it complete.

    Returns:
        Path: the suite folder (pass it to ``morphgnn.data.folder.folder_dataset``).
    """
    suite = get_suite(name)
    folder = Path(root) / suite.name
    digest = parameters_hash(suite, seconds)
    info_path = folder / "suite.json"
    if info_path.is_file() and (folder / "manifest.yaml").is_file():
        try:
            info = json.loads(info_path.read_text(encoding="utf-8"))
        except ValueError:
            info = {}
        files = [r.get("file") for r in info.get("recordings", [])]
        if (
            info.get("params_hash") == digest
            and files
            and all((folder / f).is_file() for f in files)
        ):
            if log:
                log(f"suite {suite.name}: reusing {folder} (parameters {digest})")
            return folder
    return generate_suite(suite, folder, seconds=seconds, workers=workers, log=log)


def describe() -> list[dict[str, Any]]:
    """One row per suite: name, robot, recordings, default seconds (for listings)."""
    return [
        {
            "name": s.name,
            "robot": s.robot,
            "recordings": len(s.rows),
            "seconds": s.seconds,
            "rows": [asdict(r) for r in s.rows],
        }
        for s in SUITES.values()
    ]

"""``benchmarks/results.py``: the estimate of every benchmark, and the quick mode end to end
(tiny suites, short training, the document written through ``morphgnn report``, resumable)."""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

import pytest

from tests._benchmarks import import_benchmark

needs_sim = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None or importlib.util.find_spec("pinocchio") is None,
    reason="needs mujoco and pinocchio")


@dataclass(frozen=True)
class Point:
    """A sweep point as ``_run_timed`` reads it: its name and overrides."""
    name: str
    overrides: tuple[str, ...]


@dataclass(frozen=True)
class Sweep:
    points: tuple[Point, ...]


@pytest.fixture(scope="module")
def results():
    return import_benchmark("results")


@needs_sim
def test_the_estimate_covers_every_benchmark_and_stays_within_the_budget(results, tmp_path,
                                                                          capsys):
    from morphgnn.registry import ROBOTS

    only = [b.name for b in results.BENCHMARKS if b.robot in ROBOTS.names()]
    nothing = ["--records", str(tmp_path / "records")]  # not the page's records: from nothing
    assert results.main(["--estimate", "--data", str(tmp_path / "data"), "--work",
                         str(tmp_path / "work"), *nothing, "--only", *only]) == 0
    out = capsys.readouterr().out
    for name in only:
        assert f"| {name} |" in out
    hours = float(out.split("estimated time left: ")[1].split(" h")[0])
    if len(only) == len(results.BENCHMARKS):
        assert 2.0 < hours < 8.0  # the full command on the development machine
    assert not (tmp_path / "data").exists()  # an estimate simulates nothing
    assert results.main(["--estimate", "--quick", "--data", str(tmp_path / "data"), "--work",
                         str(tmp_path / "work"), *nothing, "--only", *only]) == 0
    quick = float(capsys.readouterr().out.split("estimated time left: ")[1].split(" h")[0])
    assert quick < 0.25


def test_a_missing_robot_is_named_with_its_install_command(results, monkeypatch):
    from morphgnn.registry import ROBOTS

    names = [n for n in ROBOTS.names() if n != "hexapod"]
    monkeypatch.setattr(type(ROBOTS), "names", lambda self: names)
    with pytest.raises(SystemExit, match="robot 'hexapod' is not installed .pip install "
                                         "./plugins/example-robot-plugin"):
        results.main(["--estimate", "--only", "hexapod_contact"])


@needs_sim
@pytest.mark.slow
def test_quick_mode_writes_the_document_and_resumes(results, tmp_path, capsys):
    args = ["--quick", "--only", "panda_contact", "a1_grf", "--data", str(tmp_path / "data"),
            "--work", str(tmp_path / "work"), "--out", str(tmp_path / "docs" / "results")]
    from morphgnn.registry import ROBOTS

    if "panda" not in ROBOTS.names():
        pytest.skip("needs the robot catalogue plugin (panda)")
    assert results.main(args) == 0
    doc = (tmp_path / "docs" / "results.md").read_text()
    assert "QUICK RUN" in doc and results.COMMAND in doc
    assert "## Contact and contact force: simulated Franka Panda arm " \
           "(`panda-contact-bench-tiny`)" in doc
    for row in ("| mihgnn | ", "| last_step_linear | ", "| majority | "):
        assert row in doc
    assert "fbd (base_state=estimated)" in doc and "fbd (base_state=oracle)" in doc
    assert "Unseen Force (press_hard)" in doc  # a group of one recording, named once
    assert "### Runs" in doc and "wall time per run (s)" in doc
    assert "### Heuristics against the networks" in doc and "clearly beaten" in doc
    assert "### Heuristics against the networks: contact force" in doc  # the arm's force heads
    assert (tmp_path / "docs" / "results" / "a1_grf" / "grf.csv").is_file()
    capsys.readouterr()
    assert results.main(args + ["--estimate"]) == 0  # everything done: nothing left
    out = capsys.readouterr().out
    assert "| panda_contact | panda-contact-bench-tiny | 0.0 | 0 of 10 |" in out

    # The records beside the tables carry the page to a machine whose runs folder is empty.
    import json
    import re
    import shutil

    records = tmp_path / "docs" / "results" / "runs"
    tested = sorted(p.relative_to(tmp_path / "work" / "quick" / "runs") for p in
                    (tmp_path / "work" / "quick" / "runs").rglob("test_metrics.json"))
    assert tested and tested == sorted(p.relative_to(records)
                                       for p in records.rglob("test_metrics.json"))
    table = doc.split("### Runs")[1]
    shutil.rmtree(tmp_path / "work")
    assert results.main(args + ["--estimate"]) == 0
    assert "| panda_contact | panda-contact-bench-tiny | 0.0 | 0 of 10 |" in capsys.readouterr().out
    assert results.main(args) == 0
    assert "recorded, skipped" in capsys.readouterr().out
    assert not list((tmp_path / "work").rglob("test_metrics.json"))  # nothing was rerun
    again = (tmp_path / "docs" / "results.md").read_text()
    assert again.split("### Runs")[1].split("\n\n")[1] == table.split("\n\n")[1]
    # Records made on other data are refused, with the file that differs.
    suite = records / "suites" / "panda-contact-bench-tiny.json"
    saved = json.loads(suite.read_text())
    first = sorted(saved["files"])[0]
    saved["files"][first] = "0" * 64
    suite.write_text(json.dumps(saved))
    with pytest.raises(SystemExit, match=rf"other data .* first {re.escape(first)}\); remove"):
        results.main(args)


@needs_sim
@pytest.mark.slow
def test_quick_symmetry_benchmark_measures_the_equivariance(results, tmp_path):
    """MS-HGNN's runs are equivariant to rounding; the report's symmetry table shows every
    model at the smallest fraction and on the whole train split."""
    import json

    args = ["--quick", "--only", "mini_cheetah_symmetry", "--data", str(tmp_path / "data"),
            "--work", str(tmp_path / "work"), "--out", str(tmp_path / "docs" / "results"),
            "--seeds", "1"]
    assert results.main(args) == 0
    doc = (tmp_path / "docs" / "results.md").read_text()
    assert "## Symmetry: mean F1 per test group and equivariance error (C2)" in doc
    table = doc.split("### Symmetry: ")[1].split("\n#")[0]
    for model in ("mihgnn", "mihgnn-aug", "mshgnn"):
        rows = [r for r in table.splitlines() if r.startswith(f"| {model} | ")]
        assert len(rows) == 2 and rows[0].startswith(f"| {model} | 0.025 | 1 |"), rows
        assert 0.8 < float(rows[1].split(" | ")[1]) < 0.9  # the whole train split
    errors = {}
    for path in (tmp_path / "work" / "quick" / "runs").rglob("summary.json"):
        summary = json.loads(path.read_text())
        if "equivariance" in summary:
            errors.setdefault(path.parts[-3].split("_")[0], []).append(
                summary["equivariance"]["max_flip"])
    assert sorted(errors) == ["mihgnn", "mshgnn"] and len(errors["mihgnn"]) == 4
    assert max(errors["mshgnn"]) == 0.0


def _run_shards(results, points, n, **options) -> dict[int, list[str]]:
    """Every shard k of n of a sweep of ``points`` through ``_run_timed`` with a stand-in for the
    sweep runner: the names of the points each shard ran, in its order."""
    ran: dict[int, list[str]] = {}
    for shard in range(n):
        def fake_sweep(sweep, echo, shard=shard):
            ran.setdefault(shard, []).append(sweep.points[0].name)
            return [{"run": None}]

        results._run_timed(Sweep(points), lambda line: None, fake_sweep, shard=(shard, n),
                           **options)
    return ran


def test_shards_split_the_runs_and_recorded_runs_are_skipped(results):
    """``--shard K/N``: N processes run disjoint points that together are the whole sweep, in
    the seed-major order; points with a record are not run again."""
    points = tuple(Point(f"{m}__seed={s}", (f"seed={s}",)) for m in ("mihgnn", "cnn", "rule")
                   for s in range(3))
    ran = _run_shards(results, points, 3, skip=frozenset({"cnn__seed=2"}))
    order = [p.name for p in results.seed_major(points) if p.name != "cnn__seed=2"]
    assert sorted(n for names in ran.values() for n in names) == sorted(order)
    assert all(not set(ran[a]) & set(ran[b]) for a in ran for b in ran if a < b)
    assert ran[0] == [order[0], order[3], order[6]] and ran[0][0] == "mihgnn__seed=0"


def test_shards_are_balanced_by_estimated_time(results):
    """Runs of very different cost (the networks against the linear fits of one sweep) are
    split so that the parts take about the same time, whatever the sweep's order; equal costs
    give the round robin."""
    # seed-major order of a sweep like the arm benchmark's: network, linear, network, linear...
    cost = [300.0, 10.0, 300.0, 10.0] * 5
    parts = results.shard_parts(cost, 2)
    load = [sum(c for c, k in zip(cost, parts) if k == part) for part in (0, 1)]
    assert max(load) - min(load) <= 300.0  # within one run: the modulo split gave 3000 vs 100
    assert sorted(set(parts)) == [0, 1] and {parts[0], parts[2]} == {0, 1}
    assert results.shard_parts([1.0] * 7, 3) == [0, 1, 2, 0, 1, 2, 0]
    assert results.shard_parts([5.0, 1.0, 1.0, 1.0, 1.0, 1.0], 2) == [0, 1, 1, 1, 1, 1]
    points = tuple(Point(name, ()) for name in ("net__seed=0", "lin__seed=0", "net__seed=1",
                                                "lin__seed=1"))
    ran = _run_shards(results, points, 2, cost={"net__seed=0": 300.0, "net__seed=1": 300.0,
                                                "lin__seed=0": 10.0, "lin__seed=1": 10.0})
    assert sorted(ran[0] + ran[1]) == sorted(p.name for p in points)
    assert all(any(n.startswith("net") for n in names) for names in ran.values())


def test_the_heuristics_are_compared_with_the_networks_per_group(results, tmp_path):
    """The page says, per group, whether the best network beats the best one-sample heuristic
    by more than the seeds' spread (higher accuracy, lower RMSE), and names the groups where
    it does not."""
    (tmp_path / "contact_groups.csv").write_text(
        "model,seeds,state_acc_gait_mean,state_acc_gait_std,state_acc_overall_mean,"
        "state_acc_overall_std\n"
        "mihgnn,5,0.80,0.02,0.70,0.01\n"
        "cnn,5,0.60,0.05,0.65,0.01\n"
        "last_step_linear,5,0.79,0.01,0.60,0.01\n"
        "foot_velocity_rule,1,0.50,0.0,0.50,0.0\n"
        "ecnn,1,0.70,0.0,0.71,0.0\n"
        "majority,1,0.90,0.0,0.90,0.0\n")
    (tmp_path / "grf.csv").write_text(
        "group,mihgnn mean,mihgnn std,last_step_linear mean,last_step_linear std,"
        "fbd (base_state=oracle) mean,fbd (base_state=oracle) std\n"
        "unseen_speed,8.0,0.5,12.0,0.5,3.0,0.0\n")
    text = "\n".join(results.verdict_lines(tmp_path))
    assert "In gait a one-sample heuristic comes within the seeds' spread" in text
    assert "The constant predictor (the training set's majority label or mean value) comes " \
           "within the spread of the best network or beats it in gait (majority 0.900), " \
           "overall (majority 0.900)." in text
    assert "| gait | mihgnn 0.800 +- 0.020 | last_step_linear 0.790 +- 0.010 | +0.010 | " \
           "**no** |" in text  # the majority predictor is no heuristic of the history
    assert "| overall | ecnn 0.710 +- 0.000 | last_step_linear 0.600 +- 0.010 | +0.110 | " \
           "yes (1 seed) |" in text  # one seed: its spread is unknown, and said so
    assert "beats the best one-sample heuristic in every group by more than the seeds' " \
           "spread (RMSE, N, lower is better)" in text  # the FBD is neither
    assert "| unseen_speed | mihgnn 8.000 +- 0.500 | last_step_linear 12.000 +- 0.500 | " \
           "+4.000 | yes |" in text
    (tmp_path / "force_groups.csv").write_text(  # the arm's force heads, per test group
        "model,seeds,rmse_unseen_scene_mean,rmse_unseen_scene_std,rmse_overall_mean,"
        "rmse_overall_std\n"
        "mihgnn,5,4.0,0.1,6.4,0.04\n"
        "last_step_linear,5,4.1,0.05,6.9,0.01\n"
        "trivial (mean per end effector),,4.5,0.0,6.8,0.0\n")
    force = "\n".join(results.verdict_lines(tmp_path)).split("contact force")[1]
    assert "In unseen_scene a one-sample heuristic comes within the seeds' spread" in force
    assert "| unseen_scene | mihgnn 4.000 +- 0.100 | last_step_linear 4.100 +- 0.050 | " \
           "+0.100 | **no** |" in force
    assert "| overall | mihgnn 6.400 +- 0.040 | last_step_linear 6.900 +- 0.010 | +0.500 | " \
           "yes |" in force


def test_an_interrupted_run_keeps_its_time_so_far(results, monkeypatch):
    """Ctrl-C during a run adds the time it ran to its ``command_seconds`` before the results
    run stops, so a resumed run's wall time is the whole of it."""
    added = []
    monkeypatch.setattr(results, "_add_seconds", lambda point, s: added.append((point.name, s)))

    def interrupted(sweep, echo):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        results._run_timed(Sweep((Point("mihgnn__seed=0", ("seed=0",)),)), lambda line: None,
                           interrupted)
    assert len(added) == 1 and added[0][0] == "mihgnn__seed=0" and added[0][1] >= 0

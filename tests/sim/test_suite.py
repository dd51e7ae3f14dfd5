"""Suites (generation, manifest, reuse) and the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from morphgnn.cli.main import main  # noqa: E402
from morphgnn.data.folder import read_manifest  # noqa: E402
from morphgnn.errors import DataError  # noqa: E402
from morphgnn.sim.suite import SUITES, Suite, SuiteRow, ensure_suite, get_suite  # noqa: E402

TINY = Suite(
    "tiny",
    "a1",
    (
        SuiteRow("flat", "train", dict(speed=0.5, terrain="flat", friction=1.0, seed=0)),
        SuiteRow(
            "rough",
            "test",
            dict(speed=0.5, terrain="rough", friction=0.5, seed=1),
            groups=("unseen_terrain",),
        ),
    ),
    seconds=1.0,
    sensor_map="standard_grf",
    normalize="none",
    imu_frame="world",
    description="two short recordings",
    rate=100.0,
)


def test_the_a1_suite_follows_the_dataset_design():
    suite = get_suite("a1-grf")
    rows = {r.name: r for r in suite.rows}
    assert len(rows) == 21 and sum(r.role == "train" for r in rows.values()) == 8
    assert rows["Uniform"].params == dict(
        speed=1.0, terrain="rough", friction=0.5, gait="trot", path="mixed", seed=20
    )
    assert rows["Uniform"].groups == ("unseen_all",)
    train = {
        (r.params["friction"], r.params["terrain"], r.params["speed"])
        for r in rows.values()
        if r.role == "train"
    }
    assert train == {
        (mu, t, v) for mu in (0.75, 1.0) for t in ("flat", "slope:20") for v in (0.5, 0.75)
    }
    assert "mini-cheetah-contact-small" in SUITES
    with pytest.raises(DataError, match="closest: a1-grf"):
        get_suite("a1-grff")


def test_ensure_suite_writes_a_readable_manifest_and_reuses_it(tmp_path):
    lines: list[str] = []
    folder = ensure_suite(TINY, tmp_path, workers=1, log=lines.append)
    assert folder == tmp_path / "tiny"
    spec = read_manifest(folder)
    assert [r.role for r in spec.recordings] == ["train", "test"]
    assert spec.recordings[0].val_fraction == pytest.approx(0.15)
    assert spec.recordings[1].groups == ("unseen_terrain",)
    assert spec.imu_frame == "world" and spec.robot == "a1"
    info = json.loads((folder / "suite.json").read_text())
    assert [r["falls"] for r in info["recordings"]] == [0, 0]
    assert any("[2/2]" in line for line in lines)
    stamp = (folder / "flat.npz").stat().st_mtime_ns
    ensure_suite(TINY, tmp_path, workers=1, log=lines.append)
    assert "reusing" in lines[-1] and (folder / "flat.npz").stat().st_mtime_ns == stamp
    ensure_suite(TINY, tmp_path, seconds=1.2, workers=1, log=lines.append)  # new parameters
    assert (folder / "flat.npz").stat().st_mtime_ns != stamp


def test_cli_simulate_and_its_errors(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        main(
            [
                "simulate",
                "a1",
                "--out",
                str(out),
                "--seconds",
                "0.5",
                "--rate",
                "100",
                "--name",
                "short",
            ]
        )
        == 0
    )
    assert (out / "short.npz").is_file()
    assert "mean vertical GRF / weight" in capsys.readouterr().out
    assert main(["simulate", "a1", "--out", str(out), "--terrain", "ice"]) == 2
    assert "terrain 'ice'" in capsys.readouterr().err
    assert main(["simulate", "a1", "--out", str(out), "--gait", "canter"]) == 2
    assert main(["simulate-suite", "a2-grf", "--out", str(out)]) == 2
    assert "closest: a1-grf" in capsys.readouterr().err


def test_cli_rejects_bad_numbers(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "a1", "--out", str(tmp_path), "--speed", "fast"])
    assert main(["simulate", "a1", "--out", str(tmp_path), "--seconds", "-1"]) == 2
    assert "seconds" in capsys.readouterr().err
    assert not any(Path(tmp_path).iterdir())


def test_a_suite_never_overwrites_another_suites_folder(tmp_path):
    import json

    from morphgnn.errors import DataError
    from morphgnn.sim.suite import generate_suite

    (tmp_path / "suite.json").write_text(json.dumps({"suite": "a1-grf-small"}))
    with pytest.raises(DataError, match="already holds suite 'a1-grf-small'"):
        generate_suite("mini-cheetah-contact-small", tmp_path, log=None)

"""The training sub-commands of the ``morphgnn`` command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from morphgnn.cli.main import main

from . import make_folder, tiny_overrides

RECIPE = str(Path(__file__).resolve().parents[2] / "recipes" / "mini_cheetah_contact" / "mihgnn.yaml")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    return make_folder(tmp / "data", steps=150), tmp / "runs"


def _args(folder, *extra):
    data, runs = folder
    return tiny_overrides(data, runs, "model.hidden_channels=4", "model.num_layers=1", *extra)


def test_fit_test_predict_resume(folder, capsys):
    assert main(["fit", RECIPE, *_args(folder)]) == 0
    out = capsys.readouterr().out
    assert "test metrics of mini_cheetah_contact/mihgnn" in out
    assert "trivial (majority per foot)" in out and "checkpoint:" in out and "plots:" in out
    assert main(["test", RECIPE, *_args(folder)]) == 0
    assert "state_acc" in capsys.readouterr().out
    assert main(["predict", RECIPE, *_args(folder), "--split", "val"]) == 0
    assert "predictions/val.npz" in capsys.readouterr().out
    assert main(["fit", RECIPE, *_args(folder, "trainer.max_epochs=3"), "--resume"]) == 0
    assert "(resumed)" in capsys.readouterr().out
    assert main(["validate", RECIPE, *_args(folder), "--ckpt", "last"]) == 0


def test_user_errors_print_one_line_and_exit_2(folder, capsys):
    assert main(["fit", RECIPE, *_args(folder, "trainer.max_epoch=3")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("morphgnn: error:") and "closest: trainer.max_epochs" in err
    assert "Traceback" not in err
    assert main(["test", RECIPE, *_args(folder, "run.dir=/nonexistent/runs")]) == 2
    assert "train it first" in capsys.readouterr().err
    assert main(["fit", RECIPE, *_args(folder, "model.hidden_channel=4")]) == 2
    assert "closest: hidden_channels" in capsys.readouterr().err
    assert main(["report", str(folder[1] / "nothing")]) == 2


def test_sweep_dry_run(capsys):
    sweep = Path(RECIPE).parent / "sweeps" / "ablation.yaml"
    assert main(["sweep", str(sweep), "data.root=/data", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 12 and "num_layers=12__hidden_channels=256" in out

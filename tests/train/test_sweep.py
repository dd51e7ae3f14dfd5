from __future__ import annotations

from pathlib import Path

import pytest

from morphgnn.errors import RecipeError
from morphgnn.train.sweep import load_sweep, run_sweep

from . import make_folder, tiny_overrides

RECIPES = Path(__file__).resolve().parents[2] / "recipes"


def test_the_paper_sweeps_expand_to_the_paper_grids():
    seeds = load_sweep(RECIPES / "mini_cheetah_contact" / "sweeps" / "seeds.yaml")
    assert len(seeds.points) == 32
    assert seeds.points[0].name == "mini_cheetah_contact/seeds/mihgnn__seed=0"
    assert {p.recipe.name for p in seeds.points} == {"mihgnn.yaml", "cnn.yaml", "cnn_aug.yaml",
                                                     "ecnn.yaml"}
    ablation = load_sweep(RECIPES / "mini_cheetah_contact" / "sweeps" / "ablation.yaml")
    grid = [tuple(o for o in p.overrides if o.startswith("model.")) for p in ablation.points]
    assert len(grid) == 12
    assert ("model.num_layers=4", "model.hidden_channels=5") in grid
    assert ("model.num_layers=12", "model.hidden_channels=256") in grid
    eff = load_sweep(RECIPES / "mini_cheetah_contact" / "sweeps" / "sample_efficiency.yaml")
    fractions = sorted({o for p in eff.points for o in p.overrides
                        if o.startswith("data.train_fraction")})
    assert len(fractions) == 8 and "data.train_fraction=0.025" in fractions
    assert len(load_sweep(RECIPES / "a1_grf" / "sweeps" / "seeds.yaml").points) == 16


def test_sweep_file_errors(tmp_path: Path):
    (tmp_path / "s.yaml").write_text("recipe: nowhere.yaml\ngrid: {seed: [0]}\n")
    with pytest.raises(RecipeError, match="not found"):
        load_sweep(tmp_path / "s.yaml")
    (tmp_path / "t.yaml").write_text(f"recipe: {RECIPES}/a1_grf/mlp.yaml\ngird: {{seed: [0]}}\n")
    with pytest.raises(RecipeError, match="'gird' \\(closest: grid\\)"):
        load_sweep(tmp_path / "t.yaml")
    (tmp_path / "u.yaml").write_text(f"recipe: {RECIPES}/a1_grf/mlp.yaml\ngrid: {{seed: 3}}\n")
    with pytest.raises(RecipeError, match="must list at least one value"):
        load_sweep(tmp_path / "u.yaml")


def test_a_sweep_runs_every_point_and_skips_finished_ones(tmp_path: Path):
    data = make_folder(tmp_path / "data", steps=120)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"recipe: {RECIPES}/mini_cheetah_contact/mihgnn.yaml\nname: tiny\n"
        "overrides: {model.hidden_channels: 4, model.num_layers: 1, trainer.max_epochs: 1}\n"
        "grid: {seed: [0, 1]}\n"
    )
    overrides = tiny_overrides(data, tmp_path / "runs")
    overrides = [o for o in overrides if not o.startswith("trainer.max_epochs")]
    lines: list[str] = []
    status = run_sweep(load_sweep(sweep, overrides), echo=lines.append)
    assert [s["state"] for s in status] == ["new", "new"]
    for point in ("seed=0", "seed=1"):
        assert (tmp_path / "runs" / "tiny" / point / "version_0" / "test_metrics.json").is_file()
    again = run_sweep(load_sweep(sweep, overrides), echo=lines.append)
    assert [s["state"] for s in again] == ["done", "done"]
    dry = run_sweep(load_sweep(sweep, overrides), dry_run=True, echo=lines.append)
    assert len(dry) == 2 and "seed=1" in lines[-1]

from __future__ import annotations

from pathlib import Path

import pytest

from morphgnn.errors import RecipeError
from morphgnn.train.recipe import load_recipe, parse_overrides

BASE = """
robot: mini_cheetah
dataset: mini_cheetah_contact
data:
  root: data/mc
model: {name: mihgnn, hidden_channels: 128, num_layers: 8}
head: contact
"""


@pytest.fixture
def recipes(tmp_path: Path) -> Path:
    (tmp_path / "base.yaml").write_text(BASE)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "child.yaml").write_text(
        "base: ../base.yaml\nname: child\nmodel:\n  num_layers: 4\n"
    )
    return tmp_path


def test_base_plus_override_file_plus_dotted_overrides(recipes: Path):
    r = load_recipe(recipes / "sub" / "child.yaml",
                    ["trainer.max_epochs=3", "model.hidden_channels=64", "optim.lr=1e-3"])
    assert r["model"] == {"name": "mihgnn", "hidden_channels": 64, "num_layers": 4}
    assert r["trainer"]["max_epochs"] == 3 and r["optim"]["lr"] == 1e-3
    assert r["head"] == {"name": "contact"}  # shorthand expanded
    assert r["early_stopping"]["patience"] == 10 and r["data"]["batch_size"] == 30  # defaults
    # a relative path in a recipe file is relative to that file
    assert r["data"]["root"] == str((recipes / "data" / "mc").resolve())
    assert "max_epochs: 3" in r.to_yaml()


def test_defaults_list_with_self_first(recipes: Path):
    (recipes / "d.yaml").write_text("defaults: [_self_, base]\nname: d\nmodel: {num_layers: 2}\n")
    assert load_recipe(recipes / "d.yaml")["model"]["num_layers"] == 8  # base wins after _self_


def test_command_line_paths_are_relative_to_the_working_directory(recipes, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    r = load_recipe(recipes / "base.yaml", ["data.root=here"])
    assert r["data"]["root"] == str(tmp_path / "here")
    assert r.name == "base"  # default name: the file stem


def test_missing_required_key_is_named(recipes: Path):
    (recipes / "m.yaml").write_text(BASE.replace("root: data/mc", "root: ???"))
    with pytest.raises(RecipeError, match=r"required key 'data.root' is not set"):
        load_recipe(recipes / "m.yaml")
    (recipes / "n.yaml").write_text("model: {name: mihgnn}\n")
    with pytest.raises(RecipeError) as err:
        load_recipe(recipes / "n.yaml")
    assert "'robot' is not set" in str(err.value) and "'dataset' is not set" in str(err.value)
    assert load_recipe(recipes / "m.yaml", ["data.root=/x"])["data"]["root"] == "/x"


def test_unknown_keys_name_the_closest_key(recipes: Path):
    with pytest.raises(RecipeError) as err:
        load_recipe(recipes / "base.yaml", ["data.batch_sise=4", "trainer.max_epoch=3",
                                            "early_stoping.patience=3"])
    msg = str(err.value)
    assert "unknown key 'data.batch_sise' (closest: data.batch_size)" in msg
    assert "unknown key 'trainer.max_epoch' (closest: trainer.max_epochs)" in msg
    assert "unknown key 'early_stoping' (closest: early_stopping)" in msg


def test_managed_trainer_keys_and_bad_values(recipes: Path):
    with pytest.raises(RecipeError, match="set by morphgnn"):
        load_recipe(recipes / "base.yaml", ["trainer.logger=false"])
    with pytest.raises(RecipeError, match=r"'data.train_fraction' must be in \(0.0, 1.0\]"):
        load_recipe(recipes / "base.yaml", ["data.train_fraction=1.5"])
    with pytest.raises(RecipeError, match="'optim.name' is 'adma' \\(closest: adam\\)"):
        load_recipe(recipes / "base.yaml", ["optim.name=adma"])


def test_unknown_components_name_the_closest(recipes: Path):
    with pytest.raises(RecipeError) as err:
        load_recipe(recipes / "base.yaml", ["model.name=mihgn", "head=contakt", "dataset=a1grf"])
    msg = str(err.value)
    assert "'mihgn' (closest: mihgnn)" in msg and "(closest: contact)" in msg
    assert "(closest: a1_grf)" in msg


def test_override_syntax_errors():
    with pytest.raises(RecipeError, match="key.sub=value"):
        parse_overrides(["trainer.max_epochs"])
    assert parse_overrides(["a.b=[1, 2]", "c=null", "d=1e-4"]) == [
        ("a.b", [1, 2]), ("c", None), ("d", 1e-4)]


def test_interpolations_resolve_and_nothing_is_evaluated(recipes: Path):
    (recipes / "i.yaml").write_text(
        "base: base.yaml\ndata: {eval_batch_size: '${data.batch_size}'}\n"
        "name: \"__import__('os').system('false')\"\n"
    )
    with pytest.raises(RecipeError, match="relative folder name"):
        load_recipe(recipes / "i.yaml")  # the name stays a string (and is rejected for '(')
    r = load_recipe(recipes / "i.yaml", ["name=ok"])
    assert r["data"]["eval_batch_size"] == 30


def test_cycles_and_missing_bases(recipes: Path):
    (recipes / "a.yaml").write_text("base: b.yaml\n")
    (recipes / "b.yaml").write_text("base: a.yaml\n")
    with pytest.raises(RecipeError, match="cycle"):
        load_recipe(recipes / "a.yaml")
    (recipes / "c.yaml").write_text("base: nowhere.yaml\n")
    with pytest.raises(RecipeError, match="base recipe 'nowhere.yaml' not found"):
        load_recipe(recipes / "c.yaml")
    with pytest.raises(RecipeError, match="not found"):
        load_recipe(recipes / "absent.yaml")


def test_model_arguments_are_checked_against_the_constructor():
    from morphgnn.models import MIHGNN
    from morphgnn.train.recipe import check_component_args

    with pytest.raises(RecipeError, match=r"unknown key 'model.hiden_channels' .*closest: hidden_channels"):
        check_component_args("model", MIHGNN, {"hiden_channels": 3}, ("graph", "in_channels"))
    with pytest.raises(RecipeError, match="set by morphgnn"):
        check_component_args("model", MIHGNN, {"graph": 3}, ("graph",))


def test_a_tilde_override_removes_a_key(recipes: Path):
    r = load_recipe(recipes / "base.yaml", ["~model.num_layers"])
    assert "num_layers" not in r["model"]
    with pytest.raises(RecipeError, match="no key 'model.depth' to remove"):
        load_recipe(recipes / "base.yaml", ["~model.depth"])

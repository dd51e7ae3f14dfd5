"""The datamodule: splits, training fractions, groups, on-device inputs, label checks."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from morphgnn.errors import RecipeError
from morphgnn.train.recipe import load_recipe
from morphgnn.train.run import build

from . import make_folder, tiny_overrides

RECIPES = Path(__file__).resolve().parents[2] / "recipes"


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    return make_folder(tmp_path_factory.mktemp("dm") / "data", steps=120)


def _build(data, *extra, recipe="mini_cheetah_contact/mihgnn.yaml"):
    small = ("model.hidden_channels=4", "model.num_layers=1") if "mihgnn" in recipe else ()
    return build(load_recipe(RECIPES / recipe, tiny_overrides(data, data.parent / "runs",
                                                              *small, *extra)))


def test_splits_groups_and_graph_inputs(data):
    comps = _build(data)
    dm = comps.datamodule
    n = dm.num_windows()
    assert n == {"train": 2 * 83, "val": 2 * 28, "test": 2 * 111}  # 111 windows, 75 / 25
    assert dm.groups == ("test_2", "test_3")
    batch = next(iter(dm.test_dataloader()))
    assert batch["group"].tolist() == [0] * 16
    out = dm.on_after_batch_transfer(batch, 0)
    assert set(out["x"]) == {"base", "joint", "foot"}
    assert out["x"]["joint"].shape == (16, 12, 20)  # q and qd over 10 steps
    assert torch.allclose(out["x"]["base"][:, 0, :10].mean(-1), torch.zeros(16), atol=1e-5)


def test_sequence_networks_get_the_flat_window(data):
    dm = _build(data, "~model.dropout", recipe="mini_cheetah_contact/cnn.yaml").datamodule
    out = dm.on_after_batch_transfer(next(iter(dm.train_dataloader())), 0)
    assert out["x"].shape == (16, 10, 54)


def test_train_fraction_is_a_fraction_of_train_plus_val(data):
    full = _build(data).datamodule.num_windows()
    total = full["train"] + full["val"]
    dm = _build(data, "data.train_fraction=0.25").datamodule
    assert dm.num_windows()["train"] == round(0.25 * total)
    assert dm.num_windows()["val"] == full["val"]  # never reduced
    first = _build(data, "data.train_fraction=0.25", "data.train_subset=first").datamodule
    ends = first.splits["train"].ends
    assert len(ends) == round(0.25 * total)
    with pytest.raises(RecipeError, match="asks for .* training windows"):
        _build(data, "data.train_fraction=0.9")


def test_shuffling_is_seeded(data):
    a = next(iter(_build(data, "seed=3").datamodule.train_dataloader()))["index"]
    b = next(iter(_build(data, "seed=3").datamodule.train_dataloader()))["index"]
    c = next(iter(_build(data, "seed=4").datamodule.train_dataloader()))["index"]
    assert torch.equal(a, b) and not torch.equal(a, c)


def test_a_head_needs_matching_labels(data):
    with pytest.raises(RecipeError, match="head needs 'grf_z' labels .* provides 'contact'"):
        _build(data, "head=grf")


def test_mirror_augmentation_flips_training_batches_only(data):
    dm = _build(data, "data.augment={name: mirror, p: 1.0}",
                recipe="mini_cheetah_contact/cnn.yaml").datamodule
    batch = next(iter(dm.loader("train")))
    plain = dm.on_after_batch_transfer(batch, 0)  # no trainer attached: not training
    assert torch.equal(plain["y"], batch["y"])
    mirrored_x, mirrored_y = dm.augment(batch["x"], batch["y"])
    assert torch.equal(mirrored_y[:, [1, 0, 3, 2]], batch["y"])  # FR<->FL, RR<->RL

"""Reports of the end-effector heads: the force table and the trivial row's wording."""

from __future__ import annotations

import csv

from morphgnn.report import metrics_markdown, report
from tests.test_report import _run


def _force(rmse: float, trivial: bool = True) -> dict:
    overall = {"samples": 50, "rmse": rmse, "rmse_norm": rmse / 2, "angle_mean": 10 * rmse,
               "rmse/panda_hand": rmse}
    out = {"overall": overall, "groups": {}, "num_parameters": 123, "head": "force",
           "metric_keys": ["rmse", "rmse_norm", "angle_mean"], "feet": ["panda_hand"]}
    if trivial:
        out["trivial"] = {"overall": {**overall, "rmse": 9.0, "rmse_norm": 8.0,
                                      "angle_mean": 70.0}, "groups": {}}
    return out


def test_force_runs_get_their_table(tmp_path):
    cfg = {"robot": "panda", "dataset": "folder", "model": {"name": "mihgnn"},
           "head": {"name": "force"}}
    for seed, rmse in enumerate([1.0, 1.2]):
        _run(tmp_path, f"panda/force__seed={seed}", {**cfg, "seed": seed}, _force(rmse))
    report(tmp_path, tmp_path / "report", echo=lambda *_: None)
    text = (tmp_path / "report" / "report.md").read_text()
    assert "## End-effector force estimation (test set)" in text
    assert "trivial (mean per end effector)" in text
    rows = list(csv.DictReader(open(tmp_path / "report" / "force.csv")))
    assert rows[0]["rmse_mean"] == "1.1" and rows[1]["angle_mean_mean"] == "70.0"


def test_force_runs_get_their_table_per_test_group(tmp_path):
    cfg = {"robot": "panda", "dataset": "folder", "model": {"name": "mihgnn"},
           "head": {"name": "force"}}
    for seed, rmse in enumerate([1.0, 3.0]):
        metrics = _force(rmse)
        metrics["groups"] = {"scene_a": {"rmse": rmse}, "unseen_scene": {"rmse": 2 * rmse}}
        metrics["group_sets"] = {"unseen_scene": ["scene_a", "scene_b"]}
        metrics["trivial"]["groups"] = {"unseen_scene": {"rmse": 7.0}}
        _run(tmp_path, f"panda/force__seed={seed}", {**cfg, "seed": seed}, metrics)
    report(tmp_path, tmp_path / "report", echo=lambda *_: None)
    text = (tmp_path / "report" / "report.md").read_text()
    assert "## End-effector force estimation per test group, RMSE in N (test set)" in text
    assert "| model | seeds | Unseen Scene | overall |" in text
    rows = list(csv.DictReader(open(tmp_path / "report" / "force_groups.csv")))
    assert [r["model"] for r in rows] == ["mihgnn", "trivial (mean per end effector)"]
    assert rows[0]["rmse_unseen_scene_mean"] == "4.0" and rows[0]["rmse_overall_mean"] == "2.0"
    assert float(rows[0]["rmse_unseen_scene_std"]) > 0 and rows[1]["rmse_unseen_scene_mean"] == "7.0"


def test_metrics_markdown_names_end_effectors():
    text = metrics_markdown(_force(1.0))
    assert "trivial (mean per end effector)" in text and "angle_mean" in text
    legged = {**_force(1.0), "head": "grf"}
    assert "trivial (mean per foot)" in metrics_markdown(legged)
    assert "trivial (mean per hand)" in metrics_markdown({**_force(1.0), "point_name": "hand"})

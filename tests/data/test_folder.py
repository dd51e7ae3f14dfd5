from __future__ import annotations

import json

import numpy as np
import pytest

from morphgnn.data.folder import folder_dataset, read_manifest, write_manifest
from morphgnn.data.recording import Recording
from morphgnn.data.synthetic import MC_FEET, MC_JOINTS, quadruped_graph
from morphgnn.data.windows import split_point
from morphgnn.errors import DataError

H = 20


def _recording(name, T, seed):
    rng = np.random.default_rng(seed)
    xyz = [f"{f}.{a}" for f in MC_FEET for a in "xyz"]
    chans = {
        "time": np.arange(T) / 100.0,
        "q": rng.standard_normal((T, 12)),
        "qd": rng.standard_normal((T, 12)),
        "imu_acc": rng.standard_normal((T, 3)),
        "imu_omega": rng.standard_normal((T, 3)),
        "foot_pos": rng.standard_normal((T, 12)),
        "foot_vel": rng.standard_normal((T, 12)),
        "contact": (rng.random((T, 4)) > 0.5).astype(np.float32),
    }
    cols = {
        "q": MC_JOINTS,
        "qd": MC_JOINTS,
        "imu_acc": list("xyz"),
        "imu_omega": list("xyz"),
        "foot_pos": xyz,
        "foot_vel": xyz,
        "contact": MC_FEET,
    }
    return Recording(name, chans, cols, 100.0, "mini_cheetah")


@pytest.fixture()
def folder(tmp_path):
    for i, T in enumerate((60, 45, 50)):
        _recording(f"run_{i}", T, i).save(tmp_path / f"run_{i}.npz")
    write_manifest(
        tmp_path,
        [
            {"file": "run_0.npz", "role": "train"},
            {"file": "run_1.npz", "role": "val"},
            {"file": "run_2.npz", "role": "test", "groups": ["rough"], "name": "rough_run"},
        ],
        robot="mini_cheetah",
        sensor_map="standard_contact",
        history=H,
        val_fraction=0.2,
    )
    return tmp_path


def test_manifest_roles_and_counts(folder):
    ds = folder_dataset(folder, graph=quadruped_graph())
    assert ds.spec.names("test") == ("rough_run",) and ds.history == H
    n0, n1, n2 = 60 - H + 1, 45 - H + 1, 50 - H + 1
    assert len(ds.split("train")) == split_point(n0, 0.8)
    assert len(ds.split("val")) == n0 - split_point(n0, 0.8) + n1
    assert len(ds.split("test")) == len(ds.split("test/rough")) == n2
    f = ds.feature_builder()(ds.split("train")[[0, 1]])
    assert f.nodes["joint"].shape == (2, 12, H * 2)


def test_json_manifest_and_relative_sensor_map(folder, tmp_path):
    (folder / "manifest.yaml").unlink()
    (folder / "maps").mkdir()
    (folder / "maps" / "m.yaml").write_text(
        "inputs:\n  base: [{imu_acc: [x, y, z]}]\n  joint: [{q: ['{joint}']}]\n"
        "  foot: [{constant: 1.0}]\nlabels: {contact: ['{foot}']}\n"
    )
    (folder / "manifest.json").write_text(
        json.dumps(
            {
                "robot": "mini_cheetah",
                "sensor_map": "maps/m.yaml",
                "history": H,
                "recordings": [
                    {"file": "run_0.npz", "role": "train", "val_fraction": 0.5},
                    {"file": "run_2.npz", "role": "test"},
                ],
            }
        )
    )
    ds = folder_dataset(folder, graph=quadruped_graph())
    assert ds.layout.num_columns == 3 + 12
    assert len(ds.split("val")) == (60 - H + 1) - split_point(60 - H + 1, 0.5)


def test_manifest_errors_are_collected(folder):
    (folder / "manifest.yaml").write_text(
        "robots: x\nrecordings:\n  - {file: run_0.npz, role: training}\n"
        "  - {file: nope.npz, role: test, colour: red}\n"
    )
    with pytest.raises(DataError) as err:
        read_manifest(folder)
    msg = str(err.value)
    assert "manifest.yaml: " in msg and "unknown key 'robots' (closest: robot)" in msg
    assert "recordings[0]: role 'training' is not one of train, val, test" in msg
    assert "recordings[1]: unknown key(s) colour" in msg
    assert "file 'nope.npz' not found" in msg


def test_robot_defaults_to_the_recordings(folder):
    write_manifest(folder, [{"file": "run_0.npz", "role": "test"}])
    assert read_manifest(folder).robot == "mini_cheetah"
    with pytest.raises(DataError, match="no manifest"):
        read_manifest(folder / "empty_dir_that_does_not_exist")


def test_missing_foot_features_are_computed_by_kinematics(tmp_path):
    morphgnn = pytest.importorskip("morphgnn")
    if not hasattr(morphgnn, "load_robot"):
        pytest.skip("morphgnn.load_robot not available")
    rec = _recording("run", 30, 0)
    chans = {c: rec.channel(c) for c in rec.channel_names if not c.startswith("foot_")}
    cols = {c: rec.column_names(c) for c in chans}
    Recording("run", chans, cols, 100.0, "mini_cheetah").save(tmp_path / "run.npz")
    write_manifest(tmp_path, [{"file": "run.npz", "role": "test"}], history=H)
    ds = folder_dataset(tmp_path)
    assert ds.graph.robot == "mini_cheetah"
    assert len(ds.split("test")) == 30 - H + 1
    from morphgnn.data.kinematics import FootKinematics

    robot = ds.robot
    fk = FootKinematics(robot.urdf_xml, robot.base, robot.feet)
    pos, _ = fk.compute(rec.select("q", fk.joint_names)[-1:])
    col = ds.layout.columns.index(("foot_pos", "RL_foot.z"))
    x = ds.split("test").store.x
    assert x[-1, col].item() == pytest.approx(pos[0, 3, 2].item(), abs=1e-6)
    with pytest.raises(DataError, match="foot_features='auto'"):
        folder_dataset(tmp_path, foot_features="never", graph=ds.graph).split("test")

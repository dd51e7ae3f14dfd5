"""Helpers for the training tests: small, learnable recordings in a folder dataset."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

#: Phase offsets of a trot (FR with RL, FL with RR).
_TROT = (0.0, np.pi, np.pi, 0.0)


def gait_recording(robot, name: str, steps: int, seed: int, rate: float = 100.0):
    """A recording whose contacts follow a trot that the joint angles reveal.

    Foot ``i`` is in contact when ``sin(phase_i) > 0``; every joint of its leg moves with
    ``sin(phase_i + k)``, the feet lift with the swing and the knee torque and vertical force
    follow the stance, so contact and force are learnable from a short window.
    """
    from morphgnn.data import Recording

    rng = np.random.default_rng(seed)
    t = np.arange(steps) / rate
    freq = 2.0 + 0.3 * rng.standard_normal()
    joints, feet = list(robot.joint_names), list(robot.feet)
    n_legs = len(feet)
    phase = np.stack([2 * np.pi * freq * t + _TROT[i % 4] + 0.2 * rng.standard_normal()
                      for i in range(n_legs)], axis=1)
    contact = (np.sin(phase) > 0).astype(np.uint8)
    per_leg = len(joints) // n_legs
    q = np.zeros((steps, len(joints)))
    for j in range(len(joints)):
        leg, k = divmod(j, per_leg)
        q[:, j] = 0.3 * np.sin(phase[:, min(leg, n_legs - 1)] + 0.7 * k) + 0.01 * rng.standard_normal(steps)
    qd = np.gradient(q, t, axis=0)
    stance = np.clip(np.sin(phase), 0, None)
    force = 60.0 * stance * (1 + 0.1 * rng.standard_normal((steps, n_legs)))
    tau = np.zeros_like(q)
    for j in range(len(joints)):
        leg, k = divmod(j, per_leg)
        tau[:, j] = 0.05 * force[:, min(leg, n_legs - 1)] * (k + 1) + 0.1 * rng.standard_normal(steps)
    foot_pos = np.zeros((steps, 3 * n_legs))
    foot_vel = np.zeros_like(foot_pos)
    grf = np.zeros_like(foot_pos)
    for i in range(n_legs):
        foot_pos[:, 3 * i + 2] = -0.3 + 0.05 * np.clip(-np.sin(phase[:, i]), 0, None)
        foot_pos[:, 3 * i] = 0.05 * np.cos(phase[:, i])
        grf[:, 3 * i + 2] = force[:, i]
    foot_vel = np.gradient(foot_pos, t, axis=0)
    imu_acc = np.array([0, 0, 9.81]) + 0.2 * rng.standard_normal((steps, 3))
    imu_omega = 0.05 * rng.standard_normal((steps, 3))
    xyz = ("x", "y", "z")
    cols3 = [f"{f}.{a}" for f in feet for a in xyz]
    channels = {"time": t, "q": q, "qd": qd, "tau": tau, "imu_acc": imu_acc,
                "imu_omega": imu_omega, "foot_pos": foot_pos, "foot_vel": foot_vel,
                "contact": contact, "grf": grf,
                "base_pos": np.tile([0.0, 0.0, 0.3], (steps, 1)),
                "base_quat": np.tile([0.0, 0.0, 0.0, 1.0], (steps, 1))}
    columns = {"q": joints, "qd": joints, "tau": joints, "imu_acc": xyz, "imu_omega": xyz,
               "foot_pos": cols3, "foot_vel": cols3, "contact": feet, "grf": cols3,
               "base_pos": xyz, "base_quat": ("x", "y", "z", "w")}
    return Recording(name, channels, columns, rate=rate, robot=robot.name)


def make_folder(root: Path, robot: str = "mini_cheetah", task: str = "contact",
                roles: Sequence[str] = ("train", "train", "test", "test"), steps: int = 300,
                seed: int = 0, val_fraction: float = 0.25, groups: dict | None = None) -> Path:
    """A folder dataset of learnable gait recordings with a manifest; returns the folder."""
    import morphgnn
    from morphgnn.data import write_manifest

    rob = morphgnn.load_robot(robot)
    root = Path(root)
    rows = []
    for i, role in enumerate(roles):
        name = f"{role}_{i}"
        gait_recording(rob, name, steps, seed + i).save(root / f"{name}.npz")
        row = {"file": f"{name}.npz", "role": role}
        if groups and name in groups:
            row["groups"] = list(groups[name])
        rows.append(row)
    write_manifest(root, rows, robot=robot, val_fraction=val_fraction,
                   sensor_map="standard_contact" if task == "contact" else "standard_grf",
                   normalize="window" if task == "contact" else "none")
    return root


def tiny_overrides(root: Path, runs: Path, *extra: str) -> list[str]:
    """Overrides that make any recipe run in a second or two on a folder dataset."""
    return [
        "dataset=folder", f"data.root={root}", "data.history=10", "data.batch_size=16",
        "data.train_fraction=null", f"run.dir={runs}", "trainer.max_epochs=2",
        "trainer.enable_progress_bar=false", "trainer.accelerator=cpu",
        "trainer.log_every_n_steps=1", *extra,
    ]

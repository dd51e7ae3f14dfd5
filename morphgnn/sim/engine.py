"""Run one simulation and return it as a :class:`~morphgnn.data.recording.Recording`."""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..data.recording import Recording
from ..errors import DataError, RobotSpecError
from ._deps import require_mujoco
from .gait import Resumable, get_gait, get_plan
from .model import SimModel, build_model
from .recorder import Recorder, add_noise, parse_noise
from .robot import SimRobot, resolve_robot
from .terrain import Terrain, parse_terrain

__all__ = ["simulate", "default_rate", "SimulationFall", "DEFAULT_RATES"]

#: Recording rate per robot when none is given (Hz); other robots use 500 Hz.
DEFAULT_RATES = {"mini_cheetah": 1000.0, "a1": 500.0}
#: Physics steps are at most this long (s); the recording rate is divided into substeps.
MAX_TIMESTEP = 0.001
#: Rate of the controller's high-level update (Hz); joint PD runs every physics step.
CONTROL_RATE = 500.0
#: Seconds simulated before recording starts (and after a reset), standing still.
WARMUP = 0.5
#: Seconds of data dropped before a detected fall.
FALL_DISCARD = 0.5


class SimulationFall(UserWarning):
    """Warned when the robot falls during a simulation."""


def default_rate(robot: str) -> float:
    """The recording rate used for ``robot`` when none is given."""
    return DEFAULT_RATES.get(robot, 500.0)


@dataclass
class _Run:
    sm: SimModel
    ctl: Any
    d: Any
    substeps: int
    control_every: int


def _make_controller(sm: SimModel, gait: str, plan: Any) -> Any:
    kind = sm.robot.body_kind
    if kind == "quadruped":
        from .controller import QuadrupedController

        return QuadrupedController(sm, get_gait(gait), plan)
    if kind in ("biped", "humanoid"):
        from .humanoid import BipedController

        return BipedController(sm, get_gait(gait), plan)
    raise RobotSpecError(
        f"robot '{sm.robot.name}' is a {kind}; simulation walks quadrupeds, bipeds and humanoids"
    )


def place(run: _Run, x: float, y: float, yaw: float) -> None:
    """Put the robot standing at ``(x, y)`` with heading ``yaw``, at rest, feet on the ground."""
    mj = require_mujoco()
    sm, ctl, d = run.sm, run.ctl, run.d
    m = sm.model
    mj.mj_resetData(m, d)
    n = sm.terrain.normal(x, y)
    heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    xb = heading - (heading @ n) * n
    xb /= np.linalg.norm(xb)
    R = np.column_stack((xb, np.cross(n, xb), n))
    quat = np.zeros(4)
    mj.mju_mat2Quat(quat, R.ravel())
    d.qpos[3:7] = quat
    d.qpos[0:2] = x, y
    d.qpos[2] = float(sm.terrain.height(x, y)) + ctl.height / n[2] + 0.1
    d.qpos[sm.qadr] = ctl.standing_q(R)
    mj.mj_kinematics(m, d)
    clearance = np.inf
    for g in range(m.ngeom):
        b = m.geom_bodyid[g]
        if b == 0 or sm.body_foot[b] < 0:
            continue
        p = d.geom_xpos[g]
        r = m.geom_rbound[g] if m.geom_type[g] != mj.mjtGeom.mjGEOM_SPHERE else m.geom_size[g][0]
        clearance = min(clearance, p[2] - r - float(sm.terrain.height(p[0], p[1])))
    d.qpos[2] -= clearance - 0.002
    mj.mj_forward(m, d)
    ctl.reset_state()
    ctl.set_inertia(d)


def _step(run: _Run, t_plan: float, k: int, recorder: Recorder | None) -> None:
    """One physics step; with ``recorder`` the step's state and forces are recorded."""
    mj = require_mujoco()
    m, d, ctl = run.sm.model, run.d, run.ctl
    mj.mj_step1(m, d)
    if k % run.control_every == 0:
        ctl.update(t_plan, d, m.opt.timestep * run.control_every)
    d.ctrl[:] = ctl.torque(d)
    if recorder is not None:
        recorder.kinematic(d.time, d)
    mj.mj_step2(m, d)
    if recorder is not None:
        recorder.dynamic(d)


def _fallen(run: _Run) -> str | None:
    sm, d, ctl = run.sm, run.d, run.ctl
    p = d.xpos[sm.root_body]
    n = sm.terrain.normal(p[0], p[1])
    h = (p[2] - float(sm.terrain.height(p[0], p[1]))) * n[2]
    if h < ctl.fall_height:
        return f"base height {h:.3f} m below {ctl.fall_height:.3f} m"
    z = d.xmat[sm.root_body].reshape(3, 3)[:, 2]
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(z @ n)))))
    if tilt > 60.0:
        return f"base tilted {tilt:.0f} degrees from the ground normal"
    return None


def _plan_extent(
    plan: Any, seconds: float, step: float = 0.05
) -> tuple[float, float, float, float]:
    x = y = yaw = 0.0
    xs, ys = [0.0], [0.0]
    for t in np.arange(0.0, seconds + WARMUP, step):
        c = plan(t)
        yaw += c.yaw_rate * step
        x += (c.vx * math.cos(yaw) - c.vy * math.sin(yaw)) * step
        y += (c.vx * math.sin(yaw) + c.vy * math.cos(yaw)) * step
        xs.append(x)
        ys.append(y)
    return min(xs), max(xs), min(ys), max(ys)


def simulate(
    robot: str | SimRobot | Any,
    terrain: str | Terrain = "flat",
    friction: float = 1.0,
    speed: float = 0.5,
    gait: str = "trot",
    seconds: float = 10.0,
    rate: float | None = None,
    seed: int = 0,
    noise: float | str | Mapping[str, float] | None = None,
    path: str = "straight",
    on_fall: str = "reset",
    contact_threshold: float | None = None,
    name: str | None = None,
    progress: bool = False,
) -> Recording:
    r"""Simulate ``robot`` walking and record the standard channels.

    The robot stands for :data:`WARMUP` s (not recorded), then the recording starts with
    0.5 s of standing, a 1 s ramp to ``speed`` and the path ``path``. A fall (base lower than
    40 % of the standing height, 60 % for bipeds, or tilted over 60 degrees from the ground
    normal) warns with :class:`SimulationFall`, drops the last :data:`FALL_DISCARD` s and ends
    the segment; with ``on_fall="reset"`` the robot is put back on its feet where it fell,
    stands :data:`WARMUP` s and resumes the plan with a 1 s ramp, and recording goes on
    (``meta["segments"]`` lists the ``[start, stop)`` rows of each segment); with
    ``on_fall="stop"`` the recording ends there.

    Args:
        robot: registry name, ``Robot`` or :class:`SimRobot`.
        terrain (str | Terrain, optional): ``flat``, ``slope:DEG`` or ``rough[:H]``
            (default: ``"flat"``).
        friction (float, optional): friction coefficient of ground and feet (default: ``1.0``).
        speed (float, optional): commanded forward speed, m/s (default: ``0.5``).
        gait (str, optional): a name of :data:`~morphgnn.sim.gait.GAITS` (default: ``"trot"``).
        seconds (float, optional): recorded duration, s (default: ``10``).
        rate (float, optional): recording rate, Hz (default: :func:`default_rate`).
        seed (int, optional): seed of the rough terrain and of the noise (default: ``0``).
        noise (float | str | Mapping, optional): sensor noise, see
            :func:`~morphgnn.sim.recorder.parse_noise` (default: ``None``: none).
        path (str, optional): ``straight``, ``figure8``, ``circle_left``, ``circle_right`` or
            ``mixed`` (default: ``"straight"``).
        on_fall (str, optional): ``reset`` or ``stop`` (default: ``"reset"``).
        contact_threshold (float, optional): normal force above which a foot is in contact, N
            (default: 5 % of the robot's weight per foot, ``0.05 m g / n_feet``).
        name (str, optional): the recording's name (default: built from the parameters).
        progress (bool, optional): print a line per simulated second (default: ``False``).

    Raises:
        DataError: a parameter is out of range.
        RobotSpecError: the robot lacks a part the simulation needs.

    Shapes:
        - **output channels:** ``[T, k]`` with :math:`T = \text{seconds} \cdot \text{rate}`
          (fewer after falls)
    """
    sim_robot = resolve_robot(robot)
    rate = float(rate) if rate is not None else default_rate(sim_robot.name)
    problems = []
    if not 10.0 <= rate <= 10000.0:
        problems.append(f"rate {rate} Hz is outside 10..10000")
    if not 0.0 < seconds <= 3600.0:
        problems.append(f"seconds {seconds} is outside (0, 3600]")
    if not 0.05 <= friction <= 5.0:
        problems.append(f"friction {friction} is outside 0.05..5")
    if not -3.0 <= speed <= 3.0:
        problems.append(f"speed {speed} m/s is outside -3..3")
    if on_fall not in ("reset", "stop"):
        problems.append(f"on_fall '{on_fall}' is not reset or stop")
    if problems:
        raise DataError("simulate: " + "; ".join(problems))
    noise_std = parse_noise(noise)
    plan = Resumable(get_plan(path, speed))
    get_gait(gait)
    terr = parse_terrain(terrain, seed)
    if terr.kind == "rough":
        terr = terr.covering(_plan_extent(plan, seconds))
    substeps = max(1, math.ceil(1.0 / (rate * MAX_TIMESTEP) - 1e-9))
    dt = 1.0 / (rate * substeps)
    sm = build_model(sim_robot, terr, friction=friction, timestep=dt)
    mj = require_mujoco()
    run = _Run(
        sm,
        _make_controller(sm, gait, plan),
        mj.MjData(sm.model),
        substeps,
        max(1, round(1.0 / (CONTROL_RATE * dt))),
    )
    threshold = (
        (0.05 * sm.weight / sm.n_feet) if contact_threshold is None else float(contact_threshold)
    )
    total = int(round(seconds * rate))
    rec = Recorder(sm, total, threshold)
    falls: list[dict[str, Any]] = []
    segments: list[list[int]] = []
    wall = time.perf_counter()
    place(run, 0.0, 0.0, 0.0)
    t_plan, k = -WARMUP, 0
    t_plan, k = _idle(run, t_plan, k, WARMUP)
    seg_start, next_print = 0, 1.0
    while rec.n < total:
        for s in range(substeps):
            _step(run, t_plan, k, rec if s == substeps - 1 else None)
            t_plan += dt
            k += 1
        if progress and t_plan >= next_print:
            print(f"  {sim_robot.name}: {t_plan:.0f} / {seconds:g} s", flush=True)
            next_print += 1.0
        reason = _fallen(run)
        if reason is None:
            continue
        keep = max(seg_start, rec.n - int(FALL_DISCARD * rate))
        falls.append({"time": round(t_plan, 4), "row": keep, "reason": reason})
        warnings.warn(
            f"{sim_robot.name} fell at t={t_plan:.2f} s on {terr.label} ({reason}); "
            f"{'resetting' if on_fall == 'reset' else 'stopping'}",
            SimulationFall,
            stacklevel=2,
        )
        rec.n = keep
        if keep > seg_start:
            segments.append([seg_start, keep])
        seg_start = keep
        if on_fall == "stop" or len(falls) > max(3, seconds / 10):
            break
        p = run.d.xpos[sm.root_body]
        R = run.d.xmat[sm.root_body].reshape(3, 3)
        place(run, float(p[0]), float(p[1]), math.atan2(R[1, 0], R[0, 0]))
        t_plan, k = _idle(run, t_plan, k, WARMUP, hold=True)
        plan.restart(t_plan)
    if rec.n > seg_start:
        segments.append([seg_start, rec.n])
    elapsed = time.perf_counter() - wall
    arrays = rec.arrays()
    if rec.n == 0:
        raise DataError(
            f"simulate: {sim_robot.name} fell before recording anything ({falls[0]['reason']})"
        )
    arrays["time"] = arrays["time"] - arrays["time"][0]
    stats = _stats(arrays, sm, plan, rate)
    if noise_std:
        add_noise(arrays, noise_std, seed)
    arrays = {c: a if c in ("time", "contact") else a.astype(np.float32) for c, a in arrays.items()}
    meta = {
        "source": "morphgnn.sim",
        "robot": sim_robot.name,
        "terrain": terr.label,
        "friction": friction,
        "speed": speed,
        "gait": gait,
        "path": path,
        "seconds": seconds,
        "rate": rate,
        "timestep": dt,
        "control_rate": 1.0 / (dt * run.control_every),
        "seed": seed,
        "noise": noise_std,
        "contact_threshold": threshold,
        "mass": sm.mass,
        "falls": falls,
        "segments": segments,
        "non_foot_force_fraction": rec.other_force / max(rec.other_force + rec.foot_force, 1e-9),
        "wall_seconds": round(elapsed, 3),
        "realtime_factor": round((rec.n / rate) / max(elapsed, 1e-9), 3),
        **stats,
    }
    label = name or _name(sim_robot.name, gait, terr.label, friction, speed, path)
    return Recording(
        label, arrays, rec.columns(), rate, sim_robot.name, meta, source=f"<simulation {label}>"
    )


def _idle(
    run: _Run, t_plan: float, k: int, seconds: float, hold: bool = False
) -> tuple[float, int]:
    """Simulate ``seconds`` standing, not recorded: before the plan starts (plan time frozen
    just before zero), or with ``hold`` after a reset (plan time frozen where it was, and the
    commands zeroed)."""
    dt = run.sm.model.opt.timestep
    if hold:
        run.ctl.plan.restart(math.inf)
    for _ in range(int(round(seconds / dt))):
        _step(run, t_plan if hold else min(t_plan, -1e-6), k, None)
        k += 1
    return t_plan, k


def _stats(arrays: dict[str, np.ndarray], sm: SimModel, plan: Any, rate: float) -> dict[str, float]:
    """Mean total vertical GRF over weight and forward speed, over the steady part."""
    t = arrays["time"]
    steady = t >= plan.stand + plan.ramp + 1.0
    if steady.sum() < 10:
        steady = np.ones_like(t, dtype=bool)
    fz = arrays["grf"].reshape(len(t), -1, 3)[:, :, 2].sum(axis=1)
    q = arrays["base_quat"]
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    fwd = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)], axis=1)
    v = (arrays["base_vel"] * fwd).sum(axis=1)
    return {
        "grf_z_over_weight": round(float(fz[steady].mean() / sm.weight), 5),
        "forward_speed": round(float(v[steady].mean()), 4),
        "contact_fraction": round(float(arrays["contact"][steady].mean()), 4),
    }


def _name(robot: str, gait: str, terrain: str, friction: float, speed: float, path: str) -> str:
    t = terrain.replace(":", "")
    return f"{robot}_{gait}_{t}_mu{friction:g}_v{speed:g}_{path}".replace(".", "p")

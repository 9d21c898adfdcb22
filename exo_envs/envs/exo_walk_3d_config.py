"""The kwargs of ExoWalk3D-v0 (:mod:`exo_envs.envs.exo_walk_3d_v0`): its frozen, validated
config, the control period and the observation's bounds."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.gait.zmp_plan import TABLE_I_HIP_WIDTH, ZMP_PASSES
from exo_envs.sim.exo3d_world import FALL_ROLL, SERVOS
from exo_envs.task.zmp_walk import STEP_TIMING_DEAD_BAND, STEP_TIMING_GAIN

from .config import EnvConfig, arg

CONTROL_PERIOD = 0.01
"""s: one env step (the IK's sampling period T, Table I)."""
OBS_HIGH = np.array(
    [np.pi] * 8 + [50.0] * 8 + [np.pi] * 3 + [50.0] * 3 + [10.0] * 3 + [2.0] * 3 + [2.0] * 2 + [1.0] + [1.0] * 4,
    np.float32,
)
"""Bounds of the observation (rad, rad/s, rad, rad/s, m/s, m, m, m, phase): far beyond a walk."""
PROGRESS_SCALE = 0.05
"""m of forward COM error at which the progress reward falls to 1/e."""


@dataclass(frozen=True)
class ExoWalk3DConfig(EnvConfig):
    """The kwargs of ExoWalk3D-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "ExoWalk3D-v0"
    action_mode: str = arg(
        "residual", "", "'residual' (around the ZMP + IK plan) or 'absolute'", choices=("residual", "absolute")
    )
    action_scale: float = arg(0.1, "rad", "residual per action unit", within="(0, 1]")
    speed: float = arg(0.042, "m/s", "v_m of the ZMP gait (Table I)", within="(0, 0.5]")
    single_support: float = arg(
        1.0, "s", "t_s of the ZMP gait (Table I; 0.7 s walks 0.3 m/s, 0.6 s 0.4 m/s)", within="[0.3, 2]"
    )
    hip_width: float = arg(TABLE_I_HIP_WIDTH, "m", "the ZMPs' separation (Table I's y_so)", within="[0.02, 0.4]")
    duration: float = arg(10.0, "s", "of walking per episode", within="(0, 60]")
    reset_noise_scale: float = arg(0.0, "rad", "noise on the start joint angles", within="[0, 0.1]", randomises="reset")
    energy_weight: float = arg(0.01, "1/J", "per J of actuator energy", within="[0, 1e9]")
    zmp_weight: float = arg(100.0, "1/m", "per m of ZMP outside the support polygon", within="[0, 1e9]")
    roll_weight: float = arg(0.1, "1/deg", "per deg of torso roll beyond roll_tolerance", within="[0, 1e9]")
    roll_tolerance: float = arg(14.1, "deg", "the paper's roll amplitude", within=f"[0, {FALL_ROLL})")
    fall_penalty: float = arg(100.0, "", "on a fall", within="[0, 1e9]")
    servo: str = arg("torque", "", "'torque' (PD around the plan's inverse dynamics) or 'position'", choices=SERVOS)
    step_timing_gain: float = arg(
        STEP_TIMING_GAIN, "1/m", "gait clock rate per m of capture-point error (0: off)", within="[0, 200]"
    )
    step_timing_dead_band: float = arg(
        STEP_TIMING_DEAD_BAND, "m", "capture-point error the step timing ignores", within="[0, 0.1]"
    )
    zmp_passes: int = arg(
        ZMP_PASSES,
        "",
        "passes of the plan's multibody ZMP correction (0: the generator's COM)",
        within="[0, 10]",
        whole=True,
    )
    target_noise: float = arg(0.0, "rad", "white noise on every joint target", within="[0, 0.05]", randomises="step")
    push_min: float = arg(0.0, "N s", "smallest training push", within="[0, 100]", randomises="step")
    push_max: float = arg(
        0.0,
        "N s",
        "largest training push (0: none)",
        within="[0, 100]",
        check=lambda v, c: v >= c.push_min,
        valid="in [push_min, 100] N s",
        randomises="step",
    )
    push_interval: float = arg(2.0, "s", "mean time between pushes", within="[0.2, 60]", randomises="step")
    physics_rate: float = arg(
        1000.0,
        "Hz",
        "PyBullet's step rate (a multiple of 100)",
        within="[100, 10000]",
        check=lambda v, c: float(v / 100).is_integer(),
        valid="a multiple of 100 in [100, 10000] Hz",
        why="100 physics steps per 10 ms control step at most; 1 kHz walks as the reference",
    )

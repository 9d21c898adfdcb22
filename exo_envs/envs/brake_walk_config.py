"""The kwargs of BrakeWalk-v0 (:mod:`exo_envs.envs.brake_walk_v0`): its frozen, validated config."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from exo_envs.model.parameters import INERTIA_READINGS
from exo_envs.task.brake_batch import BrakeBatch

from .config import MAX_STEPS, OPTIONAL_POSITIVE, PAYLOAD_MASS, STEP_LENGTH, STEP_PERIOD, WEIGHT, EnvConfig, arg

BRAKES = ("rule", "learned", "none")
"""``"rule"``: the paper's (the stance knee locked, the swing knee free, swapped at each
touchdown); ``"learned"``: one command per knee in the action; ``"none"``: both knees free."""
TORQUE_LIMITS = (150.0, 150.0, 150.0, 150.0, 150.0)
"""N m, Gamma_1..Gamma_5 (stance knee, stance hip, swing hip, swing knee, stance ankle): round
values below the peak isometric torques of young adults' knee extension, hip flexion and
extension, and ankle plantar flexion (Anderson, Madigan & Nussbaum 2007, J. Biomech. 40,
3105-3113; their weaker directions, knee flexion and ankle dorsiflexion, are lower)."""


def _pybullet_batch(model, P, n: int):
    from exo_envs.task.brake_bullet import BulletBrakeBatch  # PyBullet: the 'pybullet' extra

    return BulletBrakeBatch(model, P, n)


ENGINES: dict[str, Callable] = {"exact": lambda model, P, n: BrakeBatch(P, n), "pybullet": _pybullet_batch}
"""The engine registry: name -> factory(model, task parameters, n) of the control step's batch of
n envs (:class:`~exo_envs.task.brake_batch.BrakeBatch` or its PyBullet twin)."""


@dataclass(frozen=True)
class BrakeWalkConfig(EnvConfig):
    """The kwargs of BrakeWalk-v0 (all but ``render_mode``), checked."""

    ENV_NAME = "BrakeWalk-v0"
    device: str = arg(
        "passive", "", "'none' (the biped alone) or 'passive' (braked knees)", choices=("none", "passive")
    )
    brakes: str = arg("rule", "", "'rule' (the paper's), 'learned' (actions) or 'none'", choices=BRAKES)
    payload_mass: float = arg(40.0, "kg", "on the trunk, 0.1 m above the hip", **PAYLOAD_MASS)
    link_mass_scale: float = arg(1.0, "", "every link's mass and moment times this", within="[0.5, 2]")
    inertia_reading: str = arg("text", "", "'text' or 'centroidal' (Table 1)", choices=INERTIA_READINGS)
    step_length: float = arg(0.5, "m", "L of the reference gait; the speed L / T is the task's", **STEP_LENGTH)
    step_period: float = arg(0.5, "s", "T of the reference gait", **STEP_PERIOD)
    max_gait_steps: int = arg(20, "", "an episode lasts this many step periods T", **MAX_STEPS)
    engine: str = arg("exact", "", "'exact' (compiled, batched) or 'pybullet'", choices=tuple(ENGINES))
    control_hz: float = arg(200.0, "Hz", "control steps per second", within="[50, 1000]")
    substeps: int = arg(5, "", "RK4 physics steps per control step", within="[1, 100]", whole=True)
    torque_limits: tuple = arg(TORQUE_LIMITS, "N m", "|Gamma_1|..|Gamma_5| at action 1", within="(0, 1000]", length=5)
    brake_torque: float = arg(300.0, "N m", "the most a locked brake holds (then it slips)", within="(0, 1e4]")
    friction_coefficient: float | None = arg(0.8, "", "the stance foot's cone; None: no check", **OPTIONAL_POSITIVE)
    clearance_tolerance: float = arg(2e-3, "m", "how far the swing sole may dip", within="[0, 0.1)")
    reset_noise_scale: float = arg(0.0, "", "relative noise on the start rates", within="[0, 1]", randomises="reset")
    reset_phase_max: float = arg(
        0.0, "", "start at the gait's state U(0, this) x T into the step", within="[0, 1]", randomises="reset"
    )
    progress_weight: float = arg(5000.0, "J/m", "per metre of the hip's advance (0 to L / T)", **WEIGHT)
    penalty_weight: float = arg(1000.0, "J", "per unit of graded violation held for 1 s", **WEIGHT)
    alive_bonus: float = arg(25.0, "J", "per control step walked", **WEIGHT)
    fall_penalty: float = arg(0.0, "J", "per control step a fall leaves unwalked", **WEIGHT)
    step_cost_cap: float | None = arg(
        20.0, "J", "a control step's cost counts at most this; None: uncapped", **OPTIONAL_POSITIVE
    )

    def __post_init__(self):
        super().__post_init__()
        if self.device == "none" and self.brakes != "none":
            raise ValueError("the biped alone has no brakes: device='none' needs brakes='none'")
        physics_step = 1.0 / (self.control_hz * self.substeps)
        if physics_step > 2e-3:
            raise ValueError(f"the physics step 1 / (control_hz x substeps) = {physics_step:.2g} s must be <= 2 ms")
        got = self.alive_bonus + self.fall_penalty
        if self.step_cost_cap is None or not got > self.step_cost_cap:
            raise ValueError(
                f"alive_bonus + fall_penalty must exceed step_cost_cap ({self.step_cost_cap}, which must be set), "
                f"got {got:g}: falling must never pay"
            )

    @property
    def speed(self) -> float:
        """The task's speed L / T, m/s."""
        return self.step_length / self.step_period

    @property
    def max_steps(self) -> int:
        """Control steps per episode: ``max_gait_steps`` x T x ``control_hz``."""
        return int(round(self.max_gait_steps * self.step_period * self.control_hz))

    @property
    def action_size(self) -> int:
        """The five torques, and the two brakes' commands if they are learned."""
        return 7 if self.brakes == "learned" else 5

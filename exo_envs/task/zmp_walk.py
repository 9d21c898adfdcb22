"""Soliman et al.'s walk as one object under ``ExoWalk3D-v0`` and ``baselines.zmp``: the plan's joint
references and feedforward torques read on a gait clock, the balance feedback that sets the
clock's rate, and the disturbances a walk is measured under.

The balance feedback is step timing by the divergent component of motion (DCM, the capture
point; Pratt et al. 2006, Englsberger et al. 2011): xi = c_y + cdot_y / omega, measured from the
simulated state relative to the stance sole, against the generator's (eqs. 13-16) relative to
its foothold. The legs have no ankle roll, so a foot lands flat only under its hip: the step's
width is fixed and the lateral lever is when the swing foot lands. In single support the
clock runs at ``1 + step_timing_gain * e`` (clipped to ``RATE_RANGE``), e the DCM's error
towards the next foot less a dead band (``step_timing_dead_band``): a body falling towards the
swing side lands it sooner, one falling outwards waits on the stance foot. The dead band keeps
the clock at rate 1 on the unperturbed walk, whose own DCM error reaches 15-21 mm at 0.3-0.4
m/s, where a running clock topples it.

The balanced walk reads a plan whose COM is corrected for the multibody ZMP
(:func:`exo_envs.gait.zmp_plan.plan_walk`'s ``zmp_passes``); :func:`controller_plan` builds
each controller's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from exo_envs.gait.zmp_plan import ZMP_PASSES, Plan, cached_plan

STEP_TIMING_GAIN = 30.0
"""1/m: the clock's rate change per m of DCM error towards the next foot, in single support
(at 60 the unperturbed walk falls; docs/results.md, Soliman et al.)."""
STEP_TIMING_DEAD_BAND = 0.01
"""m: the DCM error the step timing ignores."""
RATE_RANGE = (0.0, 2.0)
"""The gait clock's rate bounds (plan seconds per second)."""
CLOCK_MARGIN = 3.0
"""s of plan beyond a walk's duration: the balanced walk's clock may run ahead of time."""
CONTROLLERS = {
    "open_loop": dict(servo="position", step_timing_gain=0.0, step_timing_dead_band=0.0, zmp_passes=0),
    "computed_torque": dict(servo="torque", step_timing_gain=0.0, step_timing_dead_band=0.0, zmp_passes=0),
    "corrected_plan": dict(servo="torque", step_timing_gain=0.0, step_timing_dead_band=0.0, zmp_passes=ZMP_PASSES),
    "balanced": dict(
        servo="torque",
        step_timing_gain=STEP_TIMING_GAIN,
        step_timing_dead_band=STEP_TIMING_DEAD_BAND,
        zmp_passes=ZMP_PASSES,
    ),
}
"""The walk's controllers, each a set of ``ExoWalk3D-v0`` kwargs: the generator's plan through
PyBullet's position motors (the paper's); through the torque servo with the plan's inverse
dynamics as feedforward; that on the plan corrected for the multibody ZMP; and that with the
step timing."""


PUSH_DURATION = 0.1
"""s over which a push on the pelvis acts (the env's training pushes and the robustness study's)."""


@dataclass(frozen=True)
class Perturbation:
    """What disturbs a walk: white Gaussian noise of ``target_noise`` rad on every joint target,
    fresh every control period (10 ms, as a residual policy explores), and a ``push`` (N s, world
    x and y) on the pelvis, spread over ``push_duration`` s from ``push_at`` s into the walk."""

    target_noise: float = 0.0
    push: tuple[float, float] = (0.0, 0.0)
    push_at: float = 0.0
    push_duration: float = PUSH_DURATION
    seed: int = 0

    def force(self, elapsed: float) -> np.ndarray | None:
        """The push's force (N) at ``elapsed`` s into the walk, None outside it (:func:`push_force`)."""
        return push_force(self.push, self.push_at, elapsed, self.push_duration)


def push_force(push, push_at: float, elapsed: float, push_duration: float = PUSH_DURATION) -> np.ndarray | None:
    """The one push model of the 3-D walk (the env's training pushes and the robustness study's):
    ``push`` N s (world x, y) on the pelvis as a constant force over ``push_duration`` s from
    ``push_at`` s; the force (N) at ``elapsed`` s into the walk, None outside it."""
    if not any(push) or not push_at <= elapsed < push_at + push_duration - 1e-12:
        return None
    return np.r_[push, 0.0] / push_duration


def random_push(rng: np.random.Generator, push_min: float, push_max: float) -> np.ndarray:
    """A training push (N s, world x and y): its size uniform in [push_min, push_max], its
    direction uniform in the horizontal plane."""
    angle = rng.uniform(0.0, 2 * np.pi)
    return rng.uniform(push_min, push_max) * np.array([np.cos(angle), np.sin(angle)])


def push_wait(rng: np.random.Generator, push_interval: float) -> float:
    """s from one training push's end to the next's start: U(0.5, 1.5) x ``push_interval``."""
    return float(rng.uniform(0.5, 1.5) * push_interval)


class ZMPWalker:
    """The controller of one walk at ``physics_rate`` Hz: :meth:`reset` at a plan time, then per
    control period :meth:`update` from the measurement, and per physics step :meth:`references`
    and :meth:`advance`. The clock is the time of the last rate change plus the physics steps
    since, times the rate: at a constant rate 1, start + i / physics_rate, the bits of the
    references the walk's survival is sensitive to (docs/results.md, Soliman et al.)."""

    def __init__(
        self,
        plan: Plan,
        physics_rate: float,
        step_timing_gain: float = STEP_TIMING_GAIN,
        step_timing_dead_band: float = STEP_TIMING_DEAD_BAND,
        rate_range=RATE_RANGE,
    ):
        self.plan, self.gait, self.hz = plan, plan.gait, float(physics_rate)
        self.step_timing_gain, self.rate_range = float(step_timing_gain), tuple(map(float, rate_range))
        self.dead_band = float(step_timing_dead_band)
        self.reset(0.0)

    def reset(self, t: float) -> None:
        self.anchor, self.steps, self.rate = float(t), 0, 1.0

    @property
    def t(self) -> float:
        """s: the plan time now."""
        return self.anchor + self.rate * self.steps / self.hz  # (1.0 * n) / hz is n / hz to the bit

    def references(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The joints' position (rad), rate (rad/s, the plan's times the clock's rate) and
        feedforward torque (N m) references now."""
        q_ref, v_ref = self.plan.targets(self.t)
        return q_ref, self.rate * v_ref, self.plan.torque(self.t)

    def advance(self) -> None:
        """One physics step on."""
        self.steps += 1

    def physics_step(self, world, lo, hi, noise=0.0, force=None, targets=None) -> tuple[float, np.ndarray]:
        """The one physics step of the 3-D walk (``ExoWalk3D-v0`` and ``baselines.zmp``): the
        references now, through ``targets(q_ref, v_ref) -> (q, v)`` if given (a policy's action),
        plus the target ``noise``, clipped to the joints' ranges [lo, hi], tracked by ``world``
        (:class:`exo_envs.sim.exo3d_world.Exo3DWorld`) under the pelvis ``force`` (N or None); the
        clock one step on. Returns the step's actuator energy (J) and the position references."""
        q_ref, v_ref, tau_ff = self.references()
        if targets is not None:
            q_ref, v_ref = targets(q_ref, v_ref)
        energy = world.step(np.clip(q_ref + noise, lo, hi), v_ref, force, tau_ff)
        self.advance()
        return energy, q_ref

    def dcm_error(self, m: dict) -> float:
        """m: the lateral DCM xi = c_y + cdot_y / omega relative to the stance sole, measured (``m``
        of :meth:`exo_envs.sim.exo3d_world.Exo3DWorld.measure`), minus the generator's (its COM
        of eqs. 13-16) relative to its foothold."""
        g = self.gait
        k, _, _ = g.phase(self.t)
        ref = g.com(self.t)[1]
        xi = m["com"][1] + m["com_velocity"][1] / g.omega - m["soles"][g.stance_side(self.t)][1]
        return float(xi - (ref[0] + ref[1] / g.omega - g.foothold(k)[1]))

    def update(self, m: dict) -> None:
        """The clock's rate for the next control period, from the measurement ``m``."""
        if not self.step_timing_gain:
            return
        _, single, _ = self.gait.phase(self.t)
        towards_next = 1.0 if self.gait.stance_side(self.t) == "right" else -1.0  # the next foot's side (+y: left)
        e = towards_next * self.dcm_error(m)
        e = np.sign(e) * max(abs(e) - self.dead_band, 0.0)
        rate = 1.0 + self.step_timing_gain * e if single else 1.0
        self.anchor, self.steps, self.rate = self.t, 0, float(np.clip(rate, *self.rate_range))


def controller_plan(controller: str, hip_width: float, v_m: float, duration: float, t_s: float = 1.0) -> Plan:
    """The plan ``controller`` (of :data:`CONTROLLERS`) walks: :func:`cached_plan` with its
    ``zmp_passes``."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; valid: {', '.join(CONTROLLERS)}")
    passes = int(CONTROLLERS[controller]["zmp_passes"])
    return cached_plan(float(hip_width), float(v_m), float(duration), passes, float(t_s))

"""The analytic ZMP gait generator of Soliman et al. (section II-C/D, eqs. 12-25): the COM of a
linear inverted pendulum at constant height z_b over a ZMP that stays at the support foot
in single support (eqs. 13-14) and shifts linearly to the next foot in double support
(eqs. 15-16), with the boundary conditions (17)-(25) that make the COM acceleration
continuous at every switch; the swing foot on polynomials.

Errata, settled by derivation (DESIGN.md, Soliman et al.; ``tests/baselines/test_zmp.py`` checks
each): omega = sqrt(g / z_b); (15)-(16) in local double-support time; (18) is
p_x = (x_so + x_ts) / 2 (the printed x_ts twice jumps the COM at the SSP->DSP switch);
(25) is p_y = y_do (w coth(w t_md) + w tanh(w t_ms)) / (w coth(w t_md) + w tanh(w t_ms) -
2 / t_d); the symmetry holds with t_ms = t_s / 2, t_md = t_d / 2. The step length is not
free: the DSP's ZMP slope k_x of (20) must carry the ZMP to the next foot, S = k_x t_d
(the stride of (21) is 2 S).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81


@dataclass(frozen=True)
class ZMPGait:
    """Table I's parameters (SI units) and the COM height z_b (our choice: the lumped
    model's with its knees bent about 20 deg)."""

    v_m: float = 0.042  # mean forward COM velocity in single support (m/s)
    x_so: float = 0.0
    y_so: float = 0.00828  # COM's lateral offset at each SSP start, towards the stance foot (m)
    t_s: float = 1.0
    t_d: float = 0.18
    z_b: float = 0.885
    swing_height: float = 0.04  # m, peak lift of the swing sole
    gravity: float = GRAVITY

    @classmethod
    def for_foot_separation(cls, separation: float, **kwargs) -> "ZMPGait":
        """The gait whose single-support ZMPs are ``separation`` apart (2 p_y), y_so solved
        from (25). Legs without ankle roll keep their feet flat only under their hips, so
        the model's hip width fixes the separation: Table I's y_so = 8.28 mm gives 2 p_y =
        69 mm, hips 0.18 m apart need y_so = 21.5 mm (DESIGN.md)."""
        probe = cls(**kwargs)
        return cls(**{**kwargs, "y_so": probe.y_so * (separation / 2) / probe.p_y})

    def __post_init__(self):
        for name in ("v_m", "y_so", "t_s", "t_d", "z_b"):
            if not (np.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")

    # --- the boundary conditions (17)-(25) ----------------------------------------------
    @property
    def omega(self) -> float:
        return float(np.sqrt(self.gravity / self.z_b))

    @property
    def period(self) -> float:
        return self.t_s + self.t_d

    @property
    def half_sway(self) -> float:
        """u0 = x_ts - p_x = v_m t_s / 2: the COM behind (start) and ahead (end) of the ZMP."""
        return self.v_m * self.t_s / 2

    @property
    def x_rate(self) -> float:
        """xdot_so of (19), with t_ms = t_s / 2."""
        w = self.omega
        return self.half_sway * w / np.tanh(w * self.t_s / 2)

    @property
    def k_x(self) -> float:
        """(20): the DSP's ZMP slope; the step length is k_x t_d."""
        w = self.omega
        return self.x_rate + self.half_sway * w / np.tanh(w * self.t_d / 2)

    @property
    def step_length(self) -> float:
        return self.k_x * self.t_d

    @property
    def p_y(self) -> float:
        """(25) as derived: the support foot's lateral ZMP."""
        w = self.omega
        s = w / np.tanh(w * self.t_d / 2) + w * np.tanh(w * self.t_s / 2)
        return self.y_so * s / (s - 2 / self.t_d)

    @property
    def y_rate(self) -> float:
        """ydot_so of (22) (towards the midline at the SSP start)."""
        w = self.omega
        return w * (self.p_y - self.y_so) * np.tanh(w * self.t_s / 2)

    # --- trajectories ----------------------------------------------------------------------
    def foothold(self, k: int) -> np.ndarray:
        """The ZMP (x, y) of single support k (k = 0 on the left foot; k = -1 the right
        foot's start)."""
        side = 1.0 if k % 2 == 0 else -1.0
        return np.array([self.x_so + self.half_sway + k * self.step_length, side * self.p_y])

    def phase(self, t: float) -> tuple[int, bool, float]:
        """(step k, in single support?, time since the phase began)."""
        k = int(np.floor(t / self.period + 1e-12))
        local = t - k * self.period
        return (k, True, local) if local < self.t_s else (k, False, local - self.t_s)

    def com(self, t: float) -> np.ndarray:
        """COM position, velocity, acceleration (3, 3): rows x, y, z (eqs. 13-16)."""
        k, single, tau = self.phase(t)
        w, side = self.omega, (1.0 if k % 2 == 0 else -1.0)
        p = self.foothold(k)
        if single:  # (13)-(14) from x_so^k, y_so^k
            x0, vx0 = p[0] - self.half_sway, self.x_rate
            y0, vy0 = side * self.y_so, side * self.y_rate
            zx, zy, kx, ky = p[0], p[1], 0.0, 0.0
        else:  # (15)-(16) from the SSP's end
            x0, vx0 = p[0] + self.half_sway, self.x_rate
            y0, vy0 = side * self.y_so, -side * self.y_rate
            zx, zy, kx, ky = p[0], p[1], self.k_x, -2 * side * self.p_y / self.t_d  # (24)
        ch, sh = np.cosh(w * tau), np.sinh(w * tau)
        out = np.zeros((3, 3))
        for row, (z0, kk, s0, v0) in enumerate(((zx, kx, x0, vx0), (zy, ky, y0, vy0))):
            u0, du0 = s0 - z0, v0 - kk
            out[row] = [
                z0 + kk * tau + u0 * ch + du0 / w * sh,
                kk + u0 * w * sh + du0 * ch,
                w * w * (u0 * ch + du0 / w * sh),
            ]
        out[2, 0] = self.z_b
        return out

    def zmp(self, t: float) -> np.ndarray:
        """The reference ZMP (x, y)."""
        k, single, tau = self.phase(t)
        p = self.foothold(k)
        if single:
            return p
        return p + (self.foothold(k + 1) - p) * tau / self.t_d

    def feet(self, t: float) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Each foot's ZMP-point (sole centre) position and velocity (3,): the stance foot
        at its foothold, the swing foot from the foothold before to the one after on a
        quintic in x (zero rate and acceleration at both ends) and 16 h s^2 (1 - s)^2 in z."""
        k, single, tau = self.phase(t)
        stance = "left" if k % 2 == 0 else "right"
        swing = "right" if stance == "left" else "left"
        out = {stance: (np.r_[self.foothold(k), 0.0], np.zeros(3))}
        if not single:
            out[swing] = (np.r_[self.foothold(k + 1), 0.0], np.zeros(3))
            return out
        a, b = self.foothold(k - 1), self.foothold(k + 1)
        s = tau / self.t_s
        blend, dblend = 10 * s**3 - 15 * s**4 + 6 * s**5, (30 * s**2 - 60 * s**3 + 30 * s**4) / self.t_s
        h, dh = (
            16 * self.swing_height * s**2 * (1 - s) ** 2,
            16 * self.swing_height * (2 * s - 6 * s**2 + 4 * s**3) / self.t_s,
        )
        out[swing] = (np.r_[a + (b - a) * blend, h], np.r_[(b - a) * dblend, dh])
        return out

    def stance_side(self, t: float) -> str:
        return "left" if self.phase(t)[0] % 2 == 0 else "right"

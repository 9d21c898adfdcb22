"""The equivalent tree of the biped with its assist device (Aoustin 2015, section 2.2): eq. (3)'s
A(x), h(x, xdot), the stance-foot constraints J_r (with their drifts) and the loop
closures J_1, J_2 cut at the middle of each device upper leg (appendix, eqs. 20-25).

Every point of the tree is ``hip + sum_j U_j e(q_j) + V_j f(q_j)`` with e(q) = (-sin q,
cos q) along a link (distal to proximal, as in Aoustin & Formalskii 2017) and f(q) = (cos q, sin q) across
it, so its Jacobian is exact and cheap: d e/dq = -f, d f/dq = e, and the drift
Jdot xdot = -sum_j qdot_j^2 (U_j e_j + V_j f_j). With absolute angles the equations of
motion of the tree are ``A xdot' + h = sum of J^T forces``, A = sum m J_c^T J_c + I s s^T
and h = sum m J_c^T (Jdot_c xdot + (0, g)) over the bodies' centres c; plain numpy,
batched over leading axes, complex-safe (complex-step derivatives are exact).

Each device upper leg is two bodies in the tree (the halves either side of the cut), each
carrying half the link's mass and moment at the link's centre of mass, so that when the
cut is closed (q91 = q92, eq. 20) they are exactly the one link of Table 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .parameters import (
    N_COORDINATES,
    Q1,
    Q2,
    Q3,
    Q4,
    Q5,
    Q6,
    Q7,
    Q8,
    Q11,
    Q91,
    Q92,
    Q101,
    Q102,
    X_HIP,
    AssistParameters,
)


@dataclass(frozen=True)
class Points:
    """Points ``hip_coefficient * hip + sum_j U[:, j] e(q_j) + V[:, j] f(q_j)`` (n, 13 angles)."""

    U: np.ndarray
    V: np.ndarray
    hip: np.ndarray  # (n,) 1 for a point, 0 for a difference of points

    def position(self, x):
        q = x[..., :13]
        e = np.stack([-np.sin(q), np.cos(q)], -1)  # (..., 13, 2)
        f = np.stack([np.cos(q), np.sin(q)], -1)
        return (
            self.hip[:, None] * x[..., None, X_HIP : X_HIP + 2]
            + np.einsum("nj,...jk->...nk", self.U, e)
            + np.einsum("nj,...jk->...nk", self.V, f)
        )

    def jacobian(self, x):
        """(..., n, 2, 15): d position / dx."""
        q = x[..., :13]
        e = np.stack([-np.sin(q), np.cos(q)], -1)
        f = np.stack([np.cos(q), np.sin(q)], -1)
        dq = -np.einsum("nj,...jk->...nkj", self.U, f) + np.einsum("nj,...jk->...nkj", self.V, e)
        J = np.zeros(x.shape[:-1] + (len(self.hip), 2, N_COORDINATES), dtype=np.result_type(x, float))
        J[..., :13] = dq
        J[..., 0, X_HIP] = self.hip
        J[..., 1, X_HIP + 1] = self.hip
        return J

    def drift(self, x, xdot):
        """(..., n, 2): Jdot xdot."""
        q, w2 = x[..., :13], xdot[..., :13] ** 2
        e = np.stack([-np.sin(q), np.cos(q)], -1)
        f = np.stack([np.cos(q), np.sin(q)], -1)
        return -(np.einsum("nj,...jk,...j->...nk", self.U, e, w2) + np.einsum("nj,...jk,...j->...nk", self.V, f, w2))


def _lever(*terms):
    """Coefficients (U, V) of a sum of ``(angle, u, v)`` terms u e(q_angle) + v f(q_angle)."""
    U, V = np.zeros(13), np.zeros(13)
    for k, u, v in terms:
        U[k] += u
        V[k] += v
    return U, V


@dataclass(frozen=True)
class AssistTree:
    """The constant coefficients of the tree for one :class:`AssistParameters`."""

    params: AssistParameters
    centres: Points  # centres of mass of the bodies
    masses: np.ndarray
    inertias: np.ndarray
    body_angle: np.ndarray  # the angle index each body rotates with
    landmarks: dict  # name -> Points row index in `marks`
    marks: Points
    loops: Points  # the two cut-point gaps C' - C'' (eqs. 20-21), rows (loop 1, loop 2)

    @classmethod
    def from_parameters(cls, p: AssistParameters) -> "AssistTree":
        ls, lt, sT, l3 = p.shin.length, p.thigh.length, p.trunk.com, p.seat.length
        upper, lower = p.device_legs()
        l1, l2, s1, s2 = upper.length, lower.length, upper.com, lower.com
        H, foot = p.foot.ankle_height, p.foot

        def leg(thigh, shin, sole, dev_lower, dev_half_low, dev_half_up):
            """Levers from the hip of one leg's points and centres."""
            knee = [(thigh, -lt, 0.0)]
            ankle = knee + [(shin, -ls, 0.0)]
            sole_pt = ankle + [(sole, -H, 0.0)]
            device_knee = ankle + [(dev_lower, l2, 0.0)]
            seat_joint = [(Q5, -l3, 0.0)]
            cut_up = seat_joint + [(dev_half_up, -l1 / 2, 0.0)]  # C' (seat side)
            cut_low = device_knee + [(dev_half_low, l1 / 2, 0.0)]  # C'' (shoe side)
            centres = {
                "thigh": ([(thigh, -p.thigh.com, 0.0)], p.thigh.mass, p.thigh.inertia, thigh),
                "shin": (knee + [(shin, -p.shin.com, 0.0)], p.shin.mass, p.shin.inertia, shin),
                "foot": (ankle + [(sole, foot.com_height - H, foot.com_forward)], foot.mass, foot.inertia, sole),
                "lower_leg": (ankle + [(dev_lower, l2 - s2, 0.0)], lower.mass, lower.inertia, dev_lower),
                "upper_leg_low": (
                    device_knee + [(dev_half_low, l1 - s1, 0.0)],
                    upper.mass / 2,
                    upper.inertia / 2,
                    dev_half_low,
                ),
                "upper_leg_up": (
                    seat_joint + [(dev_half_up, -s1, 0.0)],
                    upper.mass / 2,
                    upper.inertia / 2,
                    dev_half_up,
                ),
            }
            marks = {
                "knee": knee,
                "ankle": ankle,
                "sole": sole_pt,
                "heel": sole_pt + [(sole, 0.0, -foot.heel)],
                "toe": sole_pt + [(sole, 0.0, foot.toe)],
                "device_knee": device_knee,
                "seat_joint": seat_joint,
                "cut": cut_up,
            }
            gap = cut_up + [(k, -u, -v) for k, u, v in cut_low]
            return centres, marks, gap

        c1, m1, gap1 = leg(Q2, Q1, Q6, Q8, Q91, Q92)
        c2, m2, gap2 = leg(Q3, Q4, Q7, Q11, Q101, Q102)
        centres = [
            c for c in (*[(f"stance_{k}", *v) for k, v in c1.items()], *[(f"swing_{k}", *v) for k, v in c2.items()])
        ]
        centres.append(("trunk", [(Q5, sT, 0.0)], p.trunk.mass, p.trunk.inertia, Q5))
        centres.append(("seat", [(Q5, -(l3 - p.seat.com), 0.0)], p.seat.mass, p.seat.inertia, Q5))
        lev = [_lever(*c[1]) for c in centres]
        marks = {"hip": []} | {f"stance_{k}": v for k, v in m1.items()} | {f"swing_{k}": v for k, v in m2.items()}
        marks["head"] = [(Q5, p.trunk.length, 0.0)]
        mlev = [_lever(*v) for v in marks.values()]
        glev = [_lever(*g) for g in (gap1, gap2)]
        return cls(
            params=p,
            centres=Points(np.array([u for u, _ in lev]), np.array([v for _, v in lev]), np.ones(len(lev))),
            masses=np.array([c[2] for c in centres]),
            inertias=np.array([c[3] for c in centres]),
            body_angle=np.array([c[4] for c in centres]),
            landmarks={name: i for i, name in enumerate(marks)},
            marks=Points(np.array([u for u, _ in mlev]), np.array([v for _, v in mlev]), np.ones(len(mlev))),
            loops=Points(np.array([u for u, _ in glev]), np.array([v for _, v in glev]), np.zeros(2)),
        )

    @property
    def body_names(self) -> tuple[str, ...]:
        return (
            "stance_thigh",
            "stance_shin",
            "stance_foot",
            "stance_lower_leg",
            "stance_upper_leg_low",
            "stance_upper_leg_up",
            "swing_thigh",
            "swing_shin",
            "swing_foot",
            "swing_lower_leg",
            "swing_upper_leg_low",
            "swing_upper_leg_up",
            "trunk",
            "seat",
        )

    # --- eq. (3) -------------------------------------------------------------------------
    def mass_matrix(self, x):
        """A(x) of eq. (3), (..., 15, 15)."""
        return self._mass_matrix(self.centres.jacobian(x))

    def _mass_matrix(self, Jc):
        rot = np.zeros(N_COORDINATES)
        np.add.at(rot, self.body_angle, self.inertias)  # the trunk and the seat share q5
        return np.einsum("b,...bki,...bkj->...ij", self.masses, Jc, Jc) + np.diag(rot)

    def terms(self, x, xdot):
        """A(x) and h(x, xdot) of eq. (3): h is the centrifugal and gravity terms (absolute
        angles: no Coriolis cross terms), (..., 15, 15) and (..., 15)."""
        Jc = self.centres.jacobian(x)
        acc = self.centres.drift(x, xdot)
        acc[..., 1] += self.params.gravity
        return self._mass_matrix(Jc), np.einsum("b,...bki,...bk->...i", self.masses, Jc, acc)

    def energy(self, x, xdot):
        """Kinetic plus potential energy (J)."""
        A = self.mass_matrix(x)
        y = self.centres.position(x)[..., 1]
        return 0.5 * np.einsum("...i,...ij,...j->...", xdot, A, xdot) + self.params.gravity * (y @ self.masses)

    # --- constraints ---------------------------------------------------------------------
    def point(self, x, name: str):
        return self.marks.position(x)[..., self.landmarks[name], :]

    def foot_constraint(self, x, xdot, leg: int):
        """J_r (3 x 15) of a flat foot (its sole under the ankle fixed and its angle; the
        reaction (r, m_z) is the force at that sole point and the couple) and its drift."""
        i = self.landmarks["stance_sole" if leg == 1 else "swing_sole"]
        J = np.zeros(x.shape[:-1] + (3, N_COORDINATES), dtype=np.result_type(x, float))
        J[..., :2, :] = self.marks.jacobian(x)[..., i, :, :]
        J[..., 2, Q6 if leg == 1 else Q7] = 1.0
        drift = np.zeros(x.shape[:-1] + (3,), dtype=np.result_type(x, xdot, float))
        drift[..., :2] = self.marks.drift(x, xdot)[..., i, :]
        return J, drift

    def loop_constraints(self, x, xdot):
        """J_1, J_2 stacked (6 x 15, eqs. 22-23: the cut points' gap and q91 - q92, q101 -
        q102) and the drifts Jdot xdot (eqs. 24-25)."""
        Jg = self.loops.jacobian(x)  # (..., 2, 2, 15)
        J = np.zeros(x.shape[:-1] + (6, N_COORDINATES), dtype=np.result_type(x, float))
        J[..., 0:2, :], J[..., 3:5, :] = Jg[..., 0, :, :], Jg[..., 1, :, :]
        J[..., 2, Q91], J[..., 2, Q92] = 1.0, -1.0
        J[..., 5, Q101], J[..., 5, Q102] = 1.0, -1.0
        dg = self.loops.drift(x, xdot)
        drift = np.zeros(x.shape[:-1] + (6,), dtype=np.result_type(x, xdot, float))
        drift[..., 0:2], drift[..., 3:5] = dg[..., 0, :], dg[..., 1, :]
        return J, drift

    def loop_residuals(self, x):
        """The closure errors of eqs. (20)-(21): gaps (m) and q91 - q92, q101 - q102 (rad)."""
        g = self.loops.position(x)
        return np.concatenate(
            [
                g[..., 0, :],
                x[..., Q91 : Q91 + 1] - x[..., Q92 : Q92 + 1],
                g[..., 1, :],
                x[..., Q101 : Q101 + 1] - x[..., Q102 : Q102 + 1],
            ],
            -1,
        )


def close_device_leg(tree: AssistTree, x: np.ndarray, leg: int, knee_forward: bool = True) -> np.ndarray:
    """x with the device leg ``leg`` (1 stance, 2 swing) closed onto the human leg: the
    two-link device leg from the shoe's ankle to the seat joint, its knee ahead (eqs. 20-21
    solved exactly; the cut halves aligned)."""
    x = np.array(x, dtype=float)
    upper, lower = tree.params.device_legs()
    side = "stance" if leg == 1 else "swing"
    ankle, seat = tree.point(x, f"{side}_ankle"), tree.point(x, f"{side}_seat_joint")
    d = seat - ankle
    r = np.hypot(*d)
    l1, l2 = upper.length, lower.length
    if not abs(l1 - l2) < r < l1 + l2:
        raise ValueError(f"the device leg ({l1:.3f} + {l2:.3f} m) cannot reach its seat joint {r:.3f} m away")
    # angle at the ankle between the ankle-seat line and the lower leg (law of cosines)
    a = np.arccos((l2**2 + r**2 - l1**2) / (2 * l2 * r))
    base = np.arctan2(-d[0], d[1])  # absolute angle of the ankle->seat line (e convention)
    q_lower = base - a if knee_forward else base + a
    knee = ankle + l2 * np.array([-np.sin(q_lower), np.cos(q_lower)])
    u = seat - knee
    q_upper = np.arctan2(-u[0], u[1])
    lo, cut_low, cut_up = (Q8, Q91, Q92) if leg == 1 else (Q11, Q101, Q102)
    x[lo], x[cut_low], x[cut_up] = q_lower, q_upper, q_upper
    return x

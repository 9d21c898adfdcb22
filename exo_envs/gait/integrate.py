"""Fixed-step explicit Runge-Kutta integration (Dormand-Prince 8(5,3) stages, used at a
fixed step). A fixed step keeps the discrete flow an analytic function of the initial
state, so complex-step derivatives through it are the exact discrete variational
equations; at 5 ms the global error of a step is about 2e-9 rad for the biped alone (its free
stance knee is an unstable mode that amplifies truncation errors) and 1e-12 rad with the
braked knee (``tests/baselines``)."""

from __future__ import annotations

import numpy as np

_SQRT6 = np.sqrt(6.0)
_C = np.array(
    [
        0.0,
        (6 - _SQRT6) / 67.5,
        (6 - _SQRT6) / 45,
        (6 - _SQRT6) / 30,
        (6 + _SQRT6) / 30,
        1 / 3,
        1 / 4,
        4 / 13,
        127 / 195,
        3 / 5,
        6 / 7,
        1.0,
    ]
)
"""Nodes c of the 12 stages of Dormand and Prince's 8th-order solution (Hairer, Norsett & Wanner,
*Solving Ordinary Differential Equations I*, 2nd ed., Sect. II.10, code DOP853)."""
_A_ROWS = (
    {},
    {0: 0.05260015195876773},
    {0: 0.0197250569845379, 1: 0.0591751709536137},
    {0: 0.02958758547680685, 2: 0.08876275643042054},
    {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    {
        0: 0.03709200011850479,
        3: 0.17038392571223998,
        4: 0.10726203044637328,
        5: -0.015319437748624402,
        6: 0.008273789163814023,
    },
    {
        0: 0.6241109587160757,
        3: -3.3608926294469414,
        4: -0.868219346841726,
        5: 27.59209969944671,
        6: 20.154067550477894,
        7: -43.48988418106996,
    },
    {
        0: 0.47766253643826434,
        3: -2.4881146199716677,
        4: -0.590290826836843,
        5: 21.230051448181193,
        6: 15.279233632882423,
        7: -33.28821096898486,
        8: -0.020331201708508627,
    },
    {
        0: -0.9371424300859873,
        3: 5.186372428844064,
        4: 1.0914373489967295,
        5: -8.149787010746927,
        6: -18.52006565999696,
        7: 22.739487099350505,
        8: 2.4936055526796523,
        9: -3.0467644718982196,
    },
    {
        0: 2.273310147516538,
        3: -10.53449546673725,
        4: -2.0008720582248625,
        5: -17.9589318631188,
        6: 27.94888452941996,
        7: -2.8589982771350235,
        8: -8.87285693353063,
        9: 12.360567175794303,
        10: 0.6433927460157636,
    },
)
"""Non-zero entries a_ij (j < i) of each stage row of the same method (17 significant digits)."""
_B_NONZERO = {
    0: 0.054293734116568765,
    5: 4.450312892752409,
    6: 1.8915178993145003,
    7: -5.801203960010585,
    8: 0.3111643669578199,
    9: -0.1521609496625161,
    10: 0.20136540080403034,
    11: 0.04471061572777259,
}
"""Non-zero weights b_j of the 8th-order solution."""
_STAGES = len(_C)
_A = np.zeros((_STAGES, _STAGES))
for _i, _row in enumerate(_A_ROWS):
    _A[_i, list(_row)] = list(_row.values())
_B = np.zeros(_STAGES)
_B[list(_B_NONZERO)] = list(_B_NONZERO.values())
TABLEAU = (_A, _B, _C)
"""Butcher tableau (A, b, c) of the 12 stages (the order conditions are tested in
``tests/gait/test_integrate.py``)."""

MAX_STEP = 0.005
"""Default largest step (s)."""
BRAKED_STEP = 0.02
"""Largest step (s) of Aoustin & Formalskii 2017's BVP and exact engine with the stance knee braked (one grid,
so the env's flow is the solver's). The nominal passive step on it against a 1.25 ms grid
(``python -m benchmarks.integration_grid``): the end state within 4.6e-9 rad (1.4e-11 at 10
ms, 5.7e-14 at 5 ms), the touchdown instant within 5e-11 s, W_ss within 1.2e-3 J of 302 J
(7.2e-5 J at 5 ms: the |.| of eq. (31) has kinks that no order of the integrator removes), at
a quarter of the cost of 5 ms. The biped alone's free stance knee is unstable: at 10 ms its
step already ends 4.3e-7 rad off an adaptive DOP853's, so it keeps :data:`MAX_STEP`."""


def ballistic_step(knee_locked: bool) -> float:
    """The largest integration step of Aoustin & Formalskii 2017's single support (BVP and exact engine)."""
    return BRAKED_STEP if knee_locked else MAX_STEP


def n_steps(duration: float, max_step: float = MAX_STEP) -> int:
    return max(1, int(np.ceil(duration / max_step - 1e-9)))


def integrate(rate, s0: np.ndarray, duration: float, steps: int, record: bool = False):
    """Integrate ds/dt = rate(t, s) from t = 0 over ``duration`` in ``steps`` equal steps.

    ``s0`` may carry leading batch axes and be complex. Returns the final state, or with
    ``record`` the times (steps + 1,) and states (steps + 1, ...) at the step points.
    """
    h = duration / steps
    s = np.asarray(s0)
    states = [s] if record else None
    for i in range(steps):
        t = i * h
        k = []
        for j in range(_STAGES):
            sj = s + h * sum(_A[j, l] * k[l] for l in range(j)) if j else s
            k.append(rate(t + _C[j] * h, sj))
        s = s + h * sum(_B[j] * k[j] for j in range(_STAGES))
        if record:
            states.append(s)
    if record:
        return np.linspace(0.0, duration, steps + 1), np.stack(states)
    return s

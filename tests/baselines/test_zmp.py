"""Soliman et al.'s ZMP gait generator (eqs. 12-25), its errata settled by derivation, the
underactuated legs' kinematics and the walk's command line."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import null_space

from baselines.zmp.__main__ import main
from exo_envs.gait.prioritised_ik import PrioritisedIK
from exo_envs.gait.zmp import ZMPGait

GAIT = ZMPGait()  # Table I
T = np.linspace(0.0, 5.0, 5001)


def test_table_1_defaults_and_omega_is_sqrt_g_over_z():
    assert (GAIT.v_m, GAIT.y_so, GAIT.t_s, GAIT.t_d) == (0.042, 0.00828, 1.0, 0.18)
    assert GAIT.omega == pytest.approx(np.sqrt(9.81 / GAIT.z_b))  # not sqrt(z_b / g)


def test_the_com_obeys_eq_12_over_the_reference_zmp():
    """x_zmp = x_b - xddot_b z_b / g, y likewise, in every phase."""
    for t in T:
        c, z = GAIT.com(t), GAIT.zmp(t)
        assert c[:2, 0] - c[:2, 2] * GAIT.z_b / GAIT.gravity == pytest.approx(z, abs=1e-12)


@pytest.mark.parametrize("k", range(4))
def test_position_velocity_and_acceleration_are_continuous_at_every_switch(k):
    """(17)-(25) with (18) read p_x = (x_so + x_ts) / 2: no jump at SSP->DSP or DSP->SSP."""
    for switch in (k * GAIT.period + GAIT.t_s, (k + 1) * GAIT.period):
        before, after = GAIT.com(switch - 1e-9), GAIT.com(switch + 1e-9)
        assert np.abs(before - after)[:2].max() < 1e-6


def test_the_symmetry_features_of_figs_4_5():
    """y velocity zero at mid-SSP (it bounces back), y and the x acceleration cross zero at
    mid-DSP, the SSP's mean x velocity is v_m, one step is k_x t_d."""
    k = 2
    mid_ssp = k * GAIT.period + GAIT.t_s / 2
    mid_dsp = k * GAIT.period + GAIT.t_s + GAIT.t_d / 2
    assert GAIT.com(mid_ssp)[1, 1] == pytest.approx(0.0, abs=1e-12)
    assert GAIT.com(mid_dsp)[1, 0] == pytest.approx(0.0, abs=1e-12)
    assert GAIT.com(mid_dsp)[0, 2] == pytest.approx(0.0, abs=1e-12)
    start, end = GAIT.com(k * GAIT.period), GAIT.com(k * GAIT.period + GAIT.t_s - 1e-12)
    assert (end[0, 0] - start[0, 0]) / GAIT.t_s == pytest.approx(GAIT.v_m, rel=1e-9)
    assert GAIT.foothold(k + 1)[0] - GAIT.foothold(k)[0] == pytest.approx(GAIT.k_x * GAIT.t_d)


def test_eq_25_as_derived_makes_the_lateral_motion_periodic():
    """With p_y of (25) (corrected), the COM leaves the DSP at -y_so with -ydot of the SSP's
    start: the next SSP mirrors the last one exactly."""
    end = GAIT.com(GAIT.period - 1e-12)
    assert end[1, 0] == pytest.approx(-GAIT.y_so, abs=1e-9)
    assert end[1, 1] == pytest.approx(-GAIT.y_rate, abs=1e-9)
    assert GAIT.p_y == pytest.approx(0.035, abs=1e-3)  # the ZMP footprints only 70 mm apart


def test_for_foot_separation_places_the_zmps_under_the_hips():
    g = ZMPGait.for_foot_separation(0.18)
    assert 2 * g.p_y == pytest.approx(0.18)


def test_swing_foot_lifts_and_lands_with_zero_rate():
    feet = GAIT.feet(0.5)
    assert feet["right"][0][2] == pytest.approx(GAIT.swing_height)
    for t in (1e-9, GAIT.t_s - 1e-9):
        assert np.abs(GAIT.feet(t)["right"][1]).max() < 1e-6


def test_bad_input():
    with pytest.raises(ValueError, match="t_d"):
        ZMPGait(t_d=-1.0)
    with pytest.raises(ValueError, match="y_so"):
        ZMPGait(y_so=0.0)


def test_four_dof_legs_lock_the_lateral_com_in_double_support():
    """Both soles flat leave 2 of the 14 rates; along them the COM cannot move sideways (its
    y Jacobian is under 5 % of its x one): the lateral ZMP transfer of (16) cannot be
    tracked with flat feet (docs/results.md, Soliman et al.)."""
    ik = PrioritisedIK()
    g = ZMPGait.for_foot_separation(ik.params.hip_width)
    off = ik.sole_centre_offset()
    q = ik.posture(g.com(0.0)[:, 0], np.r_[g.foothold(0), 0.0] - off, np.r_[g.foothold(-1), 0.0] - off)
    ik.update(q)
    N = null_space(np.vstack([ik.frame("left")[1], ik.frame("right")[1]]))
    Jc = pin.jacobianCenterOfMass(ik.model, ik.data, q) @ N
    assert N.shape[1] == 2
    assert np.linalg.norm(Jc[1]) < 0.05 * np.linalg.norm(Jc[0])


def test_ik_meets_the_high_level_and_holds_the_stance_foot_early_in_single_support():
    ik = PrioritisedIK()
    g = ZMPGait.for_foot_separation(ik.params.hip_width)
    off = ik.sole_centre_offset()
    stance = np.r_[g.foothold(0), 0.0] - off
    q = ik.posture(g.com(0.0)[:, 0], stance, np.r_[g.foothold(-1), 0.0] - off)
    hold = pin.SE3(np.eye(3), stance)
    for i in range(5):
        t = i * ik.T
        com, feet = g.com(t + ik.T), g.feet(t + ik.T)
        s = ik.step(q, "left", com[:, :2].T, feet["right"][0] - off, feet["right"][1], stance_pose=hold)
        q = s.q
    ik.update(q)
    assert np.linalg.norm(ik.frame("left")[0].translation - stance) < 2e-3


def test_walk_cli_writes_figures_and_report(tmp_path):
    assert main(["walk", "--out", str(tmp_path), "--duration", "0.3"]) == 0
    assert (tmp_path / "walk.md").exists() and (tmp_path / "tracking.png").exists()
    with pytest.raises(SystemExit) as exit_:  # argparse refuses the range: one line, status 2
        main(["walk", "--out", str(tmp_path), "--duration", "-1"])
    assert exit_.value.code == 2


def _table_i_ik():
    from exo_envs.gait.zmp_plan import table_i_model

    return table_i_model()


def test_table_i_hip_width_gives_table_i_y_so():
    assert _table_i_ik()[1].y_so == pytest.approx(GAIT.y_so, rel=2e-3)


def test_the_low_level_never_degrades_the_high_one(monkeypatch):
    """Eq. (9): the low level acts in the high level's null space. The same step with the low
    level switched off meets the high level exactly as well (round-off), while the low level
    does reduce its own residual."""
    ik, g = _table_i_ik()
    off = ik.sole_centre_offset()
    q = ik.posture(g.com(0.0)[:, 0], np.r_[g.foothold(0), 0.0] - off, np.r_[g.foothold(-1), 0.0] - off)
    t = 0.3
    args = (q, "left", g.com(t)[:, :2].T, g.feet(t)["right"][0] - off, g.feet(t)["right"][1])
    full = ik.step(*args)
    monkeypatch.setattr(ik, "_low_level", lambda q, N, z1, P1, J2, X2: np.zeros(8))
    high_only = ik.step(*args)
    assert abs(full.high_residual - high_only.high_residual) < 1e-9
    assert full.low_residual < high_only.low_residual


def test_ik_joint_trajectories_are_smooth():
    """The damped low level (LOW_DAMPING): no sample-to-sample jumps (undamped: 1,549 rad/s^2)."""
    from exo_envs.gait.zmp_plan import plan_walk

    ik, g = _table_i_ik()
    plan = plan_walk(g, ik, 2.5)
    acc = np.abs(np.diff(plan.q[:, 7:], 2, axis=0)).max() / ik.T**2
    assert acc < 150.0, acc


def test_pinocchio_and_pybullet_agree_on_the_soles_and_the_com():
    """The URDF loaded by both: sole frames and the centre of mass at a random configuration."""
    import os
    import tempfile

    from exo_envs.model.exo3d import exo3d_urdf
    from exo_envs.sim.bullet import quiet

    with quiet(2):
        import pybullet as p
        from pybullet_utils import bullet_client
    ik, _ = _table_i_ik()
    rng = np.random.default_rng(0)
    q = pin.neutral(ik.model)
    q[:3] = [0.1, -0.2, 0.9]
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(*rng.uniform(-0.3, 0.3, 3))).coeffs()
    q[7:] = rng.uniform(ik.lo, ik.hi)
    ik.update(q)
    with quiet(1):
        c = bullet_client.BulletClient(connection_mode=p.DIRECT)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "exo3d.urdf")
            with open(path, "w") as f:
                f.write(exo3d_urdf(ik.params))
            body = c.loadURDF(path, flags=p.URDF_USE_INERTIA_FROM_FILE)
        R = ik.data.oMi[1].rotation
        c.resetBasePositionAndOrientation(body, q[:3] + R @ [0, 0, ik.params.segments["upper_body"].com], q[3:7])
        names = [c.getJointInfo(body, j)[1].decode() for j in range(c.getNumJoints(body))]
        for j in range(2, ik.model.njoints):
            c.resetJointState(body, names.index(ik.model.names[j]), q[5 + j])
        links = {c.getJointInfo(body, j)[12].decode(): j for j in range(c.getNumJoints(body))}
        for side in ("left", "right"):
            pb = np.array(c.getLinkState(body, links[f"{side}_sole"], computeForwardKinematics=1)[4])
            np.testing.assert_allclose(pb, ik.frame(side)[0].translation, atol=1e-9)
        masses = [c.getDynamicsInfo(body, j)[0] for j in range(-1, c.getNumJoints(body))]
        centres = [c.getBasePositionAndOrientation(body)[0]] + [
            c.getLinkState(body, j, computeForwardKinematics=1)[0] for j in range(c.getNumJoints(body))
        ]
        com = np.sum(np.array(masses)[:, None] * np.array(centres), axis=0) / np.sum(masses)
        np.testing.assert_allclose(com, ik.com(q), atol=1e-9)
    finally:
        c.disconnect()


@pytest.mark.parametrize("start", [0.3, 0.5, 0.7])
def test_pybullet_walk_with_table_i_geometry_keeps_the_zmp_in_the_polygon(start):
    """From three instants of the first single support, 3 s of walking (2.5 steps): no fall,
    the measured ZMP never outside the support polygon (1 mm: the CoP's resolution on the
    polygon's edge), and off the edges but in the single supports' first 0.2 s. (With
    PyBullet's rigid contact instead of the damped soles the ZMP sat on an edge 41-60 % of
    that time, and the 10 s walks from 0.3 and 0.7 fell at 6.8 and 9.0 s.)"""
    from baselines.zmp.walk import simulate
    from exo_envs.gait.zmp_plan import plan_walk

    ik, g = _table_i_ik()
    walk = simulate(plan_walk(g, ik, 3.5), ik, start=start)
    assert not walk.fell and walk.t[-1] == pytest.approx(3.5)
    assert np.abs(walk.torso_roll).max() < 14.1  # the paper's amplitude
    assert walk.tracking_error.max() < 0.01
    assert walk.min_margin() > -1e-3
    later = np.array([g.phase(t)[2] >= 0.2 for t in walk.t])
    assert walk.edge_fraction(later) < 0.05


@pytest.mark.parametrize("device", ["none", "passive"])
def test_planar_zmp_gait_on_the_passive_paper_s_biped_balances_energy(device):
    """Soliman et al.'s sagittal gait on Aoustin & Formalskii 2017's biped: the step is L, the stance foot pushes, and
    the inverse dynamics' joint power is the rate of the biped's total energy (eq. 2)."""
    from baselines.zmp.planar import SAMPLE, planar_zmp_step
    from exo_envs.model.chain import PlanarChain
    from exo_envs.model.coordinates import joint_variables
    from exo_envs.model.parameters import build_model

    step = planar_zmp_step(device)
    chain = PlanarChain.from_model(build_model(device))
    xd = np.gradient(step.x, SAMPLE, axis=0)
    energy = chain.kinetic_energy(step.x, xd) + chain.potential_energy(step.x)
    power = np.sum(step.torques * joint_variables(xd), axis=1)
    assert np.abs(np.gradient(energy, SAMPLE) - power)[2:-2].max() < 1e-3 * np.abs(power).max()
    assert step.reactions[:, 1].min() > 0 and step.W > 0
    assert step.x[-1, 5] - step.x[0, 5] == pytest.approx(0.5, abs=0.05)  # the hip advances about a step


def test_a_pelvis_push_in_the_air_changes_the_momentum_by_its_impulse():
    """Momentum balance: lifted clear of the ground, the robot's total linear momentum changes by
    the push's impulse sideways and forwards (gravity acts along z only; the motors are internal)."""
    from exo_envs.gait.zmp_plan import START, TABLE_I_HIP_WIDTH, cached_plan
    from exo_envs.sim.exo3d_world import Exo3DWorld
    from exo_envs.task.zmp_walk import Perturbation

    ik, _ = _table_i_ik()
    plan = cached_plan(TABLE_I_HIP_WIDTH, 0.042, START + 0.1)
    world = Exo3DWorld(ik.params, ik.model)
    c = world.client
    links = range(c.getNumJoints(world.body))
    mass = [c.getDynamicsInfo(world.body, j)[0] for j in (-1, *links)]

    def momentum():
        v = [c.getBaseVelocity(world.body)[0]] + [
            c.getLinkState(world.body, j, computeLinkVelocity=1)[6] for j in links
        ]
        return sum(m * np.array(vj) for m, vj in zip(mass, v))

    q = plan.q[0].copy()
    q[2] += 1.0  # a metre up: no contact for the 0.1 s
    world.reset(q, np.zeros(14))
    push = Perturbation(push=(3.0, -5.0), push_at=0.0, push_duration=0.1)
    before = momentum()
    for i in range(100):  # 0.1 s at 1 kHz
        world.step(q[7:], np.zeros(8), push.force(i / 1000.0))
    change = momentum() - before
    assert push.force(0.1) is None and push.force(0.0) == pytest.approx([30.0, -50.0, 0.0])
    # PyBullet's default linear damping (0.04 1/s on every body) takes about 0.2 % over the 0.1 s
    np.testing.assert_allclose(change[:2], [3.0, -5.0], rtol=4e-3)
    assert change[2] == pytest.approx(-sum(mass) * 9.81 * 0.1, rel=4e-3)
    world.close()

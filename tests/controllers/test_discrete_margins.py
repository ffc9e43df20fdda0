"""Every margin of the PD design on the exact discrete loop (discrete_loop): the loop goes
unstable exactly at the reported gain and delay margins, checked on an independent
sampled-data model; a design missing a bound is refused naming what to change."""

import re

import numpy as np
import pytest
from scipy.linalg import expm

from arm_dynamics_pkg import load_arm
from controllers_pkg.arm_terms import gravity_stiffness
from controllers_pkg.laws import make_law
from controllers_pkg.pd_design import DesignError, design_for_margins, exact_margins
from shipsim_common.parameter_spec import ParameterError

DT = 0.01
TARGETS = [(0.0, 0.3, 0.2), (1.0, -0.8, 1.0), (0.0, 0.7, -1.2)]


def _hold(a_c, b_c, duration):
    """(Φ, Γ) of ẋ = A x + B u over `duration` with u constant."""
    n, m = a_c.shape[0], b_c.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a_c, b_c
    step = expm(block * duration)
    return step[:n, :n], step[:n, n:]


def sampled_radius(mass, stiffness, gains, scale=None, extra_delay=0.0, delayed=None):
    """Spectral radius of the sampled-data loop built from scratch: the continuous arm
    M q'' + K_g q = u, u_k = −(Kp q_k + Kd v_k) (each joint's row times `scale`), held from
    t_{k+1} (one step of computation delay); the joints in `delayed` (all when None) get a
    further `extra_delay` [s] (any fraction of a step: the hold interval is split)."""
    n = len(mass)
    scale = np.ones(n) if scale is None else np.asarray(scale)
    delayed = range(n) if delayed is None else delayed
    inverse = np.linalg.inv(mass)
    a_c = np.block([[np.zeros((n, n)), np.eye(n)], [-inverse @ stiffness, np.zeros((n, n))]])
    b_c = np.vstack([np.zeros((n, n)), inverse])
    whole, fraction = divmod(extra_delay / DT, 1.0)
    whole = int(whole)
    depth = whole + 2  # commands kept: u_{k−1} … u_{k−depth}
    phi, gamma = _hold(a_c, b_c, DT)
    # Over [t_k, t_k + f T) a delayed joint sees u_{k−whole−2}, then u_{k−whole−1}.
    phi_late, gamma_late = _hold(a_c, b_c, (1 - fraction) * DT)
    _, gamma_early = _hold(a_c, b_c, fraction * DT)
    gamma_early = phi_late @ gamma_early
    size = 2 * n + n * depth
    closed = np.zeros((size, size))
    closed[: 2 * n, : 2 * n] = phi
    select = np.zeros(n)
    select[list(delayed)] = 1.0
    for j in range(n):
        column = slice(2 * n, 2 * n + 1)  # placeholder
        if select[j]:
            late, early = whole + 1, whole + 2  # index of u_{k−late} in the buffer (1-based)
            closed[: 2 * n, 2 * n + (late - 1) * n + j] += gamma_late[:, j]
            closed[: 2 * n, 2 * n + (early - 1) * n + j] += gamma_early[:, j]
        else:
            closed[: 2 * n, 2 * n + j] += gamma[:, j]
        del column
    feedback = -scale[:, None] * np.hstack([gains.stiffness, gains.damping])
    closed[2 * n : 3 * n, : 2 * n] = feedback
    for j in range(1, depth):
        closed[2 * n + j * n : 2 * n + (j + 1) * n, 2 * n + (j - 1) * n : 2 * n + j * n] = np.eye(n)
    return max(abs(np.linalg.eigvals(closed)))


def _design(target):
    arm = load_arm({"payload_mass": 226.8})
    q = np.array(target)
    mass, stiffness = arm.mass_matrix(q), gravity_stiffness(arm, q)
    gains, joints, mimo = design_for_margins(mass, stiffness, DT, 10.0, 61.0, 10.0, with_mimo=True)
    return mass, stiffness, gains, joints, mimo


def _factor(db):
    return 10 ** (db / 20)


@pytest.mark.parametrize("target", TARGETS)
def test_each_joint_goes_unstable_exactly_at_its_upper_and_lower_gain_margins(target):
    mass, stiffness, gains, joints, _ = _design(target)
    assert sampled_radius(mass, stiffness, gains) == pytest.approx(joints[0].spectral_radius, abs=1e-9)
    unstable_open_loop = np.linalg.eigvals(-np.linalg.solve(mass, stiffness)).real.max() > 1e-6
    assert unstable_open_loop  # the gravity stiffness: shoulder and elbow loops are open-loop unstable
    for joint, margin in enumerate(joints):
        assert np.isfinite(margin.upper_gain_margin)
        for db, stable in ((margin.upper_gain_margin - 0.1, True), (margin.upper_gain_margin + 0.1, False)):
            scale = np.ones(3)
            scale[joint] = _factor(db)
            assert (sampled_radius(mass, stiffness, gains, scale) < 1.0) == stable, (joint, db)
        if np.isfinite(margin.lower_gain_margin):
            for db, stable in (
                (margin.lower_gain_margin - 0.1, True),
                (margin.lower_gain_margin + 0.1, False),
            ):
                scale = np.ones(3)
                scale[joint] = 1.0 / _factor(db)
                assert (sampled_radius(mass, stiffness, gains, scale) < 1.0) == stable, (joint, -db)
        else:  # no gain reduction destabilises it: 59 dB less is still stable
            scale = np.ones(3)
            scale[joint] = 1.0 / _factor(59.0)
            assert sampled_radius(mass, stiffness, gains, scale) < 1.0
    # The gravity stiffness makes the lower gain margin a real one on two joints.
    assert sum(np.isfinite(m.lower_gain_margin) for m in joints) >= 1


def test_the_sea_state_setpoint_margins_are_the_ones_an_independent_review_found():
    _, _, _, joints, mimo = _design(TARGETS[0])
    slew, shoulder, elbow = joints
    assert shoulder.lower_gain_margin == pytest.approx(14.4, abs=0.05)
    assert elbow.lower_gain_margin == pytest.approx(23.4, abs=0.1)
    assert slew.lower_gain_margin == np.inf
    assert shoulder.upper_gain_margin == pytest.approx(20.2, abs=0.05)
    assert shoulder.limiting(60.0, 10.0) == "phase"
    assert mimo.lower_gain_margin <= shoulder.lower_gain_margin + 0.01


@pytest.mark.parametrize("target", TARGETS)
def test_the_mimo_gain_margins_bound_the_same_change_on_every_joint(target):
    mass, stiffness, gains, _, mimo = _design(target)
    for db, stable in ((mimo.upper_gain_margin - 0.1, True), (mimo.upper_gain_margin + 0.1, False)):
        assert (sampled_radius(mass, stiffness, gains, np.full(3, _factor(db))) < 1.0) == stable
    for db, stable in ((mimo.lower_gain_margin - 0.1, True), (mimo.lower_gain_margin + 0.1, False)):
        assert (sampled_radius(mass, stiffness, gains, np.full(3, 1 / _factor(db))) < 1.0) == stable


@pytest.mark.parametrize("target", TARGETS[:2])
def test_a_delay_sweep_brackets_each_joints_delay_margin(target):
    mass, stiffness, gains, joints, mimo = _design(target)
    for joint, margin in enumerate(joints):
        assert 0.05 < margin.delay_margin < 0.5
        # The delay margin is exact for whole steps; a fraction of a step is within 1 %.
        assert (
            sampled_radius(mass, stiffness, gains, extra_delay=0.99 * margin.delay_margin, delayed=[joint])
            < 1.0
        )
        assert (
            sampled_radius(mass, stiffness, gains, extra_delay=1.01 * margin.delay_margin, delayed=[joint])
            > 1.0
        )
    assert sampled_radius(mass, stiffness, gains, extra_delay=0.99 * mimo.delay_margin) < 1.0
    assert sampled_radius(mass, stiffness, gains, extra_delay=1.01 * mimo.delay_margin) > 1.0


def test_a_gain_margin_no_crossover_meets_at_this_dt_is_refused_with_a_dt_that_does():
    mass, stiffness, *_ = _design(TARGETS[0])
    # More phase margin lowers both gain margins (the PD has no other freedom at a crossover).
    with pytest.raises(DesignError) as refused:
        design_for_margins(mass, stiffness, 0.02, 10.0, 61.0, 15.0, phase_margin_bound=60.0)
    text = str(refused.value)
    assert text.startswith("upper gain margin 13.89 dB < the required 15 dB") and "\n" not in text
    dt, crossover = (
        float(x)
        for x in re.search(r"use dt <= ([0-9.]+) s \(with crossover_frequency ([0-9.]+)", text).groups()
    )
    gains, joints = design_for_margins(mass, stiffness, dt, crossover, 61.0, 15.0, phase_margin_bound=60.0)
    assert all(m.gain_margin >= 15.0 and m.phase_margin >= 60.0 for m in joints)


def test_a_gain_margin_no_aim_meets_is_refused_with_a_crossover_that_meets_it():
    mass, stiffness, *_ = _design(TARGETS[0])
    with pytest.raises(DesignError) as refused:
        design_for_margins(mass, stiffness, DT, 10.0, 61.0, 16.0, phase_margin_bound=60.0)
    text = str(refused.value)
    assert "lower gain margin 14.37 dB < the required 16 dB" in text and "\n" not in text
    assert refused.value.parameter == "crossover_frequency"
    suggested = float(re.search(r"\(e\.g\. ([0-9.]+)\)", text).group(1))
    _, joints = design_for_margins(mass, stiffness, DT, suggested, 61.0, 16.0, phase_margin_bound=60.0)
    assert min(min(m.upper_gain_margin, m.lower_gain_margin) for m in joints) >= 16.0


def test_a_law_whose_design_misses_a_bound_does_not_start():
    arm = load_arm({"payload_mass": 226.8})
    law = make_law("pd", {"gain_margin": 16.0}, arm)
    with pytest.raises(ValueError, match="crossover_frequency"):
        law.set_target(np.array(TARGETS[0]))
    with pytest.raises(ParameterError) as refused:
        make_law("pd", {"gain_margin": 25.0}, arm)  # not even the decoupled loop has 25 dB
    text = str(refused.value)
    assert refused.value.name == "crossover_frequency" and "\n" not in text
    suggested = float(re.search(r"\(e\.g\. ([0-9.]+)\)", text).group(1))
    assert suggested < 10.0  # a lower crossover has less delay phase at the phase crossover
    make_law("pd", {"gain_margin": 25.0, "crossover_frequency": suggested}, arm)


def test_exact_margins_of_delay_zero_are_the_simulated_loops():
    mass, stiffness, gains, _, _ = _design(TARGETS[0])
    joints, _ = exact_margins(gains, mass, stiffness, DT, delay_steps=0)
    # Without the computation delay the loop has 5-6 deg more phase margin than designed.
    assert 66.0 < min(m.phase_margin for m in joints) < 67.0

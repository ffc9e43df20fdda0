"""PD design (`pd`): gains from the linearised arm, margins with the
sample-and-hold delay, the design command."""

import re
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from arm_dynamics_pkg import load_arm
from controllers_pkg.arm_terms import gravity_stiffness, gravity_torque
from controllers_pkg.laws import make_law, resolve_law_parameters
from controllers_pkg.pd_design import (
    DesignError,
    controller_response,
    design_for_margins,
    design_pd,
    joint_margins,
    loop_delay,
)
from controllers_pkg.setpoint_linearisation import DRIFT_ALLOWANCE, REDESIGN_DISTANCE, SetpointLinearisation
from shipsim_common.parameter_spec import ParameterError

DT = 0.01


def sampled_closed_loop_radius(mass, stiffness, kp, kd, dt):
    """Spectral radius of the exact sampled-data loop: the continuous arm M q'' + K_g q = u
    under a zero-order hold, u computed from the state one step earlier (the computation
    delay), u = -Kp q - Kd v. An independent model of the delays the design approximates."""
    n = len(mass)
    inverse = np.linalg.inv(mass)
    continuous = np.block(
        [
            [np.zeros((n, n)), np.eye(n), np.zeros((n, n))],
            [-inverse @ stiffness, np.zeros((n, n)), inverse],
            [np.zeros((n, 3 * n))],
        ]
    )
    step = expm(continuous * dt)  # [q, v, u] over one hold interval, u constant
    a, b = step[: 2 * n, : 2 * n], step[: 2 * n, 2 * n :]
    closed = np.block([[a, b], [-np.hstack([kp, kd]), np.zeros((n, n))]])
    return max(abs(np.linalg.eigvals(closed)))


def test_siso_margins_match_the_closed_form_of_a_delayed_pd_on_a_double_integrator():
    mass = np.array([[250.0]])
    gains = design_pd(mass, np.zeros((1, 1)), DT, 10.0, 60.0)
    [margin] = joint_margins(gains, mass, np.zeros((1, 1)), DT)
    a, d, tau = gains.rate_stiffness, gains.rate_damping, loop_delay(DT)
    # L(jw) = (a + j d w) e^{-j w tau} / (-w^2): |L(10)| = 1 by construction, phase crossover where atan(dw/a) = w tau.
    assert np.hypot(a, d * 10.0) / 100.0 == pytest.approx(1.0, rel=1e-12)
    w180 = brentq(lambda w: np.arctan2(d * w, a) - w * tau, 20.0, np.pi / tau)
    gain_margin = -20 * np.log10(np.hypot(a, d * w180) / w180**2)
    # The grid has 800 points over 4.5 decades (1.3 % apart), interpolated: 0.05 deg / 0.05 dB is ample.
    assert margin.phase_margin == pytest.approx(60.0, abs=0.05)
    assert margin.crossover_frequency == pytest.approx(10.0, rel=1e-3)
    assert margin.gain_margin == pytest.approx(gain_margin, abs=0.05)
    assert margin.phase_crossover_frequency == pytest.approx(w180, rel=5e-3)


def test_gain_margin_predicts_instability_of_the_exact_sampled_loop():
    # ZOH ~ e^{-sT/2} is an approximation at the phase crossover (w T ~ 1): allow 25 % in gain.
    mass, stiffness = np.array([[250.0]]), np.zeros((1, 1))
    gains = design_pd(mass, stiffness, DT, 10.0, 60.0)
    [margin] = joint_margins(gains, mass, stiffness, DT)
    factor = 10 ** (margin.gain_margin / 20)
    for scale, stable in ((1.0, True), (0.75 * factor, True), (1.25 * factor, False)):
        radius = sampled_closed_loop_radius(
            mass, stiffness, scale * gains.stiffness, scale * gains.damping, DT
        )
        assert (radius < 1.0) == stable, scale


def test_gravity_terms_of_the_planar_arm_match_eq_19():
    # Eq. (19) with a still deck: (M L^2 + I) q'' + M g L cos q = tau, L = 1 m.
    m, inertia, g = 226.8, 3.0, 9.80665
    arm = load_arm({"model": "planar_1dof", "payload_mass": m, "payload_inertia": [0.0, inertia, 0.0]})
    for q in (-0.7, 0.0, 0.4, 1.2):
        assert gravity_torque(arm, np.array([q]))[0] == pytest.approx(m * g * np.cos(q), rel=1e-9)
        # Central difference, step 1e-6 rad: truncation ~1e-12 relative, round-off ~1e-10 * G / K_g.
        assert gravity_stiffness(arm, np.array([q]))[0, 0] == pytest.approx(
            -m * g * np.sin(q), abs=1e-5 * m * g
        )
        assert arm.mass_matrix(np.array([q]))[0, 0] == pytest.approx(m + inertia, rel=1e-12)


@pytest.mark.parametrize("target", [(0.0, 0.3, 0.2), (1.0, -0.8, 1.0), (0.0, 0.7, -1.2)])
def test_three_dof_design_meets_the_margins_on_every_joint_and_is_stable_when_sampled(target):
    arm = load_arm({"payload_mass": 226.8})
    q = np.array(target)
    mass, stiffness = arm.mass_matrix(q), gravity_stiffness(arm, q)
    gains, margins = design_for_margins(mass, stiffness, DT, 10.0, 60.0, 10.0)
    # Re-aimed until the worst joint has the requested margin (the others have more); the
    # margins are the exact discrete loop's, within the re-aim's 0.05 deg of the continuous model's.
    assert 59.95 <= min(m.phase_margin for m in margins) <= 60.1
    assert all(m.gain_margin >= 10.0 for m in margins)
    worst = min(m.upper_gain_margin for m in margins)
    factor = 10 ** (worst / 20)
    assert sampled_closed_loop_radius(mass, stiffness, gains.stiffness, gains.damping, DT) < 1.0
    assert (
        sampled_closed_loop_radius(
            mass, stiffness, 1.3 * factor * gains.stiffness, 1.3 * factor * gains.damping, DT
        )
        > 1.0
    )


@pytest.mark.parametrize("target", [(0.0, 0.3, 0.2), (1.0, -0.8, 1.0), (0.0, 0.7, -1.2)])
def test_the_laws_gains_keep_the_margins_while_the_target_stays_within_the_redesign_distance(target):
    arm = load_arm({"payload_mass": 226.8})
    design = SetpointLinearisation(arm, resolve_law_parameters("pd", {}))
    q = np.array(target)
    design.design_for(q)
    step = 0.999 * REDESIGN_DISTANCE  # just inside: the gains are not redesigned
    for offset in ([0, step, step], [0, -step, step], [0, step, -step], [0, -step, -step], [step, 0, 0]):
        moved = q + np.array(offset)
        assert not design.design_for(moved)  # gains kept
        margins = joint_margins(design.gains, arm.mass_matrix(moved), gravity_stiffness(arm, moved), DT)
        assert min(m.phase_margin for m in margins) >= 60.0 and min(m.gain_margin for m in margins) >= 10.0


def test_integral_action_keeps_the_margins():
    arm = load_arm({})
    q = np.array([0.0, 0.3, 0.2])
    gains, margins = design_for_margins(
        arm.mass_matrix(q), gravity_stiffness(arm, q), DT, 10.0, 60.0, 10.0, 2.0
    )
    assert all(m.phase_margin >= 60.0 and m.gain_margin >= 10.0 for m in margins)


def test_pid_is_the_series_form_the_closed_form_designs():
    # On a unit mass without gravity stiffness the controller, delay removed, must be
    # (a + d s)(1 + 1/(T_i s)): the loop the phase-margin formula of the module doc is for.
    gains = design_pd(np.eye(1) * 7.0, np.zeros((1, 1)), DT, 10.0, 45.0, integral_time=2.0)
    s = np.array([0.3j, 10j, 2.0 + 5j])
    controller = controller_response(gains, s)[:, 0, 0] * np.exp(s * gains.delay) / 7.0
    expected = (gains.rate_stiffness + gains.rate_damping * s) * (1.0 + 1.0 / (2.0 * s))
    assert np.allclose(controller, expected, rtol=1e-12, atol=0)


def test_infeasible_designs_are_refused_with_the_reason():
    mass = np.eye(2) * 100
    with pytest.raises(DesignError, match=r"crossover_frequency < 34.9 rad/s"):
        design_pd(mass, np.zeros((2, 2)), DT, 50.0, 60.0)
    with pytest.raises(DesignError, match=r"gain margin .* < the required 30 dB"):
        design_for_margins(mass, np.zeros((2, 2)), DT, 10.0, 60.0, 30.0)


def test_an_integral_time_too_short_for_the_margins_is_named_with_its_minimum():
    arm = load_arm({})
    with pytest.raises(ParameterError) as refused:
        make_law("pd", {"integral_time": 0.05}, arm)
    assert refused.value.name == "integral_time" and "crossover_frequency" not in str(refused.value)
    shortest = float(re.search(r"use integral_time >= ([0-9.e+-]+) s", str(refused.value)).group(1))
    # Independent lower bound: the integral lag atan(1 / (w_c T_i)) must leave a PD (< 90 deg
    # of lead) room for the phase margin and the delay w_c * 1.5 dt.
    room = np.pi / 2 - np.radians(60.0) - 10.0 * 1.5 * DT
    assert shortest > 1.0 / (10.0 * np.tan(room))
    # The minimum itself: ship_ff is designed on the decoupled loop and takes it; 1 % less
    # misses the margins there (the search resolves 0.1 %, rounded up to 3 digits: < 0.3 %).
    law = make_law("ship_ff", {"integral_time": shortest}, arm)
    assert (
        min(m.gain_margin for m in law.margins) >= 10.0 and min(m.phase_margin for m in law.margins) >= 60.0
    )
    # (the minimum of the setpoint-linearised laws' aim, the phase margin + DRIFT_ALLOWANCE)
    with pytest.raises(DesignError):
        design_for_margins(
            np.eye(1), np.zeros((1, 1)), DT, 10.0, 60.0 + DRIFT_ALLOWANCE, 10.0, 0.99 * shortest
        )
    # No integral time helps when the delay alone leaves no lead: crossover is named.
    with pytest.raises(ParameterError) as refused:
        make_law("pd", {"integral_time": 0.05, "crossover_frequency": 60.0}, arm)
    assert refused.value.name == "crossover_frequency" and "crossover_frequency < 34.9 rad/s" in str(
        refused.value
    )


@pytest.mark.graph  # through the command's process
def test_a_coupling_that_asks_more_lead_than_a_pd_has_is_refused_with_a_remedy_that_works():
    """At dt 40 ms the arm's coupling re-aims the closed form past the lead a PD has: the
    refusal names the user's bound (60 deg, aimed 1 deg above), not the re-aim's, and the
    remedy it gives then designs."""
    refused = _design_command("--dt", "0.04", "--crossover-frequency", "5")
    assert refused.returncode == 2, refused.stdout
    text = refused.stderr
    assert f"{60 + DRIFT_ALLOWANCE:g} deg phase margin" in text, text
    assert not re.search(r"cannot give (?!6[01] )[0-9.]+ deg", text), text
    remedy = re.search(r"use dt <= ([0-9.]+) s \(with crossover_frequency ([0-9.]+)", text)
    assert remedy, text
    works = _design_command("--dt", remedy.group(1), "--crossover-frequency", remedy.group(2))
    assert works.returncode == 0, works.stderr


def _design_command(*args):
    return subprocess.run(
        [sys.executable, "-m", "controllers_pkg.design_command", *args],
        capture_output=True,
        text=True,
        timeout=60,
    )


@pytest.mark.graph  # through the command's process
def test_design_command_prints_margins_per_joint_and_refuses_bad_input():
    done = _design_command("--joint-target", "0", "0.3", "0.2")
    assert done.returncode == 0, done.stderr
    rows = {
        line.split()[0]: line.split()
        for line in done.stdout.splitlines()
        if line.split()[:1] in (["slew"], ["shoulder"], ["elbow"], ["MIMO"])
    }
    assert set(rows) == {"slew", "shoulder", "elbow", "MIMO"}
    for row in rows.values():
        assert float(row[4]) >= 60.0 and float(row[5]) >= 10.0  # phase margin, upper gain margin columns
        assert row[7] == "none" or float(row[7]) >= 10.0  # lower gain margin
        assert row[-1] in ("phase", "gain")  # "upper gain" / "lower gain" / "phase"
    assert float(rows["shoulder"][7]) == pytest.approx(14.4, abs=0.1)  # a gain reduction limits it
    assert "spectral radius" in done.stdout
    bad = _design_command("--crossover-frequency", "50")
    assert bad.returncode == 2 and "crossover_frequency" in bad.stderr and "34.9" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    far = _design_command("--tip", "9", "0", "0")
    assert far.returncode == 2 and "out of reach" in far.stderr
    assert "gravity stiffness" in _design_command("--help").stdout

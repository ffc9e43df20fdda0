"""pd_design with the actuator's bandwidth: a first-order lag costs the phase margin
atan(w_c / w_a) at crossover (the lag's phase; its gain, ~1 there, moves w_c little)."""

import math

import numpy as np

from arm_dynamics_pkg import load_arm
from controllers_pkg.design_command import main as pd_design
from controllers_pkg.laws import resolve_law_parameters
from controllers_pkg.pd_design import joint_margins, joint_margins_with_actuator
from controllers_pkg.setpoint_linearisation import SetpointLinearisation


def test_an_actuator_lag_costs_its_phase_at_crossover():
    arm = load_arm({"payload_mass": 226.8})
    params = resolve_law_parameters("pd", {})
    design = SetpointLinearisation(arm, params)
    design.design_for(np.array([0.0, 0.3, 0.2]))
    args = (design.gains, design.mass, design.stiffness, params["dt"])
    for bandwidth in (5.0, 10.0, 40.0):
        w_a = 2 * math.pi * bandwidth
        for ideal, lagged in zip(joint_margins(*args), joint_margins_with_actuator(*args, bandwidth)):
            lost = ideal.phase_margin - lagged.phase_margin
            expected = math.degrees(math.atan(lagged.crossover_frequency / w_a))
            assert abs(lost - expected) < 0.1 * expected + 0.2, (bandwidth, lost, expected)
            assert lagged.gain_margin < ideal.gain_margin


def test_pd_design_prints_the_margins_with_the_actuator(capsys):
    assert pd_design(["--joint-target", "0", "0.3", "0.2", "--actuator-bandwidth", "10"]) == 0
    out = capsys.readouterr().out
    assert "with a first-order actuator lag at 10 Hz" in out and "shoulder" in out.split("actuator lag")[-1]
    assert pd_design(["--actuator-bandwidth", "-1"]) == 2
    assert "--actuator-bandwidth" in capsys.readouterr().err

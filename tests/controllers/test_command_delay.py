"""The simulator's computation delay (command_delay_steps) and the design that assumes it:
the command answering t_k acts d steps later, and with d = 1 the simulated loop has the
phase margin the PD was designed for, measured by a frequency response of the simulated
loop (independent of the discrete model the design uses)."""

import numpy as np
import pytest

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulator_parameters import resolve_simulator_parameters
from bringup_scripts.inprocess_runner import InProcessGraph
from bringup_scripts.scenario import load_scenario
from controllers_pkg.laws import make_law
from shipsim_common.parameter_spec import ParameterError

DT = 0.01
WINDOW_STEPS = 1024  # 10.24 s: every injected frequency has a whole number of periods in it
SETTLE_STEPS = 300  # 3 s for the closed loop (rates near 10 rad/s) to forget its start
HARMONICS = np.arange(10, 25)  # 6.1 ... 14.7 rad/s around the 10 rad/s design crossover
AMPLITUDE = 20.0  # N m per harmonic: joint motion near 1e-4 rad, the linear regime


def _graph(simulator_delay, design_delay=None):
    """The calm scenario's pd, the simulator applying `simulator_delay` steps of delay and
    the controller designing for `design_delay` (default: the same, shared under /**)."""
    scenario = load_scenario("calm")
    scenario["/**"]["command_delay_steps"] = simulator_delay if design_delay is None else design_delay
    scenario["simulator"]["command_delay_steps"] = simulator_delay
    return InProcessGraph(scenario, controllers=["pd"])


@pytest.mark.parametrize("delay_steps", [0, 1, 2])
def test_the_command_answering_a_state_acts_delay_steps_later(delay_steps):
    graph = _graph(delay_steps)
    core = graph.controllers["pd"]
    answered = []
    answer = core.answer_state

    def recording(stamp_ns, q, v):
        effort = answer(stamp_ns, q, v)
        answered.append(effort)
        return effort

    core.answer_state = recording
    result = graph.run(0.5)
    applied, commands = result.effort, np.array(answered[: len(result.effort)])
    assert not result.saturated.any()
    # Before there is a command d states old, the first one acts.
    for k in range(len(applied)):
        np.testing.assert_array_equal(applied[k], commands[max(k - delay_steps, 0)])


def _loop_response(graph, joint):
    """L(jω) of `joint`'s loop (the others closed) of the simulated arm at the HARMONICS:
    a multisine added to the pd's command u = c + r on that joint; L = −C/U."""
    core = graph.controllers["pd"]
    omega = 2 * np.pi * HARMONICS / (WINDOW_STEPS * DT)
    phases = np.linspace(0.0, 2 * np.pi, len(HARMONICS), endpoint=False) ** 2  # low crest factor
    controller_out, plant_in = [], []
    answer = core.answer_state

    def injected(stamp_ns, q, v):
        effort = answer(stamp_ns, q, v)
        t = stamp_ns * 1e-9
        r = AMPLITUDE * np.sin(omega * t + phases).sum()
        controller_out.append(effort[joint])
        effort[joint] += r
        plant_in.append(effort[joint])
        return effort

    core.answer_state = injected
    result = graph.run((SETTLE_STEPS + WINDOW_STEPS) * DT)
    assert result.stopped is None and not result.saturated.any()
    window = slice(SETTLE_STEPS, SETTLE_STEPS + WINDOW_STEPS)
    c = np.fft.rfft(np.array(controller_out[window]))[HARMONICS]
    u = np.fft.rfft(np.array(plant_in[window]))[HARMONICS]
    return omega, -c / u


def _phase_margin(omega, loop):
    """Phase margin [deg] at the gain crossover, interpolated (log gain, unwrapped phase)."""
    gain = np.log(np.abs(loop))
    phase = np.unwrap(np.angle(loop))
    i = int(np.flatnonzero((gain[:-1] > 0) & (gain[1:] <= 0))[0])
    f = gain[i] / (gain[i] - gain[i + 1])
    crossing_phase = phase[i] + f * (phase[i + 1] - phase[i])
    return float(np.degrees(crossing_phase) % 360.0 - 180.0), float(omega[i] + f * (omega[i + 1] - omega[i]))


def _measured_and_designed(simulator_delay, design_delay, joint):
    graph = _graph(simulator_delay, design_delay)
    omega, loop = _loop_response(graph, joint)
    design = graph.controllers["pd"].law.linearisation  # the margins the pd was designed to
    return _phase_margin(omega, loop), design.margins[joint]


@pytest.mark.slow
@pytest.mark.parametrize("delay_steps", [1, 0])
@pytest.mark.parametrize("joint", [0, 1, 2])
def test_the_simulated_loop_has_the_phase_margin_designed_for_its_delay(delay_steps, joint):
    (measured, crossover), designed = _measured_and_designed(delay_steps, delay_steps, joint)
    # The two agree to 0.01 deg here (linear regime, whole periods); 0.25 deg leaves room
    # for the crossover's interpolation on the frequency grid only.
    assert measured == pytest.approx(designed.phase_margin, abs=0.25)
    assert crossover == pytest.approx(designed.crossover_frequency, rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("joint", [1, 2])
def test_a_simulator_without_the_designed_delay_has_more_phase_margin_than_designed(joint):
    # The loop as it was before the delay was simulated: the design's 61 deg measured as 66-67.
    (measured, _), designed = _measured_and_designed(0, 1, joint)
    assert measured - designed.phase_margin > 4.0


@pytest.mark.parametrize("value", [-1, 11, 1.5, "one"])
def test_a_bad_command_delay_steps_is_refused_naming_it(value):
    params = {"command_delay_steps": value}
    with pytest.raises(ParameterError, match="command_delay_steps"):
        resolve_simulator_parameters(params)
    with pytest.raises(ParameterError, match="command_delay_steps"):
        make_law("pd", params, load_arm({}))


def test_a_design_refused_at_a_target_is_not_searched_again_for_it(monkeypatch):
    # Three steps of delay leave the shoulder 8 dB of lower gain margin, under the 10 asked.
    arm = load_arm({"payload_mass": 226.8})
    design = make_law("pd", {"command_delay_steps": 3}, arm).linearisation
    searches = []
    search = design._design
    monkeypatch.setattr(design, "_design", lambda *a: searches.append(1) or search(*a))
    target = np.array([0.0, 0.3, 0.2])
    for _ in range(3):
        with pytest.raises(ValueError, match="lower gain margin"):
            design.design_for(target)
    assert len(searches) == 1
    with pytest.raises(ValueError):
        design.design_for(target + 0.1)  # another target is designed anew
    assert len(searches) == 2

"""The RLC's learning condition (Srinivasan & Shaw): max over frequency of
σ_max[Q(I − B·H)] on the exact discrete closed loop, checked at start; a diverging
q_filter_cutoff is refused with the largest that converges, and the learned error decays
per period as the condition predicts."""

import re

import numpy as np
import pytest
from scipy.linalg import expm

from arm_dynamics_pkg import load_arm
from controllers_pkg.discrete_loop import DiscreteLoop, learning_condition, learning_spectrum
from controllers_pkg.laws import make_law
from controllers_pkg.pd_design import design_pd
from controllers_pkg.repetitive_learning import RepetitiveMemory
from shipsim_common.parameter_spec import ParameterError

DT = 0.01
MASS = 400.0


@pytest.mark.parametrize("name", ["rlc", "adaptive_rlc"])
def test_a_30_hz_q_filter_is_refused_with_the_largest_cutoff_that_converges(name):
    arm = load_arm({"payload_mass": 226.8})
    with pytest.raises(ParameterError) as refused:
        make_law(name, {"q_filter_cutoff": 30.0, "learning_gain": 0.5}, arm)
    text = str(refused.value)
    assert refused.value.name == "q_filter_cutoff" and "\n" not in text
    condition = float(re.search(r"= ([0-9.]+) >= 1", text).group(1))
    assert condition == pytest.approx(1.14, abs=0.01)
    largest = float(re.search(r"the largest q_filter_cutoff that converges is ([0-9.]+) Hz", text).group(1))
    assert largest == 24.0  # 24.1 Hz on the decoupled joint, rounded down to two digits
    law = make_law(name, {"q_filter_cutoff": largest, "learning_gain": 0.5}, arm)
    law.set_target(np.array([0.0, 0.3, 0.2]))  # the arm's own loop converges there too
    assert law.learning_condition < 1.0
    with pytest.raises(ParameterError):
        make_law(name, {"q_filter_cutoff": 24.2, "learning_gain": 0.5}, arm)
    # On the arm's own loop the condition is checked when the law designs: 24.1 Hz passes
    # the decoupled check and is refused there, naming the parameter.
    law = make_law(name, {"q_filter_cutoff": 24.1, "learning_gain": 0.5}, arm)
    with pytest.raises(
        ValueError, match=r"^q_filter_cutoff: .* the largest q_filter_cutoff that converges is 24 Hz"
    ):
        law.set_target(np.array([0.0, 0.3, 0.2]))


def test_the_defaults_learning_condition_is_one_minus_the_learning_gain():
    arm = load_arm({"payload_mass": 226.8})
    law = make_law("rlc", {}, arm)
    law.set_target(np.array([0.0, 0.3, 0.2]))
    assert law.learning_condition == pytest.approx(0.50, abs=0.005)


def _joint(delay_steps=1):
    gains = design_pd(np.array([[MASS]]), np.zeros((1, 1)), DT, 10.0, 61.0)
    return gains, DiscreteLoop(np.array([[MASS]]), np.zeros((1, 1)), gains, DT, delay_steps)


def _run(gains, disturbance, duration, memory, period, delay_steps=1):
    """One joint M q'' = u + d under a zero-order hold, the command answering x_k acting
    from t_{k+delay_steps}; PD + the memory. Errors e = 0 − q at every step."""
    continuous = np.array([[0, 1, 0], [0, 0, 1 / MASS], [0, 0, 0]])
    step = expm(continuous * DT)
    a, b = step[:2, :2], step[:2, 2]
    memory.set_learning_filter([[MASS]], gains.damping, gains.stiffness)
    memory.reset(np.zeros(1))
    x, pending, errors = np.zeros(2), [0.0] * delay_steps, []
    for k in range(int(round(duration / DT))):
        error = -x[0]
        u = gains.stiffness[0, 0] * error - gains.damping[0, 0] * x[1] + memory.step([error], period)[0]
        pending.append(u)
        x = a @ x + b * (pending.pop(0) + disturbance((k + 0.5) * DT))
        errors.append(error)
    return np.array(errors)


@pytest.mark.parametrize("tone_hz", [2.0, 8.0, 16.0])
def test_the_learned_error_decays_per_period_as_the_condition_predicts(tone_hz):
    gains, loop = _joint()
    cutoff, k_r, period = 20.0, 0.5, 1.0
    condition = learning_condition(loop, cutoff, k_r)
    assert 0.85 < condition < 1.0  # accepted, and close enough to 1 to be a test
    predicted = learning_spectrum(loop, cutoff, k_r, [2 * np.pi * tone_hz])[1][0]
    memory = RepetitiveMemory(1, DT, period, cutoff, k_r)
    errors = _run(gains, lambda t: 50.0 * np.sin(2 * np.pi * tone_hz * t), 14 * period, memory, period)
    n = int(round(period / DT))
    periods = errors[: len(errors) // n * n].reshape(-1, n)
    change = np.sqrt(np.mean(np.diff(periods, axis=0) ** 2, axis=1))  # what is still being learned
    ratios = change[4:] / change[3:-1]
    assert np.all(ratios <= condition + 0.01)
    assert np.median(ratios) == pytest.approx(predicted, abs=0.03)


def test_rlc_design_prints_the_condition_and_plots_it(tmp_path, capsys):
    from controllers_pkg import rlc_design_command

    assert rlc_design_command.main(["--joint-target", "0", "0.3", "0.2", "--output", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"max sigma_max\[Q\(I - B H\)\] = 0\.500\d at .* converges \(margin \+0\.49", out)
    assert "largest q_filter_cutoff that converges: 24 Hz" in out
    assert (tmp_path / "rlc_condition.png").stat().st_size > 10_000
    assert rlc_design_command.main(["--joint-target", "0", "0.3", "0.2", "--q-filter-cutoff", "30"]) == 1
    assert "DIVERGES" in capsys.readouterr().out
    assert rlc_design_command.main(["--learning-gain", "2"]) == 2
    err = capsys.readouterr().err
    assert "learning_gain" in err and len(err.strip().splitlines()) == 1
    with pytest.raises(SystemExit):
        rlc_design_command.main(["--help"])
    assert "Srinivasan" in capsys.readouterr().out

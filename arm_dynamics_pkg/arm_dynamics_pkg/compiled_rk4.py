"""The compiled RK4 step of the arm on the moving deck, where it was built.

`src/moving_base_rk4.cpp` is integrators.rk4_step driving MovingBaseDynamics.
joint_accelerations, the same Pinocchio calls and arithmetic in the same order, in C++:
the Python around its eight Pinocchio calls costs more than the calls themselves. It
serves the common step (a torque held over the step, no joint friction, no tip wrench);
everything else, and every integrator but RK4, runs the Python path, which stays the
reference (tests/test_compiled_rk4.py holds the two to the same bits).

The extension is optional (setup.py builds it where Pinocchio's headers are found).
Set SHIPSIM_PYTHON_DYNAMICS=1 to run the Python path although it is built.
"""
import os

try:
    from arm_dynamics_pkg._moving_base_rk4 import MovingBaseRk4
    NOT_BUILT = None
except ImportError as error:  # not built here, or built against another Pinocchio
    MovingBaseRk4, NOT_BUILT = None, str(error)

PYTHON_ONLY_VARIABLE = "SHIPSIM_PYTHON_DYNAMICS"


def python_only():
    """True when SHIPSIM_PYTHON_DYNAMICS asks for the Python path."""
    return os.environ.get(PYTHON_ONLY_VARIABLE, "") not in ("", "0")


def stepping_note(integrator):
    """How a step of `integrator` ('rk4' or 'semi_implicit_euler') without friction or
    tip wrench runs here, for a start-up line: 'compiled RK4 step' or 'Python ... (why)'."""
    if integrator != "rk4":
        return f"Python {integrator} step"
    if python_only():
        return f"Python RK4 step ({PYTHON_ONLY_VARIABLE} is set)"
    if MovingBaseRk4 is None:
        return f"Python RK4 step (the compiled one is not available: {NOT_BUILT})"
    return "compiled RK4 step"


def compiled_rk4(floating, fixed):
    """A compiled stepper of the Pinocchio models `floating` (the arm on a free flyer) and
    `fixed` (the fixed-base arm without gravity), or None when the extension is not built
    or SHIPSIM_PYTHON_DYNAMICS is set. Its `step(q, v, tau, dt, start, half, end)` returns
    the (q, v) arrays after one RK4 step, the deck motions (BaseMotion.motion) at t,
    t + dt/2 and t + dt."""
    if MovingBaseRk4 is None or python_only():
        return None
    return MovingBaseRk4(floating.saveToString(), fixed.saveToString())

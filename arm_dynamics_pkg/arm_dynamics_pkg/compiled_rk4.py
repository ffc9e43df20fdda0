"""The compiled RK4 step of the arm on the moving deck, where it was built.

`src/moving_base_rk4.cpp` is integrators.rk4_step driving MovingBaseDynamics.
joint_accelerations, the same Pinocchio calls and arithmetic in the same order, in C++:
the Python around its eight Pinocchio calls costs more than the calls themselves. It
serves the common step (a torque held over the step, no joint friction, no tip wrench);
everything else, and every integrator but RK4, runs the Python path, which stays the
reference (tests/arm_dynamics/test_compiled_rk4.py holds the two to the same bits).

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


def compiled_rk4(floating, fixed):
    """(stepper, None), or (None, why not) when the extension is not built, is switched
    off by SHIPSIM_PYTHON_DYNAMICS or cannot load the Pinocchio models `floating` (the arm
    on a free flyer) and `fixed` (the fixed-base arm without gravity). The stepper's
    `step(q, v, tau, dt, start, half, end)` returns (q, v) after one RK4 step, the deck
    motions (BaseMotion.motion) at t, t + dt/2 and t + dt; `joint_accelerations(q, v, tau,
    motion)` is Eq. (21) at one of them."""
    if python_only():
        return None, f"{PYTHON_ONLY_VARIABLE} is set"
    if MovingBaseRk4 is None:
        return None, f"the compiled one is not available: {NOT_BUILT}"
    try:
        return MovingBaseRk4(floating.saveToString(), fixed.saveToString()), None
    except (RuntimeError, ValueError) as error:  # a model text of another Pinocchio version
        return None, f"the compiled one cannot load the model: {error}"

"""Fixed-step integrators of q'' = f(q, q', deck) over one control step.

The joint torque and tip wrench are held over the step (zero-order hold of the command
answered at its start); the deck motion is exogenous and enters each stage as the
`BaseMotion` at that stage's time. `STAGES[name]` lists those times as fractions of the
step, so the caller fetches exactly the deck samples the integrator uses.
"""

import numpy as np
from shipsim_common.float_lists import floats


def rk4_step(acceleration, q, v, dt, bases):
    """Classical 4th-order Runge-Kutta (the paper's) on (q, v); `bases` at t, t + dt/2, t + dt.

    `acceleration(q, v, base)` gets lists of floats and may return any float sequence;
    the arithmetic is on plain floats (numpy's per-call cost dominates a few joints).
    """
    start, half, end = bases
    h = 0.5 * dt
    q, v = floats(q), floats(v)
    a1 = floats(acceleration(q, v, start))
    v2 = [x + h * y for x, y in zip(v, a1)]
    a2 = floats(acceleration([x + h * y for x, y in zip(q, v)], v2, half))
    v3 = [x + h * y for x, y in zip(v, a2)]
    a3 = floats(acceleration([x + h * y for x, y in zip(q, v2)], v3, half))
    v4 = [x + dt * y for x, y in zip(v, a3)]
    a4 = floats(acceleration([x + dt * y for x, y in zip(q, v3)], v4, end))
    sixth = dt / 6.0
    return (
        np.array([x + sixth * (k1 + 2.0 * (k2 + k3) + k4) for x, k1, k2, k3, k4 in zip(q, v, v2, v3, v4)]),
        np.array([x + sixth * (k1 + 2.0 * (k2 + k3) + k4) for x, k1, k2, k3, k4 in zip(v, a1, a2, a3, a4)]),
    )


def semi_implicit_euler_step(acceleration, q, v, dt, bases):
    """Symplectic Euler: v' from the state at t, then q from the new velocity; `bases` = (at t,)."""
    (start,) = bases
    q, v = floats(q), floats(v)
    v_next = [x + dt * a for x, a in zip(v, floats(acceleration(q, v, start)))]
    return np.array([x + dt * y for x, y in zip(q, v_next)]), np.array(v_next)


INTEGRATORS = {"rk4": rk4_step, "semi_implicit_euler": semi_implicit_euler_step}
# The largest lambda dt for which a step of v' = -lambda v does not grow: the integrator's
# stability bound on the negative real axis (RK4: |1 - x + x^2/2 - x^3/6 + x^4/24| <= 1
# up to x = 2.785; the Euler velocity update: |1 - x| <= 1 up to x = 2).
DECAY_STABILITY_LIMIT = {"rk4": 2.785, "semi_implicit_euler": 2.0}
STAGES = {"rk4": (0.0, 0.5, 1.0), "semi_implicit_euler": (0.0,)}

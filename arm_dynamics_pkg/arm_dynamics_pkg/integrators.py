"""Fixed-step integrators of q'' = f(q, q', deck) over one control step.

The joint torque and tip wrench are held over the step (zero-order hold of the command
answered at its start); the deck motion is exogenous and enters each stage as the
`BaseMotion` at that stage's time. `STAGES[name]` lists those times as fractions of the
step, so the caller fetches exactly the deck samples the integrator uses.
"""


def rk4_step(acceleration, q, v, dt, bases):
    """Classical 4th-order Runge-Kutta (the paper's) on (q, v); `bases` at t, t + dt/2, t + dt."""
    start, half, end = bases
    h = 0.5 * dt
    a1 = acceleration(q, v, start)
    v2 = v + h * a1
    a2 = acceleration(q + h * v, v2, half)
    v3 = v + h * a2
    a3 = acceleration(q + h * v2, v3, half)
    v4 = v + dt * a3
    a4 = acceleration(q + dt * v3, v4, end)
    sixth = dt / 6.0
    return q + sixth * (v + 2.0 * (v2 + v3) + v4), v + sixth * (a1 + 2.0 * (a2 + a3) + a4)


def semi_implicit_euler_step(acceleration, q, v, dt, bases):
    """Symplectic Euler: v' from the state at t, then q from the new velocity; `bases` = (at t,)."""
    (start,) = bases
    v_next = v + dt * acceleration(q, v, start)
    return q + dt * v_next, v_next


INTEGRATORS = {"rk4": rk4_step, "semi_implicit_euler": semi_implicit_euler_step}
STAGES = {"rk4": (0.0, 0.5, 1.0), "semi_implicit_euler": (0.0,)}

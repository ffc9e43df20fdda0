"""Energy: no ship motion, no friction, zero torque: the 3-DOF arm's total energy is constant.

RK4 at dt = 1 ms over 60 s (60 000 steps, the project's slowest arm test, ~5 s).
Drift is measured relative to the peak kinetic energy of the run, the energy actually
exchanged (total energy's size depends on the arbitrary zero of potential energy):
|E(t) - E(0)| <= 1e-6 * max T. RK4's local error at omega dt ~ 3e-3 is ~1e-13 per step.
"""

import time

import numpy as np
import pinocchio
import pytest

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.integrators import rk4_step, semi_implicit_euler_step
from arm_dynamics_pkg.moving_base_dynamics import base_motion


def _energy(model, data, q, v):
    return pinocchio.computeKineticEnergy(model, data, q, v), pinocchio.computePotentialEnergy(model, data, q)


def _run(step, dt, seconds, sample_every):
    arm = load_arm({"payload_inertia": [2.1, 92.5, 92.5]})
    model = pinocchio.buildModelFromXML(arm.urdf)
    model.gravity = pinocchio.Motion(np.array([0, 0, -arm.gravity]), np.zeros(3))
    data = model.createData()
    deck = base_motion(deck_sample())
    bases = (deck, deck, deck) if step is rk4_step else (deck,)
    zero = np.zeros(3)

    def acceleration(q, v, base):
        return arm.joint_accelerations(q, v, zero, base)

    q, v = np.array([0.3, -0.9, 0.6]), np.array([0.4, 0.0, 0.0])
    kinetic, potential = [], []
    for k in range(int(round(seconds / dt))):
        if k % sample_every == 0:
            t, u = _energy(model, data, q, v)
            kinetic.append(t)
            potential.append(u)
        q, v = step(acceleration, q, v, dt, bases)
    total = np.array(kinetic) + np.array(potential)
    return np.max(np.abs(total - total[0])) / np.max(kinetic), np.max(kinetic)


@pytest.mark.slow
def test_rk4_energy_drift_over_60_s_at_1_ms():
    started = time.perf_counter()
    drift, peak = _run(rk4_step, 1e-3, 60.0, 100)
    print(
        f"RK4 60 s at 1 ms: relative drift {drift:.2e} of peak kinetic energy {peak:.0f} J, "
        f"{time.perf_counter() - started:.1f} s"
    )
    assert peak > 1000.0  # the arm swings: energy is really exchanged
    assert drift <= 1e-6


def test_semi_implicit_euler_energy_bounded_but_first_order():
    """Symplectic Euler keeps the energy error bounded, at O(dt): far above RK4, far below blow-up."""
    drift, _ = _run(semi_implicit_euler_step, 1e-3, 5.0, 10)
    assert 1e-6 < drift < 5e-2

"""The arm with hydraulic joints, integrated as one system: flow continuity, energy,
a held load, sub-step convergence, the default path untouched, bad currents.

Flow continuity and energy use ledger integrals (HydraulicArm.ledger) that RK4
integrates from the same stages as the state; the references they are held to, the
chamber volume from the piston position and the arm's energy from Pinocchio, come from
the state alone, so an inconsistent sign, area or moment arm shows at once.
"""

import math

import numpy as np
import pinocchio
import pytest
from shipsim_common.errors import ConfigurationError

from hydraulic_simulation import hydraulic_simulation as _simulation
from arm_deck_samples import deck_sample
from arm_dynamics_pkg.moving_base_dynamics import base_motion

DT_NS = 10_000_000
LEDGER = 11  # entries per actuator (HydraulicActuator.power_ledger)


def _track(sim, steps, amplitude=0.1, ledger=False, current=None):
    """Drive the hydraulics (no deck motion) with a PD torque about a slow sinusoid, or
    with valve currents of amplitude `current` mA; returns the (q, v, hydraulic state)
    after each step."""
    hyd = sim.hydraulics
    if ledger:
        hyd.ledger = [0.0] * (LEDGER * len(hyd.actuators))
    base = base_motion(deck_sample())
    q, v = sim.q.copy(), sim.v.copy()
    q0 = q.copy()
    out = [(q, v, list(hyd.state))]
    for k in range(steps):
        t = k * DT_NS * 1e-9
        reference = q0 + amplitude * np.array([math.sin(2.0), math.sin(3.0), math.sin(4.0)]) * math.sin(
            math.pi * t
        )
        torque = sim.arm.dynamics.gravity_torque(q, base) + 20000.0 * (reference - q) - 8000.0 * v
        currents = None if current is None else [current * math.sin(math.pi * t + j) for j in range(3)]
        q, v, _ = hyd.step(q.tolist(), v.tolist(), torque.tolist(), currents, lambda _: base, k * DT_NS)
        out.append((q, v, list(hyd.state)))
    return out


def test_each_chamber_conserves_its_oil_over_a_run():
    sim = _simulation()
    run = _track(sim, 150, ledger=True, current=4.0)
    hyd = sim.hydraulics
    (q0, _, s0), (q1, _, s1) = run[0], run[-1]
    low = min(min(s[4 * k + 2 : 4 * k + 4]) for _, _, s in run for k in range(3))
    assert low > 20e5  # far above cavitation: the bulk modulus is beta there (to e^-20)
    for k, actuator in enumerate(hyd.actuators):
        i, c = hyd.joints[k], actuator.cylinder
        area_a = math.pi / 4 * c.bore**2
        area_b = area_a - math.pi / 4 * c.rod**2
        ledger = hyd.ledger[LEDGER * k : LEDGER * (k + 1)]
        y0, y1 = actuator.piston(q0[i], 0.0)[0], actuator.piston(q1[i], 0.0)[0]
        assert 0.0 < min(y0, y1) and max(y0, y1) < c.stroke
        for chamber, (inflow, p_dv, volume) in enumerate(
            [
                (ledger[0], ledger[2], lambda y: c.dead_volume_a + area_a * y),
                (ledger[1], ledger[3], lambda y: c.dead_volume_b + area_b * (c.stroke - y)),
            ]
        ):
            p0, p1 = s0[4 * k + 2 + chamber], s1[4 * k + 2 + chamber]
            change = volume(y1) - volume(y0)
            # int V p'/beta dt = [V p]/beta - int p V' dt / beta (by parts, beta constant here)
            compressibility = (volume(y1) * p1 - volume(y0) * p0 - p_dv) / c.bulk_modulus
            scale = abs(change) + abs(compressibility) + abs(inflow)
            assert scale > 1e-5  # oil did move
            assert abs(inflow - change - compressibility) <= 1e-6 * scale, (actuator.joint, chamber)


def test_hydraulic_power_balances_the_arm_energy_and_the_losses():
    sim = _simulation()
    run = _track(sim, 200, amplitude=0.15, ledger=True)
    arm = sim.arm
    model = pinocchio.buildModelFromXML(arm.urdf)
    model.gravity = pinocchio.Motion(np.array([0.0, 0.0, -arm.gravity]), np.zeros(3))
    data = model.createData()

    def energy(q, v):
        return pinocchio.computeKineticEnergy(model, data, q, v) + pinocchio.computePotentialEnergy(
            model, data, q
        )

    (q0, v0, _), (q1, v1, _) = run[0], run[-1]
    ledger = np.array(sim.hydraulics.ledger).reshape(-1, LEDGER).sum(axis=0)
    supplied, returned, edges, leaks, friction, stops, compression = ledger[4:]
    delivered = supplied - returned - edges - leaks - friction - stops - compression
    assert abs(energy(q1, v1) - energy(q0, v0)) > 1e-3 * supplied  # the arm's energy did change
    assert delivered == pytest.approx(energy(q1, v1) - energy(q0, v0), abs=1e-6 * supplied)


def test_a_held_load_is_balanced_through_the_moment_arm():
    sim = _simulation(initial_positions="shoulder=0.2, elbow=0.4")
    base = base_motion(deck_sample())
    hyd = sim.hydraulics
    run = _track(sim, 400, amplitude=0.0)  # PD about the start: creeps to rest holding the arm
    (_, v_before, _), (q, v, _) = run[-2], run[-1]
    assert np.abs(v).max() < 5e-3
    # What is left of the motion, M q'' (q'' from the last step), is in the balance.
    residual = sim.arm.mass_matrix(q) @ ((v - v_before) / (DT_NS * 1e-9))
    load = sim.arm.dynamics.gravity_torque(q, base) + residual
    for (joint, _, rate, force, *_rest, p_a, p_b), k in zip(hyd.readings(q.tolist(), v.tolist()), range(3)):
        actuator, i = hyd.actuators[k], hyd.joints[k]
        assert force == p_a * actuator.area_a - p_b * actuator.area_b
        # Besides the pressures only friction acts (no end stop): F_v y' + F_c tanh(y'/v_c).
        assert 0.0 < actuator.piston(q[i], 0.0)[0] < actuator.cylinder.stroke
        net = force - actuator.cylinder.friction(rate)
        if joint != "slew":  # slew carries no load on a level deck
            assert net * actuator.linkage.moment_arm(q[i]) == pytest.approx(load[i], rel=1e-3), joint


def test_a_load_the_supply_cannot_hold_is_a_warning_and_the_joint_sags():
    held = _simulation()
    assert held.events == []
    weak = _simulation(hydraulic_supply_pressure=20e5)  # the elbow needs 26 bar at its start
    assert [(level, text[:55]) for level, text in weak.events] == [
        ("warning", "joint 'elbow' cannot hold its initial load: it needs 26")
    ], weak.events
    assert "above the supply's 20.0 bar" in weak.events[0][1]
    elbow = weak.arm.joint_names.index("elbow")
    sag = [
        abs(run[-1][0][elbow] - run[0][0][elbow])
        for run in (_track(s, 100, amplitude=0.0) for s in (held, weak))
    ]
    assert sag[1] > 5.0 * sag[0] and sag[1] > 2e-3, sag  # 14x and 5 mrad when written


def test_sub_steps_converge_at_fourth_order():
    """The coupled step with 2, 4, 8, 16 sub-steps: the change per halving falls at least
    12x (RK4: 16x asymptotically; here ~60x, the stiff modes' error decaying faster)."""
    finals = []
    for n in (2, 4, 8, 16):
        sim = _simulation(hydraulic_substeps=n)
        sim.hydraulics.pressure_step = lambda q, v: math.inf  # hold the count fixed
        q, v, s = _track(sim, 20, amplitude=0.15)[-1]
        finals.append(np.concatenate([q, v * 0.01, np.array(s) * 1e-7]))
    changes = [np.abs(a - b).max() for a, b in zip(finals, finals[1:])]
    assert changes[0] > 1e-9  # not already converged to rounding
    assert all(12.0 < a / b for a, b in zip(changes, changes[1:])), changes


def test_too_few_sub_steps_are_refused_naming_the_step_that_works():
    with pytest.raises(ConfigurationError, match="parameter 'hydraulic_substeps'.*use at least"):
        _simulation(hydraulic_substeps=1)
    sim = _simulation()
    assert sim.hydraulics.substeps >= 2  # the spool at 60 Hz alone needs steps under ~7 ms


def test_the_measured_stable_step_separates_growth_from_decay():
    """One RK4 step of 0.9 x the measured step settles; of 1.3 x it grows without bound."""
    h = _simulation().hydraulics.measured_step
    for factor, stable in ((0.9, True), (1.3, False)):
        probe = _simulation()
        hyd = probe.hydraulics
        hyd.dt_ns, hyd.substeps = 2 * round(factor * h * 1e9 / 2), 1  # one sub-step of factor x h
        hyd.pressure_step = lambda q, v: math.inf
        base = base_motion(deck_sample())
        q, v = probe.q.copy(), probe.v.copy()
        grew = False
        with np.errstate(all="ignore"):
            for k in range(400):
                torque = probe.arm.dynamics.gravity_torque(q, base)
                q, v, _ = hyd.step(
                    q.tolist(), v.tolist(), torque.tolist(), None, lambda _: base, k * hyd.dt_ns
                )
                spool = np.abs(np.array(hyd.state)[0::4]).max()
                if not np.isfinite(spool) or spool > 10.0:
                    grew = True
                    break
        assert grew != stable, factor


def _still_deck(sim, steps):
    for k in range(2 * steps + 1):
        sim.deck.add(
            k * DT_NS // 2, deck_sample(orientation_rpy=[0.05, -0.03, 0.0], angular_velocity=[0.02, 0, 0])
        )


def test_every_joint_ideal_torque_is_the_default_path_bit_for_bit():
    runs = []
    for actuator in ("", "ideal_torque", "slew=ideal_torque, elbow=ideal_torque"):
        sim = _simulation(actuator=actuator, hydraulic_bore="slew=-1")  # hydraulic sizes unused: not read
        assert sim.hydraulics is None and sim.valve_commands is None
        _still_deck(sim, 5)
        for _ in range(5):
            assert sim.offer_command("pd", sim.t_ns, [], [10.0, 2000.0, 3000.0]) is None
            sim.step()
        runs.append((sim.q.tobytes(), sim.v.tobytes(), sim.effort.tobytes(), sim.stepping_note()))
    assert runs[0] == runs[1] == runs[2]


def test_valve_currents_drive_the_valves_and_bad_ones_are_counted_and_the_run_goes_on():
    sim = _simulation(actuator="shoulder=hydraulic, elbow=hydraulic", command_delay_steps=0)
    assert [a.joint for a in sim.hydraulics.actuators] == ["shoulder", "elbow"]
    _still_deck(sim, 6)
    gravity = sim.arm.dynamics.gravity_torque(sim.q, sim.current_base())
    assert sim.offer_command("pd", 0, [], gravity) is None
    sim.step()
    # Valve command: N m for the ideal slew, mA for shoulder and elbow.
    assert sim.offer_valve_command("pd", sim.t_ns, ["slew", "shoulder", "elbow"], [0.0, 5.0, -5.0]) is None
    before = list(sim.hydraulics.state)
    sim.step()
    spool = sim.hydraulics.state[0::4]
    assert spool[0] > before[0] and spool[1] < before[4]  # each spool moved toward its current
    reading = {r[0]: r for r in sim.hydraulics.readings(sim.q.tolist(), sim.v.tolist())}
    assert reading["shoulder"][6] == 5.0 and reading["elbow"][6] == -5.0
    reason = sim.offer_valve_command("pd", sim.t_ns, [], [0.0, math.nan, 1.0])
    assert reason is not None and "non-finite" in reason
    sim.step()  # the previous valid valve command stays in force
    assert sim.status()["rejected_valve_commands"] == 1
    assert ("valve command(s)", 1, sim.valve_commands.last_rejection) in sim.rejections()
    assert np.isfinite(sim.q).all() and sim.steps == 3


def test_a_valve_command_goes_through_the_command_delay_line():
    sim = _simulation(command_delay_steps=1)
    _still_deck(sim, 4)
    gravity = sim.arm.dynamics.gravity_torque(sim.q, sim.current_base())
    for _ in range(2):
        assert sim.offer_command("pd", sim.t_ns, [], gravity) is None
        sim.step()
    assert sim.offer_valve_command("pd", sim.t_ns, [], [1.0, 2.0, 3.0]) is None
    sim.step()  # acts over the torque decision of the state before
    currents = [r[6] for r in sim.hydraulics.readings(sim.q.tolist(), sim.v.tolist())]
    assert currents != [1.0, 2.0, 3.0]
    assert sim.offer_valve_command("pd", sim.t_ns, [], [1.0, 2.0, 3.0]) is None
    sim.step()  # now the valve command of the state before acts
    assert [r[6] for r in sim.hydraulics.readings(sim.q.tolist(), sim.v.tolist())] == [1.0, 2.0, 3.0]


def test_a_valve_command_without_hydraulic_joints_is_refused():
    sim = _simulation(actuator="")
    assert "hydraulic joint" in sim.offer_valve_command("pd", 0, [], [0.0, 0.0, 0.0])


def test_a_start_outside_the_cylinder_stroke_is_refused():
    with pytest.raises(ConfigurationError, match="parameter 'initial_positions'.*cylinder's stroke"):
        _simulation(initial_positions="elbow=1.45")


def test_a_chamber_emptying_into_cavitation_stays_finite():
    """Full valve currents swing the arm until a chamber empties faster than it is fed:
    near p_cav the softening fluid makes the pressure decay ~1000x stiffer (beta_e' =
    beta / p_air), which the per-step sub-step count must follow, else RK4 diverges."""
    sim = _simulation()
    run = _track(sim, 200, current=20.0)
    hyd = sim.hydraulics
    pressures = np.array([s for _, _, s in run])[:, [2, 3, 6, 7, 10, 11]]
    floor = hyd.actuators[0].cylinder.cavitation_pressure
    assert np.isfinite(pressures).all()
    assert pressures.min() < 1e5  # a chamber did reach cavitation
    assert pressures.min() >= floor
    assert pressures.max() < 2.0 * hyd.actuators[0].supply

"""Joint friction in the simulator step: a Coulomb-braked rotor against its closed form,
and the refusal of friction too stiff for the step to settle."""

import numpy as np
import pytest
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import resolve

from arm_deck_samples import deck_sample
from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation

INERTIA = 424.0  # kg m^2 about the vertical axis: the rotor's only inertia that moves
COULOMB = 300.0  # N m
SPEED = 0.05  # rad/s at the start

# A slew-only arm: a disc turning about the deck vertical, so neither gravity nor the
# deck's motion (kept still here) acts on its one joint.
ROTOR_URDF = f"""<?xml version="1.0"?>
<robot name="rotor">
  <link name="base"/>
  <link name="disc">
    <inertial><origin xyz="0 0 0"/><mass value="100"/>
      <inertia ixx="200" ixy="0" ixz="0" iyy="200" iyz="0" izz="{INERTIA}"/></inertial>
  </link>
  <joint name="slew" type="revolute">
    <parent link="base"/><child link="disc"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1000" velocity="1"/>
  </joint>
</robot>
"""


@pytest.fixture
def rotor_file(tmp_path):
    path = tmp_path / "rotor.urdf"
    path.write_text(ROTOR_URDF)
    return str(path)


def _rotor(rotor_file, **overrides):
    params = resolve(
        SIMULATOR_PARAMETERS,
        {
            "model": "urdf",
            "urdf_path": rotor_file,
            "payload_mass": 0.0,
            "controllers": "pd",
            "coulomb_friction": f"slew={COULOMB}",
            "initial_velocities": f"slew={SPEED}",
            **overrides,
        },
    )
    return ArmSimulation(load_arm(params), params)


def _coast(simulation, seconds, efforts=(0.0,)):
    steps = int(round(seconds / simulation.dt))
    for k in range(2 * steps + 1):
        simulation.deck.add(k * simulation.dt_ns // 2, deck_sample())
    for _ in range(steps):
        simulation.offer_command("pd", simulation.t_ns, [], list(efforts))
        simulation.step()


def test_coulomb_braked_rotor_stops_at_the_closed_form_distance(rotor_file):
    simulation = _rotor(rotor_file, dt=0.001)
    _coast(simulation, 1.0)
    # Constant braking torque f_c: stops after v0 I / f_c = 0.07 s, at v0^2 I / (2 f_c).
    # The tanh smoothing (v_c = 1e-3 rad/s) adds about v_c^2 I / f_c ~ 1e-6 rad: 0.1 % of it.
    stop = SPEED**2 * INERTIA / (2 * COULOMB)
    assert simulation.q[0] == pytest.approx(stop, rel=1e-3)
    assert abs(simulation.v[0]) < 1e-9


def test_friction_too_stiff_for_the_step_is_refused_with_the_coulomb_velocity_that_works(rotor_file):
    # At dt = 10 ms the smoothed Coulomb slope f_c / v_c on this inertia decays 7 times
    # faster than RK4 can follow: the joint would creep on instead of stopping.
    with pytest.raises(ConfigurationError) as refused:
        _rotor(rotor_file)
    text = str(refused.value)
    assert "joint friction is too stiff for rk4 at dt = 0.01 s" in text
    advised = float(text.split("raise coulomb_velocity to at least ")[1].split()[0])
    # 2.785 (RK4's real-axis limit) = f_c dt / (I v_c); found to 0.1 %, rounded up to 3 digits
    assert 0 <= advised / (COULOMB * 0.01 / (INERTIA * 2.785)) - 1 < 5e-3
    simulation = _rotor(rotor_file, coulomb_velocity=advised)  # as printed, it is accepted
    _coast(simulation, 5.0)
    assert abs(simulation.v[0]) < 1e-6  # settles: this is what the refusal protects


def test_the_coupled_arms_friction_is_checked_as_a_whole():
    # Equal Coulomb friction on the 3 coupled joints of the packaged arm (no gravity, so
    # only friction stops it): the joints' inertia coupling makes the damping's fastest
    # mode faster than any joint's own (diagonal) rate; 100 N m passed a per-joint check
    # and crept on for ever at the default coulomb_velocity.
    params = {
        "gravity": 0.0,
        "coulomb_friction": "slew=100, shoulder=100, elbow=100",
        "controllers": "pd",
        "initial_velocities": "slew=0.02, shoulder=-0.02, elbow=0.03",
    }
    with pytest.raises(ConfigurationError, match="joint friction is too stiff") as refused:
        ArmSimulation(load_arm(resolve(SIMULATOR_PARAMETERS, params)), resolve(SIMULATOR_PARAMETERS, params))
    advised = float(str(refused.value).split("at least ")[1].split()[0])
    params = resolve(SIMULATOR_PARAMETERS, {**params, "coulomb_velocity": advised})
    simulation = ArmSimulation(load_arm(params), params)
    _coast(simulation, 10.0, efforts=[0.0, 0.0, 0.0])
    assert np.abs(simulation.v).max() < 1e-6


def test_semi_implicit_euler_has_its_own_limit(rotor_file):
    with pytest.raises(ConfigurationError, match="too stiff for semi_implicit_euler at dt = 0.003 s"):
        _rotor(rotor_file, dt=0.003, integrator="semi_implicit_euler")
    _rotor(rotor_file, dt=0.003)  # RK4 resolves it at that step

"""A user's URDF with unusable joint limits is refused before Pinocchio sees it, in one line.

URDF lets effort and velocity default to 0 and lower/upper to 0/0; the simulator clamps
commands to the effort limit, stops the run above the speed limit and stops joints at
their position limits, so those defaults would silently freeze the arm. urdfdom itself
rejects a missing <limit> or a non-numeric value only with several lines on stderr and
Pinocchio's "does not contain a valid URDF model".
"""

import numpy as np
import pytest
from conftest import python_module
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import resolve

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS

SHOULDER_LIMIT = '<limit lower="-2.5" upper="2.0" effort="300" velocity="1.5"/>'
SLIDE_LIMIT = '<limit lower="-0.2" upper="0.4" effort="800" velocity="0.25"/>'
URDF = f"""<?xml version="1.0"?>
<robot name="crane">
  <link name="base_link"/>
  <link name="boom"><inertial><origin xyz="0.5 0 0"/><mass value="20"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial></link>
  <link name="hook"><inertial><origin xyz="0 0 0"/><mass value="5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="boom"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>{SHOULDER_LIMIT}</joint>
  <joint name="slide" type="prismatic"><parent link="boom"/><child link="hook"/>
    <origin xyz="1 0 0"/><axis xyz="1 0 0"/>{SLIDE_LIMIT}</joint>
</robot>
"""


def _write(tmp_path, text):
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    return str(path)


def test_valid_user_urdf_loads_with_its_own_limits(tmp_path):
    arm = load_arm(resolve(SIMULATOR_PARAMETERS, {"model": "urdf", "urdf_path": _write(tmp_path, URDF)}))
    assert arm.joint_names == ["shoulder", "slide"]
    # Exact: the URDF's decimal text parses to these doubles in both parsers.
    assert arm.effort_limits.tolist() == [300.0, 800.0]
    assert arm.velocity_limits.tolist() == [1.5, 0.25]
    assert np.array_equal(arm.lower_limits, [-2.5, -0.2]) and np.array_equal(arm.upper_limits, [2.0, 0.4])


def _changed(old, new):
    assert URDF.count(old) == 1
    return URDF.replace(old, new)


@pytest.mark.parametrize(
    "text, message",
    [
        # A movable joint without <limit>.
        (
            _changed(SLIDE_LIMIT, ""),
            "URDF joint 'slide' (prismatic) has no <limit>; the simulator needs its effort, "
            "velocity, lower and upper limits",
        ),
        # Each of the four attributes missing (URDF would default it to 0).
        (_changed('effort="300" ', ""), "URDF joint 'shoulder' (revolute): <limit> has no 'effort'"),
        (_changed('velocity="0.25"', ""), "URDF joint 'slide' (prismatic): <limit> has no 'velocity'"),
        (_changed('lower="-2.5" ', ""), "URDF joint 'shoulder' (revolute): <limit> has no 'lower'"),
        (_changed('upper="0.4" ', ""), "URDF joint 'slide' (prismatic): <limit> has no 'upper'"),
        # Effort and velocity: finite and > 0, in the joint type's units.
        (
            _changed('effort="300"', 'effort="0"'),
            "joint 'shoulder' (revolute): <limit effort='0'>; allowed: a finite number > 0 in N m",
        ),
        (
            _changed('velocity="0.25"', 'velocity="-0.25"'),
            "joint 'slide' (prismatic): <limit velocity='-0.25'>; allowed: a finite number > 0 in m/s",
        ),
        (
            _changed('effort="800"', 'effort="1e999"'),
            "joint 'slide' (prismatic): <limit effort='1e999'>; allowed",
        ),
        # Text urdfdom's number parser refuses, though Python's float() would take some of it.
        (
            _changed('effort="300"', 'effort="heavy"'),
            "joint 'shoulder' (revolute): <limit effort='heavy'>; allowed",
        ),
        (
            _changed('velocity="1.5"', 'velocity="inf"'),
            "joint 'shoulder' (revolute): <limit velocity='inf'>; allowed",
        ),
        (
            _changed('velocity="1.5"', 'velocity=" 1.5"'),
            "joint 'shoulder' (revolute): <limit velocity=' 1.5'>; allowed",
        ),
        (
            _changed('effort="800"', 'effort="8_00"'),
            "joint 'slide' (prismatic): <limit effort='8_00'>; allowed",
        ),
        # Position limits: finite, lower < upper.
        (
            _changed('lower="-2.5"', 'lower="nan"'),
            "joint 'shoulder' (revolute): <limit lower='nan'>; allowed: a finite number in rad",
        ),
        (
            _changed('upper="0.4"', 'upper="1e400"'),
            "joint 'slide' (prismatic): <limit upper='1e400'>; allowed: a finite number in m",
        ),
        (
            _changed('lower="-0.2"', 'lower="0.4"'),
            "joint 'slide' (prismatic): <limit lower='0.4' upper='0.4'>; allowed: lower < upper",
        ),
        (
            _changed('lower="-2.5"', 'lower="2.5"'),
            "joint 'shoulder' (revolute): <limit lower='2.5' upper='2.0'>; allowed: lower < upper",
        ),
    ],
)
def test_unusable_limits_refused_in_one_line_before_pinocchio(tmp_path, capfd, text, message):
    with pytest.raises(ConfigurationError) as error:
        load_arm({"model": "urdf", "urdf_path": _write(tmp_path, text)})
    assert message in str(error.value) and "\n" not in str(error.value), str(error.value)
    # urdfdom prints its own errors to stderr: none means the refusal came first.
    assert capfd.readouterr().err == ""


def test_simulator_node_exits_2_with_the_one_line(spawn, tmp_path):
    path = _write(tmp_path, _changed('effort="300"', 'effort="0"'))
    proc = spawn(
        python_module(
            "arm_dynamics_pkg.simulator_node", "--ros-args", "-p", "model:=urdf", "-p", f"urdf_path:={path}"
        ),
        name="simulator",
    )
    assert proc.wait(timeout=30) == 2, proc.output()
    lines = [line for line in proc.output().splitlines() if line.strip()]
    assert len(lines) == 1 and "URDF joint 'shoulder' (revolute): <limit effort='0'>" in lines[0], lines

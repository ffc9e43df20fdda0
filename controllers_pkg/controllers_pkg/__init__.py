"""Joint torque controllers (PD, RLC, adaptive RLC, ship-motion feedforward, gravity hold).

Python API (pure, no rclpy; the nodes and the in-process runner use exactly this):
- `laws.CONTROLLER_NAMES`, `laws.make_law(name, params, arm) -> ControlLaw` (contract in
  laws.base: set_target, start, update, last_fault); one module per law in laws/;
  parameter tables in controller_parameters.
- `setpoints.SetpointResolver(arm)`: joint / deck / world setpoints to joint targets.
- `deck_estimation.ImuDeckEstimator`: the deck sample from /ship/imu readings.
- `pd_design`: gains and loop margins; `pd_design` command (design_command).
Nodes: pd, rlc, adaptive_rlc, ship_ff, gravity_hold (controller_node, a shell over
controller_core.ControllerCore, which the in-process runner drives too).
"""

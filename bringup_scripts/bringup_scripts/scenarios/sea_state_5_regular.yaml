# The paper's first experiment (Sec. IV, Figs. 6-7): one sinusoid per DOF at the 6 s
# period of sea state 5. Amplitudes and phases are the coastal patrol preset's response
# (ship_motion_pkg parametric RAOs) to a 7 ft (H1/3) wave of 6 s from 135 deg, i.e.
# wave amplitude 1.0668 m; order surge, sway, heave [m], roll, pitch, yaw [rad].
/**:
  ros__parameters:
    use_sim_time: true
    gravity: 9.80665
    dt: 0.01
    # Steps between the state a command answers and when it acts (simulator and controller
    # design share it): 1, a real controller's computation step (docs/controllers.md).
    command_delay_steps: 1
    # The arm, shared so the simulator and every controller load the same model.
    model: strength_amplifier_3dof
    payload_mass: 226.8               # 500 lb
    # Every controller holds the same target (the simulator's initial pose), so a switch
    # changes the law, not the position held (setpoint_frame none would hold wherever
    # the arm is when the new controller takes over).
    setpoint_frame: joint
    setpoint: [0.0, 0.3, 0.2]
sea_state:
  ros__parameters:
    motion_model: regular
    regular_amplitudes: [0.463, 0.463, 0.734, 0.1478, 0.0647, 0.0413]
    regular_periods: [6.0, 6.0, 6.0, 6.0, 6.0, 6.0]
    regular_phases: [1.57, -1.57, 0.0, 2.1, -1.6, 0.0]
    publish_rate: 200.0
    lookahead: 1.0
simulator:
  ros__parameters:
    # The hold pose: boom 17 deg aft of vertical, forearm 11 deg up, tip 2.7 m out.
    initial_positions: "slew=0.0, shoulder=0.3, elbow=0.2"
    mode: lockstep
    active_controller: pd
    watchdog_policy: hold

# Sea state 4 of Table 1 (midpoints of its ranges, Bretschneider with the mean period),
# coastal patrol preset, bow-quartering seas, 500 lb payload held relative to the deck.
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
    motion_model: irregular
    sea_state: 4
    spectrum: bretschneider
    vessel: coastal_patrol
    wave_heading: 2.356194490192345   # 135 deg: waves from the starboard bow
    ship_speed: 0.0
    component_count: 200
    seed: 1
    publish_rate: 200.0               # 2 / dt: RK4's half steps fall on the sample grid
    lookahead: 1.0
simulator:
  ros__parameters:
    # The hold pose: boom 17 deg aft of vertical, forearm 11 deg up, tip 2.7 m out.
    initial_positions: "slew=0.0, shoulder=0.3, elbow=0.2"
    mode: lockstep
    active_controller: pd
    watchdog_policy: hold

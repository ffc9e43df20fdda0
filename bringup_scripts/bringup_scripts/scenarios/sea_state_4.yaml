# Sea state 4 of Table 1 (midpoints of its ranges, Bretschneider with the mean period),
# coastal patrol preset, bow-quartering seas, 500 lb payload held relative to the deck.
/**:
  ros__parameters:
    use_sim_time: true
    gravity: 9.80665
    dt: 0.01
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
    model: strength_amplifier_3dof
    payload_mass: 226.8               # 500 lb
    mode: lockstep
    active_controller: pd
    watchdog_policy: hold

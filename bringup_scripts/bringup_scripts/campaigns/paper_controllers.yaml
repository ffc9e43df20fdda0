# The paper's sea state 5 (Sec. IV, Figs. 8-9: irregular waves, H1/3 = 7 ft, mean period
# 6 s, the packaged sea_state_5_irregular) from every heading between following (0 deg)
# and head seas (180 deg) every 15 deg, for each of the four compensating controllers:
# 13 x 4 = 52 cases of the paper's 120 s.
name: paper_controllers
scenario: sea_state_5_irregular
duration: 120
grid:
  controller: [pd, rlc, adaptive_rlc, ship_ff]
  wave_heading: {from: 0, to: 180, step: 15, unit: deg}

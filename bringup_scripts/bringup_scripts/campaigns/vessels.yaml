# Every vessel of the paper's Table 3 in sea states 4, 5 and 6 (Table 1 midpoints), in the
# base scenario's bow-quartering seas (135 deg) under PD: 10 x 3 = 30 cases of 120 s.
name: vessels
scenario: sea_state_5_irregular
duration: 120
grid:
  vessel: [aircraft_carrier, queen_elizabeth_ii, battleship, amphibious_assault, ammunition_ship,
           command_ship, cruiser_destroyer, frigate, rescue_salvage, coastal_patrol]
  sea_state: {from: 4, to: 6}

# Scale benchmark: 1000 rigid AGVs on a 100 MHz cell (273 PRBs per slot), grid formation.
robots:
  count: 1000
  layout: uniform
  square: 120
  model: rigid
formation:
  shape: grid
  spacing: 1.9  # >= the slot pitch: body diagonal + 2 x look-ahead + clearance
controller:
  kappa: 0.004
network:
  bandwidth: 100MHz
  # 1000 robots need 2000 UL PRBs and then 2000 DL PRBs within one 10 ms period: 8 UL slots then
  # 12 DL slots of 273 PRBs carry them (a repeating 5-slot pattern leaves too little DL after
  # the last uplink).
  pattern: UUUUUUUUDDDDDDDDDDDD
scheduler:
  scheme: 2
  table_runs: 20
simulation:
  horizon: 5s
  physics_dt: 1ms

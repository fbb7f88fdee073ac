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
  pattern: UUDUD
scheduler:
  scheme: 2
  table_runs: 20
simulation:
  horizon: 5s
  physics_dt: 1ms

# A crossing: two groups of 8 wheeled AGVs (MiR100-like) swap sides through each other, every
# robot head-on with the one on its row. robots.safety.mode: barrier keeps them apart (the
# right-hand rule resolves the head-on meetings); set it to off to see the contacts it prevents,
# or to fields for laser-scanner fields that only stop and slow (docs/safety.md).
robots:
  count: 16
  layout: csv
  csv: crossing_16_start.csv
  model: wheeled
  v_max: 1.5
  a_max: 1.0
  lookahead: 0.3
  collisions: true
  safety:
    mode: barrier
formation:
  shape: csv
  csv: crossing_16_slots.csv
  assignment: given
controller:
  kappa: 0.05
network:
  pattern: UUUDD
  backhaul:
    sigma: 1ms
scheduler:
  scheme: 1
  table_runs: 100
simulation:
  horizon: 30s
  physics_dt: 1ms
  seed: 1

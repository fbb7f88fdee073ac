# 80 wheeled AGVs (MiR100-like: 0.89 x 0.58 m, 67 kg, 1.5 m/s, 1 m/s^2) in Bullet (chassis, two motor-driven wheels, casters), meeting
# in a circle formation around their centroid; robot-robot collisions on. kappa is lower than
# the paper's so the loop is well inside its stability margin with speed limits.
robots:
  count: 80
  layout: uniform
  square: 30
  model: wheeled
  safety:
    mode: barrier
  v_max: 1.5
  a_max: 1.0
  lookahead: 0.3
  collisions: true
formation:
  shape: circle
  # On this circle the bearing rule collides less than the optimal assignment (seeds 1-10, 20 s,
  # no safety layer: 5 contact episodes against 8; equal with the barrier): docs/scenes.md.
  assignment: bearing
controller:
  kappa: 0.1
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

# Rendezvous at a gain a real AGV can follow, where physics matters: 80 wheeled AGVs on a 3 m
# grid meet at kappa = 0.0025 /s (commands below v_max after the first second), on a slippery
# floor (friction 0.15), over 25 s. Each physical effect then shows on its own in the ablation
# (fleet AUC, 2 seeds: limits +65%, rigid body +0.5%, wheels +3.2%, collisions +16%), while the
# network costs about 0.2% (the loop is 400x slower than its delay).
robots:
  count: 80
  layout: grid
  spacing: 3
  model: wheeled
  safety:
    mode: barrier
  friction: 0.15
controller:
  kappa: 0.0025
network:
  pattern: UUUDD
  backhaul:
    sigma: 1ms
scheduler:
  scheme: 1
  table_runs: 100
simulation:
  horizon: 25s
  physics_dt: 1ms
  seed: 1

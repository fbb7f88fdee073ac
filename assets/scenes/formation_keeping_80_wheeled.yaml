# Precision formation keeping, where the network matters: 80 wheeled AGVs hold a circle
# formation, each starting up to 5 mm off its slot (the disturbance), at kappa N tau = 0.4. The
# corrections need fast, small moves, so the loop's delay and losses show at every physical
# level: with a perfect network the fleet AUC is 29-35% lower (Q_net 0.65-0.71, seeds 1-5;
# 0.75-0.82 with the tyre model or simulation.solver_iterations: 400). At
# larger offsets the acceleration limit takes over; at kappa N tau = 1 it saturates outright.
robots:
  count: 80
  layout: slots
  jitter: 0.005
  model: wheeled
  safety:
    mode: barrier
formation:
  shape: circle
controller:
  kappa: 0.5
network:
  pattern: UUUDD
  backhaul:
    sigma: 1ms
scheduler:
  scheme: 1
  table_runs: 100
simulation:
  horizon: 3s
  physics_dt: 1ms
  seed: 1

# The paper's set-up, case d1 (backhaul sigma 0.25 ms): 80 ideal robots in a 20 m square,
# 50 MHz at 30 kHz SCS, UUUDD, MCS 7, 640 B each way every 10 ms, scheme 1 (max QoC).
robots:
  count: 80
  layout: uniform
  square: 20
  model: ideal
controller:
  kappa: 1.25
  topology: complete
  on_loss: hold
network:
  mu: 1
  bandwidth: 50MHz
  period: 10ms
  pattern: UUUDD
  mcs: 7
  payload: 640B
  dimensioning: rate
  q_ul: 0.99
  q_dl: 0.99
  reliability_rule: alloc
  backhaul:
    law: gaussian
    mean: 0.5ms
    sigma: 0.25ms
    bound: truncate
scheduler:
  scheme: 1
  table_runs: 300
simulation:
  horizon: 2s
  physics_dt: 0.5ms
  seed: 1

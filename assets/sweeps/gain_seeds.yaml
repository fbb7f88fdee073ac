# The paper's d1 cell (80 ideal robots, scheme 1) over the consensus gain kappa and two
# reliability targets, 8 seeds per point: the fleet AUC and QoC with their 95% CIs.
#   qocsim sweep assets/sweeps/gain_seeds.yaml --out out/gain_seeds
base: ../scenes/paper_d1.yaml
set:
  simulation.horizon: 2s
compute: run
axes:
  - key: controller.kappa
    range: {from: 0.25, to: 1.5, step: 0.25}
  - zip:
      - {key: network.q_ul, values: [0.9, 0.99]}
      - {key: network.q_dl, values: [0.9, 0.99]}
seeds: {from: 1, count: 8}
metrics: [fleet_auc, settling_time_mean_s, qoc_mean, uplink_lost, late, downlink_lost]
outputs: [metrics, curves]

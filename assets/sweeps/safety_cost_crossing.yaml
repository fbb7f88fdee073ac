# The cost of safety on the crossing (16 AGVs swap sides, head-on in pairs): the fleet AUC,
# contacts and safety interventions with the safety layer off, scanner fields and the barrier
# filter, against the loop's backhaul delay and link reliability (docs/safety.md).
#   qocsim sweep assets/sweeps/safety_cost_crossing.yaml --out out/safety_cost_crossing
base: ../scenes/crossing_16_wheeled.yaml
compute: run
axes:
  - key: robots.safety.mode
    values: [off, fields, barrier]
  - key: network.backhaul.mean
    values: [0.5ms, 3ms, 6ms]
  - zip:
      - {key: network.q_ul, values: [0.99, 0.9, 0.75]}
      - {key: network.q_dl, values: [0.99, 0.9, 0.75]}
seeds: {from: 1, count: 3}
metrics: [fleet_auc, contact_episodes, contact_pairs, max_closing_speed_mps, safety_interventions,
          safety_stopped_robot_s, deadlocks, deadlocked_at_end, least_gap_m,
          final_max_disagreement_m, uplink_lost, late, downlink_lost]
outputs: [metrics]

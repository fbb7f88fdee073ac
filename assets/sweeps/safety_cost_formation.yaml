# The cost of safety on the 80-AGV circle formation (formation_80_wheeled, 30 s): the fleet AUC,
# contacts and safety interventions with the safety layer off, scanner fields and the barrier
# filter, against the loop's backhaul delay and link reliability (docs/safety.md).
#   qocsim sweep assets/sweeps/safety_cost_formation.yaml --out out/safety_cost_formation
base: ../scenes/formation_80_wheeled.yaml
compute: run
axes:
  - key: robots.safety.mode
    values: [off, fields, barrier]
  - key: network.backhaul.mean
    values: [0.5ms, 3ms, 6ms]
  - zip:
      - {key: network.q_ul, values: [0.99, 0.9, 0.75]}
      - {key: network.q_dl, values: [0.99, 0.9, 0.75]}
seeds: {from: 1, count: 2}
metrics: [fleet_auc, contact_episodes, contact_pairs, max_closing_speed_mps, safety_interventions,
          safety_stopped_robot_s, deadlocks, deadlocked_at_end, least_gap_m,
          final_max_disagreement_m, uplink_lost, late, downlink_lost]
outputs: [metrics]

# The benchmark suite: `qocsim benchmark [--suite quick|full] [--only NAME] --out DIR`.
# Each benchmark is a shipped scene with overrides, run over seeds 1..seeds (each seed is
# `qocsim run SCENE --seed s --no-reference`); its metrics and the plan's objective are compared
# with reference.json by their 95% CIs. README.md says what each one is for.
# The quick suite (every benchmark < 5 s on 2 cores) runs in CI; the full suite adds the large
# and slow ones. Regenerate the reference (a reviewed commit):
#   qocsim benchmark --suite full --write-reference assets/benchmarks/reference.json
benchmarks:
  - name: rendezvous_8_ideal
    purpose: the smallest fleet, kappa N tau = 1 on the paper's d1 cell
    scene: ../scenes/paper_d1.yaml
    set: {robots.count: 8, controller.kappa: 12.5}
    seeds: 10
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s, uplink_lost, late, downlink_lost]
  - name: paper_d1_80_ideal
    purpose: the paper's case d1 (sigma 0.25 ms), scheme 1, alloc rule
    scene: ../scenes/paper_d1.yaml
    seeds: 5
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s, uplink_lost, late, downlink_lost]
  - name: paper_d2_80_ideal_e2e
    purpose: the paper's case d2 (sigma 1 ms) under the e2e reliability rule
    scene: ../scenes/paper_d2.yaml
    set: {network.reliability_rule: e2e}
    seeds: 5
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s, uplink_lost, late, downlink_lost]
  - name: paper_d2_scheme2_min_delay
    purpose: scheme 2 (min delay) on d2
    scene: ../scenes/paper_d2.yaml
    set: {scheduler.scheme: 2}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, late, unstable_robots, uplink_lost]
  - name: paper_d2_scheme3_max_delay
    purpose: scheme 3 (max delay) on d2
    scene: ../scenes/paper_d2.yaml
    set: {scheduler.scheme: 3}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, late, unstable_robots, uplink_lost]
  - name: paper_d2_scheme4_sota
    purpose: scheme 4 (min delay with Q > 0) on d2
    scene: ../scenes/paper_d2.yaml
    set: {scheduler.scheme: 4}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, late]
  - name: paper_d1_80_bursty
    purpose: the d1 cell with Gilbert-Elliott losses (the same 1% per direction, bursts of 10)
    scene: ../scenes/paper_d1.yaml
    set: {network.loss_model: gilbert_elliott, network.loss_burst: 10}
    seeds: 8
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s, uplink_lost, late, downlink_lost]
  - name: lossless_80_ideal
    purpose: a perfect link (no loss, no backhaul delay; the slot plan's delay remains)
    scene: ../scenes/paper_d1.yaml
    set: {network.q_ul: 1, network.q_dl: 1, network.backhaul.law: constant, network.backhaul.mean: 0s}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s, late]
  - name: ring_80_limited
    purpose: the ring topology with speed- and acceleration-limited unicycles
    scene: ../scenes/paper_d1.yaml
    set: {controller.topology: ring, robots.model: limited, scheduler.table_method: montecarlo,
          scheduler.table_runs: 20}
    seeds: 2
    suite: quick
    metrics: [fleet_auc, qoc_mean, saturation_share, point_peak_speed_mps]
  - name: grid_80_ideal
    purpose: the grid topology
    scene: ../scenes/paper_d1.yaml
    set: {controller.topology: grid, scheduler.table_method: montecarlo, scheduler.table_runs: 20}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s]
  - name: random_geometric_80_ideal
    purpose: a random geometric graph (radius 8 m) over the layout of 40 robots
    scene: ../scenes/paper_d1.yaml
    set: {controller.topology: random_geometric, controller.radius: 8, robots.count: 40,
          controller.kappa: 2.5, scheduler.table_method: montecarlo, scheduler.table_runs: 10}
    seeds: 2
    suite: quick
    metrics: [fleet_auc, qoc_mean, settling_time_mean_s]
  - name: measured_80_ideal
    purpose: the measured 5G network (DETERMINISTIC6G 2a), per-packet delays, apply_if_newer
    scene: ../scenes/measured_5g_midband.yaml
    set: {controller.late_command: apply_if_newer, network.period: 20ms, controller.kappa: 0.625,
          scheduler.table_runs: 20}
    seeds: 5
    suite: quick
    metrics: [fleet_auc, qoc_mean, late, applied_late, out_of_order]
  - name: formation_80_wheeled
    purpose: formation keeping with hinged-wheel AGVs in Bullet (collisions, slip)
    scene: ../scenes/formation_keeping_80_wheeled.yaml
    seeds: 2
    suite: full
    metrics: [fleet_auc, qoc_mean, contact_episodes, body_peak_speed_mps, drive_peak_accel_mps2, peak_step_accel_mps2]
  - name: formation_80_tyre
    purpose: the same formation with the tyre-force model
    scene: ../scenes/formation_keeping_80_wheeled.yaml
    set: {robots.model: tyre}
    seeds: 3
    suite: quick
    metrics: [fleet_auc, qoc_mean, contact_episodes, body_peak_speed_mps, drive_peak_accel_mps2, peak_step_accel_mps2]
  - name: rendezvous_80_rigid
    purpose: rigid-body AGVs (force and torque tracking) meeting on the d1 cell
    scene: ../scenes/paper_d1.yaml
    set: {robots.model: rigid}
    seeds: 2
    suite: full
    metrics: [fleet_auc, qoc_mean, contact_episodes, body_peak_speed_mps]
  - name: rendezvous_1000_rigid
    purpose: scale, 1000 rigid AGVs
    scene: ../scenes/benchmark_1000_rigid.yaml
    seeds: 2
    suite: full
    metrics: [fleet_auc, qoc_mean, contact_episodes]
  - name: measured_10000_ideal
    purpose: scale, 10,000 ideal robots over the measured network (no slot plan to dimension)
    scene: ../scenes/measured_5g_midband.yaml
    set: {robots.count: 10000, robots.square: 200, controller.kappa: 0.005, network.period: 20ms,
          controller.late_command: apply_if_newer, scheduler.table_runs: 2}
    seeds: 2
    suite: full
    metrics: [fleet_auc, qoc_mean, late]

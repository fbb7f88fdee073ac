# The QoC table of the paper's d1 scene against the control period: one table per period, each
# the scene's (its curves, gain, runs from scheduler.table_runs).
#   qocsim sweep assets/sweeps/table_period.yaml --out out/table_period
base: ../scenes/paper_d1.yaml
set:
  scheduler.table_runs: 100
compute: table
axes:
  - key: network.period
    values: [10ms, 20ms]

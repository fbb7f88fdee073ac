# The slot plan of the paper's d1 cell for each scheme and TDD pattern: the objective, the
# solver's status, the mean predicted QoC and loop delay per robot (one plan per point).
#   qocsim sweep assets/sweeps/schemes_patterns.yaml --out out/schemes
base: ../scenes/paper_d1.yaml
compute: plan
axes:
  - key: scheduler.scheme
    values: [1, 2, 3, 4]
  - key: network.pattern
    values: [UUUDD, UDUUD, UUDDD]

# 80 ideal robots over a measured 5G network (docs/model.md §4b, docs/measured_networks.md):
# one-way uplink and downlink delays of a 5G standalone trial network (3.7 GHz, 100 MHz;
# DETERMINISTIC6G PD-Wireless-5G-2a) and the response time of a cloudified robot-control
# application under SCHED_FIFO as D_back (ProcessingDelayDistribution2). The files are shipped
# unmodified under assets/data/deterministic6g with their licenses (CC BY-ND 4.0).
# The round trip (about 13.7 ms on average) is longer than the 10 ms period: with the paper's gain
# the commands come too late. Try controller.late_command: apply_if_newer, or a longer period.
robots:
  count: 80
  layout: uniform
  square: 20
  model: ideal
controller:
  kappa: 1.25
  late_command: drop
network:
  link: measured
  q_ul: 0.99
  q_dl: 0.99
  uplink:
    law: empirical
    histogram: ../data/deterministic6g/PD-Wireless-5G-2a/raw/5G-midband-Uplink_PD-Wireless-5G-2a.csv
    format: two_column
    unit: ms
  downlink:
    law: empirical
    histogram: ../data/deterministic6g/PD-Wireless-5G-2a/raw/5G-midband-Downlink_PD-Wireless-5G-2a.csv
    format: two_column
    unit: ms
  backhaul:
    law: empirical
    histogram: ../data/deterministic6g/ProcessingDelayDistribution2/raw/cloud_application_latency_histogram_fifo.csv
    format: counts_csv
    unit: us
scheduler:
  table_runs: 200
simulation:
  horizon: 2s

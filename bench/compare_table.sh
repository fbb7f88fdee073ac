#!/usr/bin/env bash
# qocsim vs the plain numpy baseline on the paper-size QoC-table work, in one run:
# N = 80, 1000 runs, T = 2 s, 21 delays 0..10 ms, deterministic + stochastic at sigma = 1 ms.
# Prints both wall times and their ratio. Usage: bench/compare_table.sh [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000}"
[ -x build/app/qocsim ] || scripts/build
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

start=$(date +%s.%N)
./build/app/qocsim table --curve deterministic,stochastic --runs "$runs" --robots 80 \
  --horizon 2s --sigma 1ms --threads 0 --out "$tmp/qocsim" >/dev/null 2>&1
qocsim_s=$(echo "$(date +%s.%N) - $start" | bc -l)

/usr/bin/python3 bench/qoc_table_baseline.py --runs "$runs" --json > "$tmp/numpy.json"
numpy_s=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$tmp/numpy.json")

printf 'work: N=80, %s runs, T=2 s, 21 delays, deterministic + stochastic (sigma 1 ms), %s cores\n' \
  "$runs" "$(nproc)"
printf 'qocsim table : %8.3f s\n' "$qocsim_s"
printf 'numpy        : %8.3f s\n' "$numpy_s"
printf 'ratio        : %8.1fx\n' "$(echo "$numpy_s / $qocsim_s" | bc -l)"

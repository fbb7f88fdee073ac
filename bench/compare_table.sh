#!/usr/bin/env bash
# qocsim vs the plain numpy baseline on the paper-size QoC-table work, in one run:
# N = 80, 1000 runs, T = 2 s, 21 delays 0..10 ms, deterministic + stochastic at sigma = 1 ms.
# Like with like: qocsim's Monte-Carlo method with the same runs as the numpy Monte-Carlo (the
# exact method, qocsim's default, is timed beside it). Prints the wall times and the ratios.
# Usage: bench/compare_table.sh [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000}"
[ -x build/app/qocsim ] || scripts/build
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

start=$(date +%s.%N)
./build/app/qocsim table --curve deterministic,stochastic --method montecarlo --runs "$runs" \
  --robots 80 --horizon 2s --sigma 1ms --threads 0 --out "$tmp/qocsim" >/dev/null 2>&1
qocsim_s=$(echo "$(date +%s.%N) - $start" | bc -l)
start=$(date +%s.%N)
./build/app/qocsim table --curve deterministic,stochastic --method exact --robots 80 \
  --horizon 2s --sigma 1ms --out "$tmp/exact" >/dev/null 2>&1
exact_s=$(echo "$(date +%s.%N) - $start" | bc -l)

/usr/bin/python3 bench/qoc_table_baseline.py --runs "$runs" --json > "$tmp/numpy.json"
numpy_s=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$tmp/numpy.json")

printf 'work: N=80, %s runs, T=2 s, 21 delays, deterministic + stochastic (sigma 1 ms), %s cores\n' \
  "$runs" "$(nproc)"
printf 'qocsim table, Monte-Carlo : %8.3f s\n' "$qocsim_s"
printf 'numpy, Monte-Carlo        : %8.3f s\n' "$numpy_s"
printf 'ratio, Monte-Carlo        : %8.1fx\n' "$(echo "$numpy_s / $qocsim_s" | bc -l)"
printf 'qocsim table, exact       : %8.3f s (the whole command)\n' "$exact_s"
printf 'ratio, exact vs qocsim MC : %8.1fx\n' "$(echo "$qocsim_s / $exact_s" | bc -l)"

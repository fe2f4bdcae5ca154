#!/usr/bin/env bash
# The speed of checkoutd where its users feel it (issue 15), as one table of
# medians against each bound, then every other Google Benchmark in build/bench.
#
#   deploy/bench.sh            everything (about 15 minutes on 2 cores)
#   deploy/bench.sh --table    only the table of bounds
#
# Each row: a median of at least 5 runs (7 for whole processes); the load average
# at the start of the row is printed beside it, since a loaded machine moves every
# number. Leaves no process behind: the API benchmark stops the checkoutd it starts.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CHECKOUT_BUILD_DIR:-$root/build}"
only_table=0
[ "${1:-}" = "--table" ] && only_table=1
cmake --build "$build" -j "$(nproc)" >/dev/null
cd "$root"   # benchmarks and tools read ../shared/data relative to the repository
rows=()
load() { cut -d' ' -f1 /proc/loadavg; }
median() { sort -g | awk '{v[NR] = $1} END {if (NR) print v[int((NR + 1) / 2)]; else print "n/a"}'; }
# counter NAME: the value of a Google Benchmark counter on a "_median" line.
counter() { grep -o "$1=[0-9.]*[kM]\?" | head -1 | sed "s/$1=//" | awk '/k$/ {sub("k", ""); $1 *= 1000} /M$/ {sub("M", ""); $1 *= 1e6} {print $1}'; }
add_row() { rows+=("$(printf '%-44s %12s %-14s %s' "$1" "$2" "$3" "$4")"); }

# 1. The API on the real checkoutd with SQLite, the client on the same cores.
l=$(load)
api=$("$build/bench/http_load_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_filter='(GetCheckout|RevalidateCheckout|LedgerItems)/connections:32' 2>/dev/null | grep _median || true)
add_row "GET checkout, 32 connections (req/s)" "$(grep BM_GetCheckout <<<"$api" | counter req_per_s)" ">= 5000" "load $l"
add_row "GET checkout, 32 connections (p99 us)" "$(grep BM_GetCheckout <<<"$api" | counter p99_us)" "<= 5000" "load $l"
add_row "GET checkout If-None-Match, 304 (req/s)" "$(grep BM_RevalidateCheckout <<<"$api" | counter req_per_s)" "" "load $l"
add_row "ledger items query, 32 connections (req/s)" "$(grep BM_LedgerItems <<<"$api" | counter req_per_s)" ">= 3000" "load $l"

# 2. The planner with a camera pose on a simulated frame, both views, 2 threads.
if [ -x "$build/bench/grasp_klingbeil_bench" ]; then
  l=$(load)
  plan=$("$build/bench/grasp_klingbeil_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_filter='PlanWithPose/both/2' 2>/dev/null | grep _median || true)
  add_row "plan with pose, both views, 2 threads (ms)" "$(awk '{print $2}' <<<"$plan" | head -1)" "<= 30" "load $l"
  # The same on a DEV frame without a pose: the table found in it, both views (issue 12).
  l=$(load)
  dev=$("$build/bench/grasp_klingbeil_bench" --benchmark_repetitions=7 --benchmark_report_aggregates_only=true \
    --benchmark_filter='BM_Plan/downsample2' 2>/dev/null | grep _median || true)
  add_row "plan on a DEV frame, no pose, 1 thread (ms)" "$(grep 'downsample2/1/' <<<"$dev" | awk '{print $2}')" "<= 30" "load $l"
  add_row "plan on a DEV frame, no pose, 2 threads (ms)" "$(grep 'downsample2/2/' <<<"$dev" | awk '{print $2}')" "<= 30" "load $l"
fi

# 3. checkout-grasp as a whole process on a DEV cloud, 7 runs.
cloud="$root/../shared/data/scenes/mosd_learn36.pcd"
if [ -x "$build/bin/checkout-grasp" ] && [ -f "$cloud" ]; then
  l=$(load)
  out=$(mktemp -d)
  ms=$(for i in 1 2 3 4 5 6 7; do
    /usr/bin/time -f "%e" -o "$out/t" "$build/bin/checkout-grasp" --input "$cloud" --threads 2 --json "$out/g.json" \
      >/dev/null 2>&1 && cat "$out/t"
  done | awk '{print $1 * 1000}' | median)
  rm -rf "$out"
  add_row "checkout-grasp whole process, DEV cloud (ms)" "$ms" "<= 60" "load $l"
  add_row "checkout-grasp shared libraries (ldd)" "$(ldd "$build/bin/checkout-grasp" | wc -l)" "" ""
fi

# 4. Fifty simulated single-item checkouts (evaluation seed), CHECKOUT_BENCH_SIM_RUNS times
#    (default 5, about 7 minutes on 2 cores): the median wall and CPU, and whether every
#    run ended every trial the same (the speed work must not change what it measures).
if [ -x "$build/bin/checkout-sim" ]; then
  l=$(load)
  runs="${CHECKOUT_BENCH_SIM_RUNS:-5}"
  sim_log="$build/bench-checkout-sim.log"
  walls=(); cpus=(); tables=()
  for r in $(seq "$runs"); do
    start=$(date +%s.%N)
    # CPU too (the simulator's and its reader workers'): the wall time moves with the load.
    cpu=$( { TIMEFORMAT='%U %S'; time "$build/bin/checkout-sim" checkout --scenario single --trials 50 --eval \
      --json "$build/bench-checkout-sim.json" >"$sim_log" 2>&1; } 2>&1 | awk '{printf "%.1f", $1 + $2}' ) || true
    walls+=("$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}')")
    cpus+=("$cpu")
    # The success table without its timing lines: the same in every run or not.
    tables+=("$(sed -n '/^Checkout success/,/^wall time/p' "$sim_log" | grep -v '^wall time' | md5sum | cut -c1-8)")
    echo "checkout-sim run $r/$runs: ${walls[-1]} s wall, ${cpus[-1]} s CPU (load $(load))" >&2
  done
  same=$(printf '%s\n' "${tables[@]}" | sort -u | wc -l)
  add_row "checkout-sim single x50, wall (s)" "$(printf '%s\n' "${walls[@]}" | median)" "<= 100" \
    "load $l; runs: ${walls[*]}"
  add_row "checkout-sim single x50, CPU user+sys (s)" "$(printf '%s\n' "${cpus[@]}" | median)" "" "load $l"
  add_row "checkout-sim single x50, items bagged+read" "$(sed -n 's/^items \([0-9]*\/[0-9]*\).*/\1/p' "$sim_log")" "" \
    "$([ "$same" = 1 ] && echo "the same table in all $runs runs" || echo "TABLES DIFFER between runs"); table: $sim_log"
fi

echo
printf '%-44s %12s %-14s %s\n' "measure" "median" "bound" "load at start"
printf '%s\n' "${rows[@]}"
[ "$only_table" = 1 ] && exit 0

echo
for b in "$build"/bench/*; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>/dev/null | grep -E "_median|^Run on" || true
done

#!/usr/bin/env bash
# Builds and runs every Google Benchmark in build/bench, 5 repetitions each, and
# prints the medians. Usage: deploy/bench.sh [benchmark-name-filter]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CHECKOUT_BUILD_DIR:-$root/build}"
cmake --build "$build" -j "$(nproc)" >/dev/null
cd "$root"   # benchmarks read ../shared/data relative to the repository
for b in "$build"/bench/*; do
  [ -x "$b" ] || continue
  case "$(basename "$b")" in *"${1:-}"*) ;; *) continue ;; esac
  echo "== $(basename "$b")"
  "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>/dev/null | grep -E "_median|^Run on" || true
done

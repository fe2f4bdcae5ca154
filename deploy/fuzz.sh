#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan) and runs each
# for a given time, one after another, under nice (CHECKOUT_FUZZ_NICE, default 10).
#
#   deploy/fuzz.sh TARGET|all SECONDS [RUNS]
#
# RUNS (optional): stop a target after that many executions (libFuzzer -runs),
# whichever of the two limits comes first.
# TARGET: http_request_fuzz, config_fuzz, frame_io_fuzz, worker_protocol_fuzz,
# gs1_fuzz. Corpora grow in $CHECKOUT_FUZZ_CORPUS (default build-fuzz/corpus/TARGET,
# seeded by fuzz_make_seeds and, for frames, ../shared/data's small PCD/PNG/TIFF
# files, read only); crash inputs land in build-fuzz/findings/TARGET (move one to
# tests/fuzz/regressions/TARGET with its fix). Prints per target the executions of
# this run and the open findings, appends both to build-fuzz/findings/runs.tsv
# (time, target, seconds, executions, findings); exit 1 when any finding is open.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CHECKOUT_FUZZ_BUILD_DIR:-$root/build-fuzz}"
target="${1:?usage: deploy/fuzz.sh TARGET|all SECONDS [RUNS]}"
seconds="${2:?usage: deploy/fuzz.sh TARGET|all SECONDS [RUNS]}"
runs="${3:--1}"
all=(http_request_fuzz config_fuzz frame_io_fuzz worker_protocol_fuzz gs1_fuzz)
if [ "$target" = all ]; then targets=("${all[@]}"); else targets=("$target"); fi

if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCHECKOUT_FUZZ=ON \
    -DCHECKOUT_PLUGINS="grasp_klingbeil;barcode_retail" ${CHECKOUT_FUZZ_CMAKE_ARGS:-} >/dev/null
fi
cmake --build "$build" --target fuzz_all -j "${CHECKOUT_FUZZ_JOBS:-$(nproc)}"
"$build/fuzz/fuzz_make_seeds" "$build/seeds" >/dev/null

status=0
for t in "${targets[@]}"; do
  corpus="${CHECKOUT_FUZZ_CORPUS:-$build/corpus}/$t"
  findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  extra=()
  shared="$root/../shared/data"
  if [ "$t" = frame_io_fuzz ] && [ -d "$shared" ]; then
    # Small frames only (inputs are capped at -max_len); byte 0 picks the loader,
    # byte 1 whether intrinsics are given (see frame_io_fuzz.cc).
    rm -rf "$build/seeds-shared/$t" && mkdir -p "$build/seeds-shared/$t"
    while IFS= read -r -d '' f; do
      case "${f,,}" in
        *.pcd) p='\x00\x00';; *.png) p='\x01\x01';; *.tif|*.tiff) p='\x02\x01';; *) continue;;
      esac
      { printf "$p"; cat "$f"; } > "$build/seeds-shared/$t/$(basename "$f")"
    done < <(find "$shared" -type f -size -64k \( -iname '*.pcd' -o -iname '*.png' -o -iname '*.tif*' \) -print0 | head -z -n 20)
    extra+=("$build/seeds-shared/$t")
  fi
  if [ "$t" = gs1_fuzz ] && [ -f "$shared/barcodes/manifest.tsv" ]; then
    # The expected texts of the barcode set, with the format byte of their folder.
    rm -rf "$build/seeds-shared/$t" && mkdir -p "$build/seeds-shared/$t"
    n=0
    while IFS=$'\t' read -r set _ _ _ _ _ text meta; do
      case "$set" in
        ean13*) b=0;; ean8*) b=1;; upca*) b=2;; upce*) b=3;; rss14*) b=4;; rssexpanded*) b=69;;
        itf*) b=7;; code128*) if [[ "$meta" == *GS1* ]]; then b=73; else b=9; fi;; *) continue;;
      esac
      n=$((n + 1))
      { printf "\\$(printf %03o "$b")"; printf %s "$text"; } > "$build/seeds-shared/$t/$set-$n"
    done < <(tail -n +2 "$shared/barcodes/manifest.tsv")
    extra+=("$build/seeds-shared/$t")
  fi
  # http_request_fuzz keeps one server context over 256 inputs and config_fuzz
  # parses into process-wide state, so every input looks like a leak to
  # libFuzzer's per-input check, which then scans the heap (4x slower). Leaks
  # there are found by ASan's check at exit instead.
  case "$t" in http_request_fuzz|config_fuzz) extra_flags=(-detect_leaks=0);; *) extra_flags=();; esac
  log="$build/findings/$t.log"
  echo "== $t: ${seconds}s"
  (cd "$findings" && nice -n "${CHECKOUT_FUZZ_NICE:-10}" "$build/fuzz/$t" "$corpus" "$build/seeds/$t" "${extra[@]}" \
      -max_total_time="$seconds" -runs="$runs" "${extra_flags[@]}" -max_len=65536 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
      -artifact_prefix="$findings/" >"$log" 2>&1) || true
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  crashes=$(find "$findings" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  echo "$t: ${execs:-0} executions, $crashes findings in $findings (log $log)"
  printf '%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$t" "$seconds" "${execs:-0}" "$crashes" >>"$build/findings/runs.tsv"
  if [ "$crashes" -gt 0 ]; then status=1; grep -m3 -E 'ERROR|SUMMARY|runtime error' "$log" || true; fi
done
exit $status

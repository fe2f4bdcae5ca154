#!/usr/bin/env bash
# Set up if needed, build everything, run every test. Usage: deploy/test.sh [ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CHECKOUT_BUILD_DIR:-$root/build}"

bash "$root/deploy/install-deps.sh"
bash "$root/deploy/configure.sh" "$root" "$build"
cmake --build "$build" -j "$(nproc)"
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"

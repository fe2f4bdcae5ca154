#!/usr/bin/env bash
# Installs every Debian 12 package checkoutd needs to build, test and run.
# Idempotent: packages already installed are skipped, and apt is not touched at all
# when nothing is missing.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # fixed by the design card
  libeigen3-dev libopencv-dev libpcl-dev libboost-dev libboost-system-dev
  nlohmann-json3-dev libsqlite3-dev sqlite3
  # checkout-grasp reads/writes PNG and TIFF itself (not through OpenCV imgcodecs)
  libpng-dev libtiff-dev
  # barcode decoders
  libzxing-dev libzbar-dev
  # physics; mujoco's CMake target also needs qhull (not pulled in by libmujoco-dev)
  libmujoco-dev libqhull-dev
  # ledger shipping to the chain's PostgreSQL (libpq; the server for its tests)
  libpq-dev libssl-dev postgresql
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # compiler cache for repeated builds (deploy/configure.sh uses it when present)
  ccache
  # browser test of the operator page
  chromium
  # fuzzing (deploy/fuzz.sh): clang with its -fsanitize=fuzzer runtime, and libFuzzer
  clang libclang-rt-14-dev libfuzzer-14-dev
  # used by tests and scripts
  curl python3 ca-certificates
)

missing=()
# Node.js drives the browser test; the machine image may ship its own build (which
# conflicts with Debian's npm package), so only ask Debian for it when it is absent.
if ! command -v node >/dev/null 2>&1; then packages+=(nodejs npm); fi
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

#!/usr/bin/env bash
# Configures a Release build tree. Usage: deploy/configure.sh SOURCE BUILD [cmake args]
# With ccache installed, compiles go through it with paths taken relative to the
# source tree, so a second clone or a rebuilt tree reuses the first one's objects.
set -euo pipefail
src="$1"; build="$2"; shift 2
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=("-DCMAKE_CXX_COMPILER_LAUNCHER=env;CCACHE_BASEDIR=$src;ccache"
            "-DCMAKE_C_COMPILER_LAUNCHER=env;CCACHE_BASEDIR=$src;ccache")
fi
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >/dev/null

#!/usr/bin/env bash
# Set up if needed, build, and start checkoutd with the simulated robot and a
# default ledger under var/. Prints the URL and a token. Extra arguments go to
# checkoutd (see build/bin/checkoutd --help), e.g. deploy/run.sh --listen 0.0.0.0:8080
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${CHECKOUT_BUILD_DIR:-$root/build}"
cd "$root"

bash deploy/install-deps.sh
bash "$root/deploy/configure.sh" "$root" "$build"
cmake --build "$build" -j "$(nproc)"

mkdir -p var
config=var/checkoutd.json
if [ ! -f "$config" ]; then
  # A development config: one simulated lane, the simulator's catalogue as the
  # product table, and a random POS token (kept in var/, which git ignores).
  secret="$(head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n')"
  catalogue=""
  [ -f plugins/robot_sim/items.json ] && catalogue='"catalogue": "plugins/robot_sim/items.json",'
  cat > "$config" <<JSON
{
  "listen": "127.0.0.1:8080",
  "ledger": "var/ledger.db",
  $catalogue
  "artifacts_dir": "var/artifacts",
  "web_root": "web",
  "plugin_dirs": ["$build/plugins"],
  "lanes": [{"name": "lane-1"}],
  "tokens": [{"name": "pos-dev", "role": "pos", "secret": "$secret"}]
}
JSON
  echo "run.sh: wrote $config with a new POS token"
fi
token="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["tokens"][0]["secret"])' "$config")"
cat <<MSG
run.sh: starting checkoutd (Ctrl-C stops it)
  operator page:  http://127.0.0.1:8080/   (token: $token)
  start a simulated checkout:
    curl -s -X POST http://127.0.0.1:8080/v1/checkouts -H "Authorization: Bearer $token" \\
         -H "Idempotency-Key: \$(date +%s%N)" -H "Content-Type: application/json" \\
         -d '{"lane": "lane-1", "scene": {"scenario": "cluttered", "seed": 7}}'
MSG
exec "$build/bin/checkoutd" --config "$config" "$@"

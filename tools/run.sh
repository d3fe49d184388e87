#!/usr/bin/env bash
# Sets everything up and runs the main job: installs the dependencies,
# builds the `release` preset and runs the `spot` CLI's main job (for now the
# belief-map demo; `spot eval` once the simulator exists). Extra arguments go
# to `spot`, e.g. tools/run.sh demo belief --steps 40.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target spot_cli
if [ $# -eq 0 ]; then
  set -- demo belief --out out
fi
exec build/release/tools/spot "$@"

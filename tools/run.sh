#!/usr/bin/env bash
# Sets everything up and runs the main job: installs the dependencies,
# builds the `release` preset and runs `spot eval` on its embedded defaults
# (4 scenarios x 4 methods x 10 trials, ~2 minutes on 2 cores; results,
# tables and pictures in out/eval/). Extra arguments go to `spot` instead,
# e.g. tools/run.sh run --scenario corner --method spot --animate out/corner.gif
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target spot_cli
if [ $# -eq 0 ]; then
  set -- eval --out out/eval
fi
exec build/release/tools/spot "$@"

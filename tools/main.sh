#!/usr/bin/env bash
# The main job: set up, build, and run crowdsim's best scene headless, printing where the
# output went. Extra arguments go to `crowdsim run` (e.g. --frames 6000 --seed 7).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
exec build/bin/crowdsim run scenarios/club_fair.json --frames 6000 "$@"

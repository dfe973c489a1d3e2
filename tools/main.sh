#!/usr/bin/env bash
# The main job: set up, build, and open the desktop app on the club fair. Without a display
# the app says so and runs the scene headless instead, printing where the output went.
# Extra arguments go to the app (e.g. --paused, or another scenario file).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
exec build/bin/crowdsim gui scenarios/club_fair.json "$@"

#!/usr/bin/env bash
# Builds the release binaries, runs the threaded suites under ThreadSanitizer and the whole
# test suite under AddressSanitizer and UndefinedBehaviorSanitizer. Ends with ctest's summary; exit status is ctest's.
# The sanitizer builds use -O1 -g1 (CMakePresets.json): line tables are all a sanitizer's
# report needs, and they compile in about two thirds of the time of -O2 -g; the ASan suites
# run two at a time (every suite passes on a loaded machine: no test is timed).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
# Layering (DESIGN §1, §16): sim/ includes no GL, windowing, UI or HTTP header and no
# tinygltf (glTF loading is crowd_gltf, in gltf/); llm/ (crowd_llm, libcurl) draws nothing.
if grep -rnE '#[[:space:]]*include[[:space:]]*[<"](GL/|GLFW/|glad/|imgui|backends/imgui|curl/|osmesa|tiny_gltf|llm/|render/|ui/|app/)' \
     sim --include='*.h' --include='*.cpp'; then
  echo "layering: sim/ must not include GL, glad, GLFW, ImGui, curl, tinygltf or llm/render/ui/app headers" >&2
  exit 1
fi
if grep -rnE '#[[:space:]]*include[[:space:]]*[<"](GL/|GLFW/|glad/|imgui|backends/imgui|osmesa|tiny_gltf|render/|ui/|app/)' \
     llm --include='*.h' --include='*.cpp'; then
  echo "layering: llm/ must not include GL, glad, GLFW, ImGui, tinygltf or render/ui/app headers" >&2
  exit 1
fi
cmake --preset release >/dev/null
cmake --build --preset release
# The threaded suites under ThreadSanitizer (a small binary of its own).
cmake --preset tsan >/dev/null
cmake --build --preset tsan
ctest --preset tsan
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan

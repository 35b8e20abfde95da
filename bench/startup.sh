#!/usr/bin/env bash
# Whole-process start-up of xgrasp commands (docs/install.md, "Start-up"): the median of
# hyperfine's runs for each, with the plugins each one loaded. Each command is one that does
# little work, so the time is mostly start-up: loading libraries, the Lua state, the script.
#
#   bench/startup.sh [XGRASP] [RUNS]      (default build/bin/xgrasp, 50 runs)
set -euo pipefail
xgrasp=${1:-build/bin/xgrasp}
runs=${2:-50}
command -v hyperfine > /dev/null || { echo "startup: needs hyperfine (apt install hyperfine)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export XGRASP_CACHE="$T/cache"
"$xgrasp" atlas --gripper wsg50 --out "$T/warm" > /dev/null  # fills the atlas cache
"$xgrasp" --version --verbose | sed -n 2,4p
printf "%-44s %10s %10s\n" "command" "median ms" "libraries"
measure() {
  local name=$1
  shift
  hyperfine -N --warmup 5 --runs "$runs" --export-json "$T/h.json" "$*" > /dev/null 2>&1 ||
    hyperfine -N --warmup 5 --runs "$runs" -i --export-json "$T/h.json" "$*" > /dev/null
  local median
  median=$(python3 -c "import json; print('%.1f' % (1000 * json.load(open('$T/h.json'))['results'][0]['median']))")
  local libs
  libs=$(LD_DEBUG=files "$@" 2>&1 > /dev/null | grep -c "calling init" || true)
  printf "%-44s %10s %10s\n" "$name" "$median" "$libs"
}
measure "xgrasp --version" "$xgrasp" --version
measure "xgrasp --help" "$xgrasp" --help
measure "xgrasp atlas --help" "$xgrasp" atlas --help
measure "xgrasp scene --help" "$xgrasp" scene --help
measure "xgrasp dataset --help" "$xgrasp" dataset --help
measure "xgrasp gripper check --help" "$xgrasp" gripper check --help
measure "xgrasp atlas --gripper wsg50 (cached)" "$xgrasp" atlas --gripper wsg50 --out "$T/a"
measure "xgrasp predict --help" "$xgrasp" predict --help
# Real work that needs every plugin: the scene network (LibTorch), a render, the pictures.
measure "xgrasp predict --synthetic --gripper wsg50" "$xgrasp" predict --synthetic --gripper wsg50 --out "$T/p"
# One saved frame (what a robot loop gives predict): LibTorch and the codecs, no render.
measure "xgrasp predict --scene (saved) --gripper wsg50" "$xgrasp" predict --scene "$T/p/scene" --gripper wsg50 --out "$T/q"

#!/usr/bin/env bash
# Runs one Lua script test through the real executable: run_one.sh XGRASP TEST.lua
# The test gets the executable's path as arg[1] (to start CLI commands with io.popen, hence
# --allow-exec) and a private atlas cache.
set -euo pipefail
xgrasp="$1"
script="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export XGRASP_CACHE="$work/cache"
cd "$work"
"$xgrasp" --allow-exec --timeout 280 run "$script" "$xgrasp" "$work"

#!/usr/bin/env bash
# Runs tests/hostile/bindings.lua (every documented binding with hostile arguments) inside a new
# PID namespace, beside a sentinel process that nothing may signal:
#   run_bindings.sh XGRASP open|sandbox
# Fails when xgrasp crashes, hangs (over 600 s), exits non-zero, or when the sentinel is not
# alive and running afterwards (a binding signalled a process it did not start: kill(-1, ...)
# reaches every process in the namespace but its init). Exit 77 (ctest: skipped) where this
# machine cannot make a PID namespace.
set -euo pipefail
xgrasp="$1"
mode="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ "${XG_HOSTILE_INNER:-}" != 1 ]]; then
  if ! unshare --pid --fork --mount-proc true 2>/dev/null; then
    echo "run_bindings: skipped, this machine gives no PID namespace (unshare --pid)"
    exit 77
  fi
  XG_HOSTILE_INNER=1 exec unshare --pid --fork --mount-proc --kill-child "$0" "$@"
fi

# Inside the namespace: this shell is its init (pid 1), which no signal from inside can kill.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export XGRASP_CACHE="$work/cache"
unset DISPLAY WAYLAND_DISPLAY
cd "$work"
sleep 100000 &
sentinel=$!
state() { awk '{print $3}' "/proc/$sentinel/stat" 2>/dev/null || echo gone; }

flags=(--allow-exec)
script="$here/bindings.lua"
mkdir -p "$work/box"
if [[ "$mode" == sandbox ]]; then
  cp "$script" "$work/box/bindings.lua"
  script="$work/box/bindings.lua"
  flags=(--sandbox --out "$work/box")
fi
set +e
timeout -k 10 600 "$xgrasp" "${flags[@]}" run "$script" "$work/box" >"$work/out.txt" 2>"$work/err.txt"
rc=$?
set -e
fail=0
if [[ "$(state)" != S && "$(state)" != R ]]; then
  echo "run_bindings ($mode): the sentinel process was signalled (state: $(state))"
  fail=1
fi
if ((rc != 0)); then
  echo "run_bindings ($mode): xgrasp exited with $rc; last bindings called:"
  grep '^call ' "$work/err.txt" | tail -n 3
  tail -n 30 "$work/err.txt"
  fail=1
fi
if ! grep -q '^hostile bindings: ' "$work/out.txt"; then
  echo "run_bindings ($mode): the harness did not finish"
  fail=1
fi
grep "^hostile bindings: " "$work/out.txt" || true
grep -E '^(skip|not called)' "$work/err.txt" || true
kill "$sentinel" 2>/dev/null || true
exit "$fail"

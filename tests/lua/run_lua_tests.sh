#!/usr/bin/env bash
# Runs Lua script tests through the xgrasp executable: `xgrasp FLAGS run SCRIPT ARGS`.
#
# usage: run_lua_tests.sh XGRASP SCRIPT.lua...
#
# Directives, in the script's leading comment lines (all optional):
#   -- xgrasp-flags: FLAGS   options before `run`; $OUT is a fresh empty folder, $HERE the
#                            script's folder
#   -- xgrasp-args: ARGS     arguments after the script (same substitutions)
#   -- expect-exit: N        the exit code (default 0)
#   -- expect-stderr: TEXT   stderr contains TEXT (repeatable)
#   -- expect-stdout: TEXT   stdout contains TEXT (repeatable)
#   -- reject-stdout: TEXT   stdout does not contain TEXT (repeatable)
# Scripts see the executable as $XGRASP and the folder as $XGRASP_TEST_OUT in the environment.
set -u

if [ $# -lt 2 ]; then
  echo "usage: $0 XGRASP SCRIPT.lua..." >&2
  exit 2
fi
xgrasp=$(realpath "$1")
shift
if [ ! -x "$xgrasp" ]; then
  echo "run_lua_tests.sh: '$xgrasp' is not an executable" >&2
  exit 2
fi

substitute() {  # text out here
  local v=$1
  v=${v//\$OUT/$2}
  v=${v//\$HERE/$3}
  printf '%s' "$v"
}

failures=0
for script in "$@"; do
  name=$(basename "$script")
  out=$(mktemp -d "${TMPDIR:-/tmp}/xgrasp-luatest-out.XXXXXX")
  cap=$(mktemp -d "${TMPDIR:-/tmp}/xgrasp-luatest-cap.XXXXXX")
  here=$(cd "$(dirname "$script")" && pwd)
  flags=()
  args=()
  expect_exit=0
  stderr_has=()
  stdout_has=()
  stdout_not=()
  while IFS= read -r line; do
    case "$line" in
      "#!"*) continue ;;
      "-- xgrasp-flags:"*) read -ra flags <<<"$(substitute "${line#*:}" "$out" "$here")" ;;
      "-- xgrasp-args:"*) read -ra args <<<"$(substitute "${line#*:}" "$out" "$here")" ;;
      "-- expect-exit:"*) expect_exit=$(echo "${line#*:}" | tr -d ' ') ;;
      "-- expect-stderr: "*) stderr_has+=("$(substitute "${line#*: }" "$out" "$here")") ;;
      "-- expect-stdout: "*) stdout_has+=("$(substitute "${line#*: }" "$out" "$here")") ;;
      "-- reject-stdout: "*) stdout_not+=("$(substitute "${line#*: }" "$out" "$here")") ;;
      --*) ;;
      *) break ;;
    esac
  done <"$script"

  XGRASP="$xgrasp" XGRASP_TEST_OUT="$out" XGRASP_HISTORY="" \
    timeout 120 "$xgrasp" "${flags[@]}" run "$script" "${args[@]}" \
    >"$cap/stdout" 2>"$cap/stderr" </dev/null
  code=$?

  problems=()
  [ "$code" = "$expect_exit" ] || problems+=("exit code $code, expected $expect_exit")
  for t in "${stderr_has[@]}"; do
    grep -qF -- "$t" "$cap/stderr" || problems+=("stderr lacks: $t")
  done
  for t in "${stdout_has[@]}"; do
    grep -qF -- "$t" "$cap/stdout" || problems+=("stdout lacks: $t")
  done
  for t in "${stdout_not[@]}"; do
    grep -qF -- "$t" "$cap/stdout" && problems+=("stdout has: $t")
  done

  if [ ${#problems[@]} -eq 0 ]; then
    echo "PASS $name"
  else
    failures=$((failures + 1))
    echo "FAIL $name"
    for p in "${problems[@]}"; do echo "  $p"; done
    echo "  command: $xgrasp ${flags[*]} run $script ${args[*]}"
    echo "  --- stdout"
    sed 's/^/  | /' "$cap/stdout"
    echo "  --- stderr"
    sed 's/^/  | /' "$cap/stderr"
  fi
  rm -rf "$out" "$cap"
done

[ "$failures" -eq 0 ]

#!/usr/bin/env bash
# Runs the hostile-input corpus: run_corpus.sh XGRASP [CATEGORY ...] (default: every category).
# CORPUS_CASE=ID runs one case of the category and keeps its scratch folder (printed).
#
# Each manifest line (CATEGORY/manifest.tsv) is: id, expect, needle, command. The command is a
# bash line with placeholders: {x} the xgrasp binary, {d} the category folder, {r} the repository,
# {w} a fresh scratch folder (the working directory), {o} the output folder (not created).
# It runs under `timeout 30`. A case fails on:
#   crash        exit status >= 128 (a signal), or "terminate called" / "Assertion" in stderr
#   hang         still running after 30 s (timeout's 124 after >= 29 s of wall time)
#   exit-0       exit 0 where `refused` was expected
#   refused      a non-zero exit where `accepted` was expected (`accepted:N` expects exit N)
#   traceback    "stack traceback" in stderr, unless the case runs the user's own script
#                (`xgrasp run FILE`, where a traceback for a bug in that script is the design)
#   unnamed      a refusal whose messages lack the needle (the input file's name or the field;
#                stderr, or stdout for reports such as `gripper check`'s)
#   half-written a file under the output folder that is: named *.tmp,
#                *.tmp.*, *.partial, *.part or *~; empty; JSON whose first and last non-blank
#                bytes are not {} or []; PNG without its signature or without IEND as its last
#                chunk; TIFF without a TIFF header (checked after every run, refused or not)
#   escape       a file named escaped* anywhere in the scratch folder outside the output folder
#                (the Lua cases try to write one from inside --sandbox --out)
set -uo pipefail
xgrasp="$(realpath "$1")"
shift
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
cats=("$@")
if [ ${#cats[@]} -eq 0 ]; then
  for m in "$here"/*/manifest.tsv; do cats+=("$(basename "$(dirname "$m")")"); done
fi
scratch_root="$(mktemp -d)"
export XGRASP_CACHE="${XGRASP_CACHE:-$scratch_root/cache}"
[ -n "${CORPUS_CASE:-}" ] || trap 'rm -rf "$scratch_root"' EXIT
trap 'exit 143' INT TERM

# half_written DIR: prints each half-written file under DIR.
half_written() {
  local f first last
  [ -d "$1" ] || return 0
  while IFS= read -r -d '' f; do
    case "$f" in
      *.tmp | *.tmp.* | *.partial | *.part | *~) echo "temporary file $f"; continue ;;
    esac
    if [ ! -s "$f" ]; then echo "empty file $f"; continue; fi
    case "$f" in
      *.json)
        first="$(tr -d ' \t\r\n' < "$f" | head -c 1)"
        last="$(tr -d ' \t\r\n' < "$f" | tail -c 1)"
        if ! { [ "$first$last" = "{}" ] || [ "$first$last" = "[]" ]; }; then echo "truncated JSON $f"; fi ;;
      *.png)
        if [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" != "89504e470d0a1a0a" ] ||
           [ "$(tail -c 12 "$f" | od -An -tx1 | tr -d ' \n')" != "0000000049454e44ae426082" ]; then
          echo "truncated PNG $f"
        fi ;;
      *.tiff | *.tif)
        case "$(head -c 4 "$f" | od -An -tx1 | tr -d ' \n')" in
          49492a00 | 4d4d002a) ;;
          *) echo "bad TIFF $f" ;;
        esac ;;
    esac
  done < <(find "$1" -type f -print0)
}

total_fail=0
summary=()
for cat in "${cats[@]}"; do
  manifest="$here/$cat/manifest.tsv"
  [ -f "$manifest" ] || { echo "no manifest $manifest"; exit 2; }
  n=0 n_ref=0 n_acc=0 n_fail=0
  start=$(date +%s)
  while IFS=$'\t' read -r id expect needle cmd; do
    case "$id" in '#'* | '') continue ;; esac
    [ -z "${CORPUS_CASE:-}" ] || [ "$id" = "$CORPUS_CASE" ] || continue
    n=$((n + 1))
    w="$scratch_root/$cat/$id"
    mkdir -p "$w"
    o="$w/out"
    c="${cmd//\{x\}/$xgrasp}"
    c="${c//\{d\}/$here/$cat}"
    c="${c//\{r\}/$repo}"
    c="${c//\{w\}/$w}"
    c="${c//\{o\}/$o}"
    t0=$(date +%s)
    (cd "$w" && timeout -k 5 30 bash -c "$c" > "$w/.stdout" 2> "$w/.stderr" < /dev/null)
    rc=$?
    dt=$(($(date +%s) - t0))
    err="$(cat "$w/.stderr")"
    problems=()
    if [ $rc -eq 124 ] && [ $dt -ge 29 ]; then
      problems+=("hang (over 30 s)")
    elif [ $rc -ge 128 ]; then
      problems+=("crash (exit $rc)")
    fi
    if grep -q -e "terminate called" -e "Assertion .* failed" -e "AddressSanitizer" <<< "$err"; then
      problems+=("crash message in stderr")
    fi
    if [ "$expect" = refused ]; then
      n_ref=$((n_ref + 1))
      [ $rc -ne 0 ] || problems+=("exit 0 on garbage")
      if [ $rc -ne 0 ] && [ "$needle" != "-" ] && ! grep -qF -- "$needle" "$w/.stderr" "$w/.stdout"; then
        problems+=("message does not name '$needle'")
      fi
    else
      n_acc=$((n_acc + 1))
      want=0
      [ "$expect" = accepted ] || want="${expect#accepted:}"
      [ $rc -eq "$want" ] || problems+=("exit $rc where $want was expected")
    fi
    if grep -qF "stack traceback" <<< "$err" && ! [[ "$cmd" =~ \ run\  ]]; then
      problems+=("traceback in stderr")
    fi
    hw="$(half_written "$o")"
    [ -z "$hw" ] || problems+=("half-written: ${hw//$'\n'/; }")
    esc="$(find "$w" -name 'escaped*' -not -path "$o/*" 2> /dev/null)"
    [ -z "$esc" ] || problems+=("escape: ${esc//$'\n'/ }")
    if [ ${#problems[@]} -gt 0 ]; then
      n_fail=$((n_fail + 1))
      printf 'FAIL %s/%s (exit %s, %ss): %s\n' "$cat" "$id" "$rc" "$dt" "$(IFS='|'; echo "${problems[*]}")"
      printf '     %s\n' "$c"
      head -c 600 "$w/.stderr" | sed 's/^/     | /'
    elif [ -n "${CORPUS_CASE:-}" ]; then
      printf 'ok   %s/%s (exit %s, %ss)\n' "$cat" "$id" "$rc" "$dt"
    fi
    [ -n "${CORPUS_CASE:-}" ] && { echo "scratch: $w"; cat "$w/.stderr"; } || rm -rf "$w"
  done < "$manifest"
  summary+=("$(printf '%-10s %6d %8d %9d %9d %6ds' "$cat" $n $n_ref $n_acc $n_fail $(($(date +%s) - start)))")
  total_fail=$((total_fail + n_fail))
done
printf '%-10s %6s %8s %9s %9s %7s\n' category cases refused accepted failures time
printf '%s\n' "${summary[@]}"
[ $total_fail -eq 0 ]

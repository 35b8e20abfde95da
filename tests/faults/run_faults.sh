#!/usr/bin/env bash
# Faults lose nothing (docs/hostile-input.md, "Faults"): run_faults.sh XGRASP SOURCE_ROOT MODE
#   disk_full    every product (scene folder, grasp.json + overlay, dataset scene, checkpoint and
#                model, evaluate's report, a table's parts) written into a full file system (a
#                small tmpfs in a mount namespace): each command exits non-zero naming a path under
#                it, writes no file there, leaves no temporary file, and a product already there
#                is kept whole
#   read_only    the same into a read-only folder (a read-only bind mount, which holds for root
#                too; and a chmod 0555 folder when not run as root)
#   stop_resume  SIGINT during `dataset`, SIGTERM during `train` and `eval --table 2`: each stops
#                with the signal's exit code (130, 143), keeps what was complete, leaves no
#                temporary file, and the same command again resumes to what an uninterrupted run
#                makes
#   corrupt      a corrupt atlas cache file is rebuilt with a warning naming it; truncated model
#                weights are an error naming the file
# Exit 77 (skipped) where mount namespaces are not available (unshare -rm).
set -euo pipefail
xgrasp="$1"
root="$2"
mode="$3"

fail() {
  echo "FAIL ($mode): $*" >&2
  exit 1
}

# Inside the mount namespace (the script runs itself again under unshare -rm): run_products.
if [[ "$mode" == --inside ]]; then
  inner="$4"
  work="$5"
else
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
export XGRASP_CACHE="$work/cache"
# One thread each: the test shares its cores with the rest of the suite.
export XGRASP_THREADS=1 OMP_NUM_THREADS=1

# Runs xgrasp ARGS...; its exit code in $rc, stderr in $work/err.
run() {
  set +e
  "$xgrasp" "$@" > "$work/out" 2> "$work/err"
  rc=$?
  set -e
}

# Files and folders under DIR whose names mark temporary or partial writes.
leftovers() {
  find "$1" \( -name '*.tmp' -o -name '*.tmp.*' -o -name '*.part' -o -name '*.partial' \) -print
}

# The fixtures every mode starts from: a scene folder and a tiny dataset.
fixtures() {
  run scene --synthetic --seed 5 --out "$work/scene"
  ((rc == 0)) || fail "fixture scene: $(cat "$work/err")"
  run dataset --out "$work/data" --scenes 4 --grippers 2f-v1 --seed 3 --no-camera --stride-px 6
  ((rc == 0)) || fail "fixture dataset: $(cat "$work/err")"
}

# Every product command with its output under OUT; each must fail there. Prints one line per
# command as it goes.
products() {
  local out="$1"
  local -a commands=(
    "scene --synthetic --seed 6 --out $out/scene"
    "predict --scene $work/scene --gripper wsg50 --out $out/predict"
    "dataset --out $out/data --scenes 2 --grippers 2f-v1 --seed 3 --no-camera --stride-px 6"
    "train --data $work/data --out $out/model --epochs 1 --points-per-scene 4 --threads 1 --val-fraction 0.3"
    "evaluate --method truth --grippers wsg50 --scenes 1 --out $out/report.json"
    "eval --table 2 --out $out/table2 --objects 1 --simple 1 --attempts 1 --clutter 0 --grippers wsg50 --methods truth --threads 1"
  )
  for c in "${commands[@]}"; do
    # shellcheck disable=SC2086
    run $c
    local first
    first="$(grep -v '^\s*$' "$work/err" | tail -1 || true)"
    ((rc != 0)) || fail "'xgrasp $c' exited 0 with its output in $out"
    grep -q -F "$out/" "$work/err" || grep -q -F "'$out'" "$work/err" ||
      fail "'xgrasp $c': the error does not name a path under $out: $(cat "$work/err")"
    echo "ok: xgrasp ${c%% *} (exit $rc): $first"
  done
}

# What a failed command may leave in DIR: nothing but folders (a full tmpfs still makes those)
# and the files named in KEEP (a regular expression).
expect_no_files() {
  local dir="$1" keep="$2"
  local files
  files="$(find "$dir" -type f | grep -v -E "$keep" || true)"
  [[ -z "$files" ]] || fail "files left in $dir: $files"
  [[ -z "$(leftovers "$dir")" ]] || fail "temporary files left in $dir: $(leftovers "$dir")"
}

if [[ "$mode" == --inside ]]; then
  case "$inner" in
    disk_full)
      full="$work/full"
      mount -t tmpfs -o size=1m tmpfs "$full"
      # A product already there before the disk filled up: kept whole by a failed rewrite.
      cp -r "$work/scene" "$full/scene"
      dd if=/dev/zero of="$full/filler" bs=4k 2> /dev/null || true
      products "$full"
      diff -r -q "$work/scene" "$full/scene" > /dev/null ||
        fail "the scene folder already in $full was damaged by the failed rewrite"
      expect_no_files "$full" "^$full/(filler|scene/.*)$"
      ;;
    read_only)
      ro="$work/ro"
      cp -r "$work/scene" "$ro/scene"
      mount --bind "$ro" "$ro"
      mount -o remount,bind,ro "$ro"
      products "$ro"
      diff -r -q "$work/scene" "$ro/scene" > /dev/null || fail "the scene folder in $ro changed"
      ;;
  esac
  exit 0
fi

case "$mode" in
  disk_full | read_only)
    if ! unshare -rm true 2> /dev/null; then
      echo "skipped: no mount namespaces here (unshare -rm)"
      exit 77
    fi
    fixtures
    mkdir -p "$work/full" "$work/ro"
    unshare -rm "$0" "$xgrasp" "$root" --inside "$mode" "$work"
    if [[ "$mode" == read_only ]]; then
      if (($(id -u) != 0)); then
        mkdir "$work/locked"
        chmod 0555 "$work/locked"
        products "$work/locked"
        expect_no_files "$work/locked" '^$'
        chmod 0755 "$work/locked"
      else
        echo "note: run as root, a chmod 0555 folder does not stop writes; the read-only mount did"
      fi
    fi
    ;;

  stop_resume)
    # Starts xgrasp ARGS... in the background (its own process group, SIGINT not ignored as a
    # shell's background job has it); its pid in $pid.
    set -m
    start() {
      "$xgrasp" "$@" > "$work/bg.out" 2> "$work/bg.err" &
      pid=$!
    }
    # Waits (at most 120 s) until COMMAND succeeds, polling.
    wait_for() {
      for _ in $(seq 1 1200); do
        if eval "$1"; then return 0; fi
        if ! kill -0 "$pid" 2> /dev/null; then return 1; fi
        sleep 0.1
      done
      return 1
    }
    # Sends SIGNAL to $pid, waits for it; its exit code in $rc.
    stop() {
      kill "-$1" "$pid"
      set +e
      wait "$pid"
      rc=$?
      set -e
    }
    count() { find "$1" -mindepth 1 -maxdepth 1 "${@:2}" 2> /dev/null | wc -l; }
    # interrupt SIGNAL CODE CONDITION ARGS...: starts xgrasp ARGS, sends SIGNAL once CONDITION
    # holds, and expects exit CODE, "stopped by SIG<SIGNAL>" and no temporary file under $work.
    interrupt() {
      local sig="$1" code="$2" cond="$3" what="$4"
      shift 3
      start "$@"
      wait_for "$cond" || fail "$what: it ended before the signal: $(cat "$work/bg.err")"
      stop "$sig"
      ((rc == code)) || fail "$what: exit $rc after SIG$sig, not $code: $(cat "$work/bg.err")"
      grep -q "stopped by SIG$sig" "$work/bg.err" || fail "$what: $(cat "$work/bg.err")"
      [[ -z "$(leftovers "$work")" ]] || fail "$what: temporary files: $(leftovers "$work")"
    }

    # dataset, SIGINT: the scenes done are kept, the rerun makes the rest, the same as one run.
    ds=(--scenes 12 --grippers 2f-v1 --seed 4)
    run dataset --out "$work/ds-ref" "${ds[@]}"
    ((rc == 0)) || fail "dataset: $(cat "$work/err")"
    interrupt INT 130 '(($(count "$work/ds/scenes" -name "scene-??????") >= 2))' \
      dataset --out "$work/ds" "${ds[@]}"
    kept=$(count "$work/ds/scenes" -name "scene-??????")
    ((kept >= 2 && kept < 12)) || fail "dataset: $kept scenes after SIGINT (the run was not stopped mid-way)"
    run dataset --inspect "$work/ds"
    grep -q "($kept complete" "$work/out" || fail "dataset: the kept scenes are not complete: $(cat "$work/out")"
    run dataset --out "$work/ds" "${ds[@]}"
    ((rc == 0)) || fail "dataset resume: $(cat "$work/err")"
    grep -q "$kept already done, $((12 - kept)) to make" "$work/out" ||
      fail "dataset resume did not start from the $kept kept scenes: $(cat "$work/out")"
    diff -r -q "$work/ds-ref" "$work/ds" > /dev/null ||
      fail "dataset: the resumed run differs from the uninterrupted one"
    echo "ok: dataset stopped by SIGINT after $kept of 12 scenes, resumed, equal to one run"

    # train, SIGTERM: the checkpoint of the epochs done is kept; --resume ends as one run does.
    tr=(--data "$work/data" --epochs 3 --points-per-scene 4 --threads 1 --val-fraction 0.3 --seed 2)
    fixtures
    run train --out "$work/m-ref" "${tr[@]}"
    ((rc == 0)) || fail "train: $(cat "$work/err")"
    interrupt TERM 143 '[[ -f "$work/m.checkpoint/losses.csv" ]]' train --out "$work/m" "${tr[@]}"
    [[ ! -e "$work/m" ]] || fail "train: the model folder was written though training stopped"
    epochs=$(($(wc -l < "$work/m.checkpoint/losses.csv") - 1))
    ((epochs >= 1 && epochs < 3)) || fail "train: the checkpoint holds $epochs epochs"
    run train --out "$work/m" "${tr[@]}" --resume
    ((rc == 0)) || fail "train --resume: $(cat "$work/err")"
    # The epochs kept (the seconds aside) are the uninterrupted run's. (The epochs after a resume
    # are close to but not bit-identical with one run's: the AWP trainer's prototype and sampling
    # state are not all in the checkpoint.)
    head -n $((epochs + 1)) "$work/m-ref/losses.csv" | cut -d, -f1-5 > "$work/ref-rows"
    head -n $((epochs + 1)) "$work/m/losses.csv" | cut -d, -f1-5 > "$work/got-rows"
    [[ $(wc -l < "$work/m/losses.csv") == 4 ]] || fail "train: the resumed run has not all 3 epochs"
    cmp -s "$work/ref-rows" "$work/got-rows" ||
      fail "train: the epochs kept across SIGTERM differ from one run's: $(cat "$work/got-rows") vs $(cat "$work/ref-rows")"
    echo "ok: train stopped by SIGTERM with $epochs epoch(s) in the checkpoint, resumed to 3"

    # eval --table 2, SIGTERM: the finished (gripper, method) parts are kept and reused.
    t2=(--objects 2 --simple 1 --attempts 2 --clutter 0 --grippers wsg50,franka,dh3,barrett,kinova_kg3 --methods truth --threads 1)
    run eval --table 2 --out "$work/t2-ref" "${t2[@]}"
    ((rc == 0)) || fail "eval: $(cat "$work/err")"
    interrupt TERM 143 '(($(count "$work/t2/parts" -name "*.json") >= 1))' \
      eval --table 2 --out "$work/t2" "${t2[@]}"
    parts=$(count "$work/t2/parts" -name "*.json")
    ((parts >= 1 && parts < 5)) || fail "eval: $parts of 5 parts after SIGTERM"
    [[ ! -e "$work/t2/results.json" ]] || fail "eval: results.json written though it stopped"
    run eval --table 2 --out "$work/t2" "${t2[@]}"
    ((rc == 0)) || fail "eval resume: $(cat "$work/err")"
    grep -q "resumed   $parts of 5" "$work/out" || fail "eval resume: $(cat "$work/out")"
    python3 - "$work/t2-ref/results.json" "$work/t2/results.json" << 'EOF' || fail "eval: the resumed results differ"
import json, sys
def trials(path):
    # Every trial's outcome, without its timing.
    out = []
    for r in json.load(open(path))["trials"]:
        out.append({k: v for k, v in r.items() if k != "ms"})
    return sorted(out, key=json.dumps)
sys.exit(0 if trials(sys.argv[1]) == trials(sys.argv[2]) else 1)
EOF
    echo "ok: eval --table 2 stopped by SIGTERM after $parts of 5 parts, resumed, equal to one run"
    ;;

  corrupt)
    # A corrupt atlas cache file: rebuilt, with a warning naming it, and read the next time.
    run atlas --gripper wsg50 --out "$work/a"
    ((rc == 0)) || fail "atlas: $(cat "$work/err")"
    entry="$(find "$XGRASP_CACHE" -name '*.xga' | head -1)"
    [[ -n "$entry" ]] || fail "no atlas cache file under $XGRASP_CACHE"
    size=$(stat -c %s "$entry")
    printf '\xff\xff\xff\xff' | dd of="$entry" bs=1 seek=$((size / 2)) conv=notrunc 2> /dev/null
    run atlas --gripper wsg50 --out "$work/b"
    ((rc == 0)) || fail "atlas with a corrupt cache: exit $rc: $(cat "$work/err")"
    grep -q "warning: .*'$entry' is corrupt" "$work/err" ||
      fail "no warning naming the corrupt cache file: $(cat "$work/err")"
    diff -r -q "$work/a" "$work/b" > /dev/null || fail "the rebuilt atlas draws differently"
    run atlas --gripper wsg50 --out "$work/c"
    ! grep -q "warning" "$work/err" || fail "the rebuilt cache file was not written back: $(cat "$work/err")"
    echo "ok: a corrupt atlas cache file is rebuilt with a warning"

    # Truncated weights of the search predictor's scene network: an error naming the file, for
    # the folded weights predict reads by default (OpenCV's runtime) and LibTorch's.
    run scene --synthetic --seed 5 --out "$work/scene"
    for cut in inference.bin weights.pt; do
      rm -rf "$work/cut" "$work/p"
      cp -r "$root/assets/models/scene" "$work/cut"
      truncate -s 100000 "$work/cut/$cut"
      runtime=opencv
      [[ $cut == weights.pt ]] && runtime=torch
      run predict --scene "$work/scene" --gripper wsg50 --model "$work/cut" --runtime $runtime --out "$work/p"
      ((rc != 0)) || fail "predict with a truncated $cut exited 0"
      grep -q -F "'$work/cut/$cut' is truncated or corrupt" "$work/err" ||
        fail "the error does not name the truncated $cut: $(cat "$work/err")"
      [[ ! -e "$work/p/grasp.json" ]] || fail "predict wrote grasp.json with a broken model"
    done
    echo "ok: truncated weights are an error naming the file"
    ;;

  *)
    echo "usage: run_faults.sh XGRASP SOURCE_ROOT disk_full|read_only|stop_resume|corrupt" >&2
    exit 2
    ;;
esac
echo "run_faults $mode: ok"

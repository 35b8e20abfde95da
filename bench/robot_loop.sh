#!/usr/bin/env bash
# The robot-loop figures of docs/results/robot-loop/: `predict --frames` on N saved scenes in one
# process against N x the in-process grasp time + 1 s, and a whole `predict` process for one frame
# (median of hyperfine's runs, timed from outside).
#
#   bench/robot_loop.sh [XGRASP] [FRAMES] [RUNS] [RUNTIME]
#   (default build/bin/xgrasp, 100 frames, 20 runs; RUNTIME: predict's --runtime for both, default
#   its own: auto)
set -euo pipefail
xgrasp=${1:-build/bin/xgrasp}
n=${2:-100}
runs=${3:-20}
command -v hyperfine > /dev/null || { echo "robot_loop: needs hyperfine (apt install hyperfine)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export XGRASP_CACHE="$T/cache"
# N saved synthetic test scenes (seeds 3001...), as `xgrasp scene --synthetic --seed S` saves them.
cat > "$T/make.lua" << 'LUA'
xg.fs.mkdir(arg[1])
for k = 1, tonumber(arg[2]) do
  xg.scene.synthetic({ seed = 3000 + k, split = "test" }):save(("%s/frame-%03d"):format(arg[1], k))
end
LUA
"$xgrasp" run "$T/make.lua" "$T/frames" "$n"
"$xgrasp" atlas --gripper wsg50 --out "$T/warm" > /dev/null  # fills the atlas cache
one="$xgrasp predict --scene $T/frames/frame-001 --gripper wsg50 --out $T/one${4:+ --runtime $4}"
many="$xgrasp predict --frames $T/frames --gripper wsg50 --out $T/many${4:+ --runtime $4}"
hyperfine -N --warmup 3 --runs "$runs" --export-json "$T/one.json" "$one" > /dev/null
hyperfine -N --warmup 1 --runs 5 --export-json "$T/many.json" "$many" > /dev/null
python3 - "$T" "$n" << 'PY'
import json, sys
t, n = sys.argv[1], int(sys.argv[2])
one = json.load(open(t + "/one.json"))["results"][0]
many = json.load(open(t + "/many.json"))["results"][0]
s = json.load(open(t + "/many/summary.json"))["timing"]
bound = n * s["grasp_ms_median"] / 1000 + 1
print("one frame, whole process:     median %.3f s (min %.3f, max %.3f, %d runs)" % (
    one["median"], one["min"], one["max"], len(one["times"])))
print("%d frames, one process:      median %.3f s (min %.3f, max %.3f, %d runs)" % (
    n, many["median"], many["min"], many["max"], len(many["times"])))
print("  in-process grasp (last run): median %.2f ms, p90 %.2f ms, sum %.2f s; reading %.2f ms, writing %.2f ms a frame;"
      " %.2f s before the first frame" % (s["grasp_ms_median"], s["grasp_ms_p90"], s["grasp_ms_sum"] / 1000,
                                         s["load_ms_median"], s["write_ms_median"], s["setup_s"]))
print("  bound %d x %.2f ms + 1 s = %.3f s: %s" % (n, s["grasp_ms_median"], bound,
                                                "within" if many["median"] <= bound else "over"))
PY

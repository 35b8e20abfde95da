#!/usr/bin/env python3
"""Soak through the Python module: predictions in a loop over frames and grippers for N minutes,
printing resident memory, open files and the latency percentiles every --report-s seconds, and
whether they hold after the warm-up (growth <= 2 MB per 10 000 predictions, no growth in open
files, p99.9 <= 3 x the median). The loop runs in Python over xgrasp.Predictor.predict (the
module's own conversions included); --cxx runs the C++ API's loop (xgrasp.soak) instead.

  PYTHONPATH=build/python python3 bench/soak.py --minutes 10 [--grippers wsg50,robotiq_3f,delto_dg4f]
      [--scenes 8] [--warmup-minutes M] [--report-s 60] [--cxx] [--out FILE.json]
Exit 0 when the targets hold, 1 when one does not, 2 for bad arguments."""
import argparse
import json
import math
import sys
import time

import xgrasp

LOW, RATIO = 0.01, 1.01  # log-spaced latency bins, 1 % wide, as xgrasp::soak counts them
BINS = int(math.ceil(math.log(1e7) / math.log(RATIO))) + 1


class Histogram:
    def __init__(self):
        self.bins, self.n, self.max = [0] * BINS, 0, 0.0

    def add(self, ms):
        k = 0 if ms <= LOW else min(BINS - 1, int(math.log(ms / LOW) / math.log(RATIO)))
        self.bins[k] += 1
        self.n += 1
        self.max = max(self.max, ms)

    def quantile(self, q):
        if self.n == 0:
            return 0.0
        want, seen = max(1, math.ceil(q * self.n)), 0
        for k, c in enumerate(self.bins):
            seen += c
            if seen >= want:
                return min(self.max, LOW * RATIO ** (k + 0.5))
        return self.max


def row(r):
    m = int(r["elapsed_s"] // 60)
    return "%5d:%02d %9d %9.1f %7d %8.2f %8.2f %8.2f %8.2f %8.2f%s" % (
        m, int(r["elapsed_s"] - 60 * m), r["predictions"], r["resident_mb"], r["open_files"], r["p50_ms"],
        r["p90_ms"], r["p99_ms"], r["p999_ms"], r["max_ms"], "" if r["warm"] else "  (warm-up)")


def python_loop(a, warmup_s, on_report):
    predictor = xgrasp.Predictor.load(a.method)
    grippers = [xgrasp.Gripper.load(g) for g in a.grippers]
    scenes = [xgrasp.Scene.synthetic(5000 + k) for k in range(1, a.scenes + 1)]
    after, interval, reports = Histogram(), Histogram(), []
    base, n, k = None, 0, 0
    t_start = time.monotonic()
    next_report, end_s = a.report_s, 60 * a.minutes
    while True:
        scene, gripper = scenes[k // len(grippers) % len(scenes)], grippers[k % len(grippers)]
        k += 1
        t0 = time.monotonic()
        predictor.predict(scene, gripper, top_k=1)
        t1 = time.monotonic() - t_start
        ms = 1000 * (time.monotonic() - t0)
        interval.add(ms)
        if base is not None:  # from the first prediction after the baseline
            after.add(ms)
        n += 1
        if base is None and t1 >= warmup_s:
            base = dict(xgrasp.process_usage(), n=n)
        if t1 >= next_report or t1 >= end_s:
            u = xgrasp.process_usage()
            r = dict(elapsed_s=t1, predictions=n, resident_mb=u["resident_mb"], open_files=u["open_files"],
                     p50_ms=interval.quantile(0.5), p90_ms=interval.quantile(0.9), p99_ms=interval.quantile(0.99),
                     p999_ms=interval.quantile(0.999), max_ms=interval.max, warm=base is not None)
            reports.append(r)
            on_report(r)
            interval = Histogram()
            next_report += a.report_s
            if t1 >= end_s:
                break
    u = xgrasp.process_usage()
    counted = n - base["n"]
    v = dict(predictions_after_warmup=counted, resident_start_mb=base["resident_mb"], resident_end_mb=u["resident_mb"],
             resident_growth_mb_per_10k=(u["resident_mb"] - base["resident_mb"]) / counted * 1e4 if counted else 0.0,
             open_files_start=base["open_files"], open_files_end=u["open_files"], median_ms=after.quantile(0.5),
             p99_ms=after.quantile(0.99), p999_ms=after.quantile(0.999), max_ms=after.max)
    v["memory_ok"] = v["resident_growth_mb_per_10k"] <= 2
    v["files_ok"] = v["open_files_end"] <= v["open_files_start"]
    v["tail_ok"] = v["p999_ms"] <= 3 * v["median_ms"]
    v["ok"] = v["memory_ok"] and v["files_ok"] and v["tail_ok"]
    return reports, v


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--minutes", type=float, required=True)
    p.add_argument("--warmup-minutes", type=float, default=-1.0, help="default: a tenth of --minutes, at most 1")
    p.add_argument("--report-s", type=float, default=60.0)
    p.add_argument("--grippers", default="wsg50,robotiq_3f,delto_dg4f")
    p.add_argument("--scenes", type=int, default=8)
    p.add_argument("--method", default="search")
    p.add_argument("--cxx", action="store_true", help="the C++ API's loop (xgrasp.soak) instead of Python's")
    p.add_argument("--out", help="also write the reports and the verdict as JSON")
    a = p.parse_args()
    a.grippers = [g for g in a.grippers.split(",") if g]
    warmup_s = 60 * (a.warmup_minutes if a.warmup_minutes >= 0 else min(1.0, a.minutes / 10))
    if not a.minutes > 0 or warmup_s >= 60 * a.minutes or a.report_s <= 0 or a.scenes < 1 or not a.grippers:
        p.error("--minutes must be > 0 and longer than the warm-up, --report-s > 0, --scenes >= 1, a gripper")
    print("soak.py: %s loop, %s, %d scenes x %d grippers, %.1f min (warm-up %.1f min)" % (
        "C++ API" if a.cxx else "Python", a.method, a.scenes, len(a.grippers), a.minutes, warmup_s / 60))
    print("%8s %9s %9s %7s %8s %8s %8s %8s %8s" % ("time", "preds", "rss MB", "files", "p50 ms", "p90 ms",
                                                  "p99 ms", "p99.9 ms", "max ms"))

    def on_report(r):
        print(row(r), flush=True)

    if a.cxx:
        r = xgrasp.soak(minutes=a.minutes, warmup_minutes=warmup_s / 60, report_s=a.report_s, grippers=a.grippers,
                        scenes=a.scenes, method=a.method, on_report=on_report)
        reports, v = r.pop("reports"), r
    else:
        reports, v = python_loop(a, warmup_s, on_report)
    print("after the warm-up: %d predictions; resident %.1f -> %.1f MB (%+.2f MB per 10 000 predictions: %s); "
          "open files %d -> %d (%s)" % (v["predictions_after_warmup"], v["resident_start_mb"], v["resident_end_mb"],
                                        v["resident_growth_mb_per_10k"], "ok, <= 2" if v["memory_ok"] else "over 2",
                                        v["open_files_start"], v["open_files_end"], "ok" if v["files_ok"] else "grew"))
    print("latency: median %.2f ms, p99 %.2f ms, p99.9 %.2f ms (%.2f x the median: %s), max %.2f ms" % (
        v["median_ms"], v["p99_ms"], v["p999_ms"], v["p999_ms"] / v["median_ms"] if v["median_ms"] else 0,
        "ok, <= 3" if v["tail_ok"] else "over 3", v["max_ms"]))
    if a.out:
        with open(a.out + ".tmp", "w") as f:
            json.dump(dict(loop="cxx" if a.cxx else "python", minutes=a.minutes, grippers=a.grippers, scenes=a.scenes,
                           reports=reports, verdict=v), f, indent=2)
        import os
        os.replace(a.out + ".tmp", a.out)
        print("wrote     " + a.out)
    sys.exit(0 if v["ok"] else 1)


if __name__ == "__main__":
    main()

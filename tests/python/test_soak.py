#!/usr/bin/env python3
"""xgrasp.soak and xgrasp.process_usage, and bench/soak.py's own Python loop, for a second or two
(ctest python.soak): reports that count on, a verdict that follows from its figures, bad options
as xgrasp.Error. No timed assertion."""
import os
import subprocess
import sys
import tempfile
import json

import xgrasp


def expect(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    u = xgrasp.process_usage()
    expect(u["resident_mb"] > 1 and u["open_files"] >= 3, u)
    with open(__file__) as f:
        expect(xgrasp.process_usage()["open_files"] == u["open_files"] + 1, "an open file is counted")
    seen = []
    r = xgrasp.soak(minutes=0.03, warmup_minutes=0.005, report_s=0.5, grippers=["wsg50"], scenes=1,
                    on_report=seen.append)
    expect(len(r["reports"]) >= 2 and len(seen) == len(r["reports"]), (len(seen), len(r["reports"])))
    counts = [x["predictions"] for x in r["reports"]]
    expect(counts == sorted(counts) and len(set(counts)) == len(counts), counts)
    expect(r["memory_ok"] == (r["resident_growth_mb_per_10k"] <= 2), r)
    expect(r["files_ok"] == (r["open_files_end"] <= r["open_files_start"]), r)
    expect(r["tail_ok"] == (r["p999_ms"] <= 3 * r["median_ms"]), r)
    expect(r["ok"] == (r["memory_ok"] and r["files_ok"] and r["tail_ok"]), r)
    for bad in (dict(minutes=0), dict(minutes=0.01, warmup_minutes=0.01), dict(grippers=[])):
        try:
            xgrasp.soak(**bad)
            raise AssertionError("accepted %r" % bad)
        except xgrasp.Error:
            pass
    # bench/soak.py: the loop in Python over the module (its own conversions included).
    script = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "soak.py")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "soak.json")
        p = subprocess.run([sys.executable, script, "--minutes", "0.03", "--warmup-minutes", "0.005",
                            "--report-s", "0.5", "--grippers", "wsg50", "--scenes", "1", "--out", out],
                           capture_output=True, text=True, timeout=120)
        expect(p.returncode in (0, 1), p.stdout + p.stderr)
        got = json.load(open(out))
        expect(len(got["reports"]) >= 2, got)
        expect(p.returncode == (0 if got["verdict"]["ok"] else 1), (p.returncode, got["verdict"]))
        expect("p99.9 ms" in p.stdout, p.stdout)
        p = subprocess.run([sys.executable, script, "--minutes", "0"], capture_output=True, text=True, timeout=60)
        expect(p.returncode == 2 and "--minutes" in p.stderr, p.stderr)
    print("python soak: ok")


if __name__ == "__main__":
    main()

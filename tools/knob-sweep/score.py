#!/usr/bin/env python3
"""One row of the knob table from track.csv files (one per seed) that carry the ground truth.

within 2 mm counts every projection (a rejected frame, which reports no position, is a miss);
"largest reported error" is over frames that report a position; trusted = ok or recovered."""
import csv
import math
import statistics
import sys


def seed_stats(path):
    errs, ok, ok_within2, trusted_worst, reported_worst = [], 0, 0, 0.0, 0.0
    with open(path + "/track.csv", newline="") as f:
        for r in csv.DictReader(f):
            e = float(r["error_mm"]) if r["error_mm"] not in ("inf", "nan", "") else math.inf
            errs.append(e)
            if math.isfinite(e):
                reported_worst = max(reported_worst, e)
            if r["status"] in ("ok", "recovered"):
                trusted_worst = max(trusted_worst, e)
            if r["status"] == "ok":
                ok += 1
                ok_within2 += e <= 2.0
    return dict(n=len(errs), within2=sum(e <= 2.0 for e in errs) / len(errs), median=statistics.median(errs),
                ok=ok, ok_within2=ok_within2, trusted_worst=trusted_worst, reported_worst=reported_worst)


def main():
    label, group, dirs = sys.argv[1], sys.argv[2], sys.argv[3:]
    s = [seed_stats(d) for d in dirs]
    w = [x["within2"] * 100 for x in s]
    med = [x["median"] for x in s]
    ok = sum(x["ok"] for x in s)
    okw = sum(x["ok_within2"] for x in s)
    n = sum(x["n"] for x in s)
    share = f"{100.0 * okw / ok:.1f} %" if ok else "—"
    fmt = lambda v: "inf" if not math.isfinite(v) else f"{v:.1f}"
    print(f"| {label} | {group} ({len(s)}) | {statistics.mean(w):.1f} % ({min(w):.1f} %) | "
          f"{statistics.median(med):.2f} ({max(med):.2f}) | {fmt(max(x['reported_worst'] for x in s))} | {ok}/{n} | "
          f"{share} | {fmt(max(x['trusted_worst'] for x in s))} |")


if __name__ == "__main__":
    main()

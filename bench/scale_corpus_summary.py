#!/usr/bin/env python3
"""Summary of the scale corpus from photos (bench/scale_corpus_images.sh): one line as the corpus's
(bench_scale_corpus) and its posterior calibration table, over the rows files given (several runs,
e.g. one per seed, summarise together; a room listed twice counts once, its last row).
Usage: bench/scale_corpus_summary.py ROWS [ROWS ...]"""
import re
import sys


def err_of(line):
    return float(re.search(r"err +([+-][0-9.]+)", line).group(1))


def post_of(line):
    return float(re.search(r"  p ([0-9.]+)", line).group(1))


def holds(line):
    """The 95 % interval column says "in" (other columns may hold the word too)."""
    return re.search(r"  p [0-9.]+  in ", line) is not None


def quantile(v, p):
    if not v:
        return float("nan")
    x = p * (len(v) - 1)
    i = int(x)
    return v[i] + (x - i) * (v[i + 1] - v[i]) if i + 1 < len(v) else v[-1]


def summary(rows):
    dec = [l for l in rows if "decides" in l]
    ok = [l for l in rows if " images ok " in l]
    okdec = [l for l in dec if " images ok " in l]
    err = sorted(abs(err_of(l)) for l in okdec)
    wrong = sum(abs(err_of(l)) > 5 for l in ok)
    cover = sum(holds(l) for l in ok)
    far = sum(1 for l in ok if re.search(r"miss ([0-9.]+)", l) and float(re.search(r"miss ([0-9.]+)", l).group(1)) > 2)
    ns = [l for l in rows if l.startswith("nonstandard")]
    print("images       rooms %d | oracle decides %d, answered %d (%.0f %%) | median |err| %.2f %% p90 %.2f %% | "
          "wrong (>5 %%) %d of %d rooms | 95 %% cover %d of %d answered | intervals missing by > 2 %%: %d | "
          "nonstandard refused %d of %d" % (len(rows), len(dec), len(okdec), 100.0 * len(okdec) / max(1, len(dec)),
          quantile(err, 0.5), quantile(err, 0.9), wrong, len(rows), cover, len(ok), far,
          sum(" images ok " not in l for l in ns), len(ns)))


def calibration(rows):
    """The chosen reading's posterior against how often it was right, by the corpus's bins and
    rules: right = |error| <= 10 % (half the distance to the nearest other reading), then within 5 %."""
    edges = [0, 0.5, 0.6, 0.8, 0.9, 0.95, 0.99, 1.0001]
    print("calibration: posterior bin | readings | right reading (|err| <= 10 %) | within 5 % | ok only: readings | right")
    read = [l for l in rows if " images ok " in l or " images ambiguous " in l]
    for lo, hi in zip(edges, edges[1:]):
        b = [l for l in read if lo <= post_of(l) < hi]
        if not b:
            continue
        right = [l for l in b if abs(err_of(l)) <= 10]
        close = [l for l in b if abs(err_of(l)) <= 5]
        okb = [l for l in b if " images ok " in l]
        right_ok = [l for l in okb if abs(err_of(l)) <= 10]
        print("  [%.2f, %.2f)  %3d  %3d (%.0f %%)  %3d (%.0f %%)  %3d  %3d (%.0f %%)" % (
            lo, min(1.0, hi), len(b), len(right), 100.0 * len(right) / len(b), len(close), 100.0 * len(close) / len(b),
            len(okb), len(right_ok), 100.0 * len(right_ok) / len(okb) if okb else 0.0))


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    by_room = {}
    for name in sys.argv[1:]:
        for line in open(name):
            if " images " in line:
                by_room[tuple(line.split()[:2])] = line
    rows = list(by_room.values())
    summary(rows)
    calibration(rows)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
# Summary of bench_folds output (one JSON line per surface; with STC_WEAVE_FOLDS, stderr's
# "folds N: kind n ..." lines in the same order): folds of the woven STC grouped by outcome.
import json
import re
import sys


def main():
    rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
    traces = []
    if len(sys.argv) > 2:
        traces = [re.findall(r"([a-z][a-z0-9 ]*?) (-?\d+)", l.split(":", 1)[1])
                  for l in open(sys.argv[2]) if l.startswith("folds ")]
    groups = {}
    kinds = {}
    for i, r in enumerate(rows):
        if r["weave"] != "STC_OK":
            key = "weave " + r["weave"]
        elif r["resolve"] == "STC_OK":
            key = "resolved, surface changed" if r["surface_changed"] else "resolved, same surface"
        else:
            key = "wedges left: " + r["resolve"]
        g = groups.setdefault(key, [0, 0, 0, 0, 0, 0, 0])
        g[0] += 1
        if "woven" in r:
            g[1] += r["woven"]["folds"]
            g[2] += r["woven"]["folds"] > 0
            g[3] += r["wedges"]
            g[4] += r["hexes"]
            g[5] += r["wedges"] == 0 and r["woven"]["folds"] > 0
        if "resolved" in r:
            g[6] += r["resolved"]["folds"]
        if i < len(traces):
            for name, n in traces[i]:
                kinds[name.strip()] = kinds.get(name.strip(), 0) + int(n)
    print(f"{'outcome':40} {'surfaces':>8} {'folds':>6} {'with folds':>10} {'wedges':>6} {'hexes':>6} {'no wedge, folds':>15} {'folds resolved':>14}")
    for k, g in sorted(groups.items()):
        print(f"{k:40} {g[0]:8} {g[1]:6} {g[2]:10} {g[3]:6} {g[4]:6} {g[5]:15} {g[6]:14}")
    if kinds:
        print("folds by operation kind:", kinds)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Each row's resets per 100 virtual m over the heuristic's, cell by cell (the same runs: a
suite walks every row on the same seeds), from a suite's results.json; then per row the mean
and the largest of those ratios over the cells. Prints a markdown table.

Usage: tools/ratio_table.py RESULTS.json [--cells PREFIX,...] [--against heuristic]

The general policy's goal (issue 28): mean <= 0.70 and every held-out cell <= 0.85.
"""
import argparse
import json


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--cells", default="", help="only cells whose id starts with one of these")
    ap.add_argument("--against", default="heuristic")
    a = ap.parse_args()
    pre = [p for p in a.cells.split(",") if p]
    with open(a.results) as f:
        r = json.load(f)
    m = {}
    for s in r["cell_stats"]:
        if not pre or any(s["cell"].startswith(p) for p in pre):
            m[(s["controller"], s["cell"])] = s["metrics"]["resets_per_100m_virtual"]["mean"]
    cells = sorted({c for _, c in m})
    rows = [x for x in dict.fromkeys(k for k, _ in m) if x != a.against]
    print(f"| cell | {a.against} | " + " | ".join(rows) + " |")
    print("|---|---:|" + "---:|" * len(rows))
    ratios = {x: [] for x in rows}
    for c in cells:
        h = m[(a.against, c)]
        line = f"| {c} | {h:.2f} |"
        for x in rows:
            v = m.get((x, c))
            if v is None:
                line += " |"
                continue
            ratios[x].append(v / h)
            line += f" {v:.2f} ({v / h:.3f}x) |"
        print(line)
    print()
    for x in rows:
        q = ratios[x]
        if q:
            print(f"- {x}: mean {sum(q) / len(q):.3f}x, largest {max(q):.3f}x, over {len(q)} cells")


if __name__ == "__main__":
    main()

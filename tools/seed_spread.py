#!/usr/bin/env python3
"""Seed spread of trained models: each model walks 100 km on the same evaluation seeds beside
the heuristic (ACTG, T2F, S2C), with `rdw eval`; prints one markdown row per model and the
mean +- SD over the models (the training seeds) of resets and mean |delta g_C| against the
heuristic's.

Usage: tools/seed_spread.py --rdw PATH --obstacles N --part curvature|joint
       [--room-file FILE] [--seeds 1000004,...] MODEL.onnx [MODEL.onnx ...]
"""
import argparse
import json
import statistics
import subprocess


def walk(rdw, obstacles, seed, steps, part=None, model=None, room_file=None):
    cmd = [rdw, "eval", "--json", "--steps", str(steps), "--seed", str(seed),
           "--obstacles", str(obstacles)]
    if room_file:
        cmd += ["--room-file", room_file]
    if model:
        cmd += ["--controller" if part == "joint" else f"--{part}", f"rl:{model}"]
    out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    s = out.get("summary", out)
    return s["resets"], s["mean_abs_delta_curvature"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rdw", required=True)
    ap.add_argument("--obstacles", type=int, required=True)
    ap.add_argument("--part", default="curvature")
    ap.add_argument("--seeds", default="1000004,1000005,1000006")
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--room-file", help="walk in this room (the models trained for it)")
    ap.add_argument("models", nargs="+")
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    heur = [walk(a.rdw, a.obstacles, s, a.steps, room_file=a.room_file) for s in seeds]
    h_resets = sum(r for r, _ in heur)
    h_osc = statistics.mean(d for _, d in heur)
    print(f"heuristic over seeds {a.seeds}: {h_resets} resets, mean abs delta g_C {h_osc:.5f}")
    print("| model | resets (sum over the seeds) | vs heuristic | mean abs delta g_C | vs heuristic |")
    print("|---|---|---|---|---|")
    ratios, oscs = [], []
    for m in a.models:
        runs = [walk(a.rdw, a.obstacles, s, a.steps, a.part, m, a.room_file) for s in seeds]
        r = sum(x for x, _ in runs)
        d = statistics.mean(x for _, x in runs)
        ratios.append(r / h_resets)
        oscs.append(d / h_osc)
        print(f"| `{m}` | {r} | {r / h_resets:.3f}x | {d:.5f} | {d / h_osc:.2f}x |")
    if len(ratios) > 1:
        print(f"| mean +- SD over {len(ratios)} training seeds | | "
              f"{statistics.mean(ratios):.3f}x +- {statistics.stdev(ratios):.3f} | | "
              f"{statistics.mean(oscs):.2f}x +- {statistics.stdev(oscs):.2f} |")


if __name__ == "__main__":
    main()

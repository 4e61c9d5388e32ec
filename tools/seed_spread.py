#!/usr/bin/env python3
"""Seed spread of trained models: each model walks 100 km on the same evaluation seeds beside
the heuristic (ACTG, T2F, S2C), with `rdw eval`; prints one markdown row per model and the
mean +- SD over the models (the training seeds) of resets and mean |delta g_C| against the
heuristic's.

Usage: tools/seed_spread.py --rdw PATH --obstacles N --part curvature|joint
       [--room-file FILE] [--seeds 1000004,...] [--card CARD.json [--overwrite]]
       MODEL.onnx [MODEL.onnx ...]

--card writes the figures into that model card as `seed_spread` (through a temporary file
and a rename; an existing `seed_spread` is replaced only with --overwrite). Each model's
training seed is read from its own card (MODEL.json beside it).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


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
    ap.add_argument("--card", help="write the figures into this card as `seed_spread`")
    ap.add_argument("--overwrite", action="store_true")
    ap.add_argument("models", nargs="+")
    a = ap.parse_args()
    if a.card:
        with open(a.card) as f:
            card = json.load(f)
        if "seed_spread" in card and not a.overwrite:
            print(f"{a.card}: has a seed_spread already (--overwrite replaces it)", file=sys.stderr)
            sys.exit(2)
    seeds = [int(s) for s in a.seeds.split(",")]
    heur = [walk(a.rdw, a.obstacles, s, a.steps, room_file=a.room_file) for s in seeds]
    h_resets = sum(r for r, _ in heur)
    h_osc = statistics.mean(d for _, d in heur)
    print(f"heuristic over seeds {a.seeds}: {h_resets} resets, mean abs delta g_C {h_osc:.5f}")
    print("| model | resets (sum over the seeds) | vs heuristic | mean abs delta g_C | vs heuristic |")
    print("|---|---|---|---|---|")
    rows = []
    for m in a.models:
        runs = [walk(a.rdw, a.obstacles, s, a.steps, a.part, m, a.room_file) for s in seeds]
        r = sum(x for x, _ in runs)
        d = statistics.mean(x for _, x in runs)
        print(f"| `{m}` | {r} | {r / h_resets:.3f}x | {d:.5f} | {d / h_osc:.2f}x |")
        try:
            with open(os.path.splitext(m)[0] + ".json") as f:
                trained = json.load(f).get("seed")
        except OSError:
            trained = None
        rows.append({"model": os.path.basename(m), "training_seed": trained, "resets": r,
                     "resets_vs_heuristic": r / h_resets,
                     "mean_abs_delta_curvature": d,
                     "oscillation_vs_heuristic": d / h_osc})
    ratios = [row["resets_vs_heuristic"] for row in rows]
    oscs = [row["oscillation_vs_heuristic"] for row in rows]
    if len(ratios) > 1:
        print(f"| mean +- SD over {len(ratios)} training seeds | | "
              f"{statistics.mean(ratios):.3f}x +- {statistics.stdev(ratios):.3f} | | "
              f"{statistics.mean(oscs):.2f}x +- {statistics.stdev(oscs):.2f} |")
    if a.card:
        sd = statistics.stdev if len(ratios) > 1 else (lambda v: None)
        card["seed_spread"] = {
            # The binary as `rdw`: the path is this machine's.
            "command": "tools/seed_spread.py " + " ".join("rdw" if x == a.rdw else x for x in sys.argv[1:]),
            "evaluation_seeds": seeds, "steps": a.steps, "obstacles": a.obstacles,
            "room_file": a.room_file,
            "heuristic": {"controller": "(ACTG, T2F, S2C)", "resets": h_resets,
                          "mean_abs_delta_curvature": h_osc},
            "models": rows,
            "resets_vs_heuristic": {"mean": statistics.mean(ratios), "sd": sd(ratios)},
            "oscillation_vs_heuristic": {"mean": statistics.mean(oscs), "sd": sd(oscs)},
        }
        tmp = a.card + ".tmp"
        with open(tmp, "w") as f:
            json.dump(card, f, indent=2)
            f.write("\n")
        os.replace(tmp, a.card)
        print(f"wrote seed_spread into {a.card}")


if __name__ == "__main__":
    main()

"""A training sweep on Ray Tune calling our PPO trainer (crates/train's binary, one process
per trial): configurations x seeds; each trial's card lands in --out as `train` writes it.

    cargo build --release -p train
    RDW_TRAIN=$CARGO_TARGET_DIR/release/train python crates/python/examples/ray_tune_train.py \
        --out /tmp/sweep --steps 200000 [--address auto]
"""

from __future__ import annotations

import argparse
from pathlib import Path


def main() -> None:
    from ray import tune

    import rdw.ray

    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--address", default=None)
    a = ap.parse_args()
    rdw.ray.init(a.address)
    space = {
        "component": "curvature",
        "obstacles": tune.grid_search([0, 1]),
        "seed": tune.grid_search([1, 2]),
        "steps": a.steps,
        "eval_steps": 100_000,
    }
    trainable = tune.with_resources(rdw.ray.tune_trainable(a.out.resolve()), {"cpu": 1})
    results = tune.Tuner(trainable, param_space=space).fit()
    for r in results:
        print(r.config, r.metrics.get("rl_resets_vs_heuristic"))


if __name__ == "__main__":
    main()

"""Train a curvature policy with Stable-Baselines3's PPO on the Rust environments and export
it to ONNX with the Unity ML-Agents 2.x names our loader expects (crates/policy/src/onnx.rs:
input `obs_0` [batch, 64]; outputs `deterministic_continuous_actions` and
`continuous_actions` [batch, 1], `version_number` = 3, `memory_size` = 0,
`continuous_action_output_shape` = 1; metadata `rdw.component` = curvature), so that

    rdw eval --curvature rl:OUT.onnx --distance 100

walks it. Needs `pip install stable-baselines3 onnx` (and torch, which SB3 pulls in); not
part of the tests.

    python crates/python/examples/sb3_ppo.py --steps 2000000 --out /tmp/sb3-curvature.onnx
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from pathlib import Path

import numpy as np


def main() -> None:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    import rdw
    from rdw.sb3 import RdwSB3VecEnv

    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2_000_000)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--episode-steps", type=int, default=10_000)
    ap.add_argument("--obstacles", type=int, default=0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--overwrite", action="store_true", help="replace an existing model, curve or card")
    a = ap.parse_args()
    # The model, its curve and its card: refused up front if any exists (before hours of
    # training), each written to a temporary file and renamed into place, the card last.
    outs = [a.out, a.out.with_suffix(".csv"), a.out.with_suffix(".json")]
    taken = [str(o) for o in outs if o.exists()]
    if taken and not a.overwrite:
        print(f"out: {', '.join(taken)} exists; pass --overwrite to replace it", file=sys.stderr)
        sys.exit(2)
    tmp = {o: o.with_name(f".{o.name}.tmp") for o in outs}

    env = RdwSB3VecEnv("curvature", a.envs, episode_steps=a.episode_steps, obstacles=a.obstacles)
    env.seed(a.seed)
    # The paper's network size (2 x 128, SPEC section 6); SB3's PPO defaults otherwise.
    model = PPO("MlpPolicy", env, n_steps=1024, batch_size=1024, learning_rate=3e-4, gamma=0.99,
                policy_kwargs=dict(net_arch=[128, 128], activation_fn=torch.nn.Tanh), seed=a.seed, verbose=0)

    curve: list[tuple[int, float]] = []

    class Curve(BaseCallback):
        """Mean reward per environment step over each rollout: the training curve."""

        def _on_rollout_end(self) -> None:
            r = self.model.rollout_buffer.rewards
            curve.append((self.num_timesteps, float(np.mean(r))))
            if len(curve) % 20 == 0:
                print(f"{self.num_timesteps:>10} steps  mean reward/step {curve[-1][1]:.4f}", flush=True)

        def _on_step(self) -> bool:
            return True

    model.learn(a.steps, callback=Curve())

    # The actor's mean, clipped to [-1, 1], as ML-Agents' deterministic output.
    policy = model.policy.to("cpu").eval()

    class Export(torch.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.net = policy.mlp_extractor.policy_net
            self.head = policy.action_net

        def forward(self, obs_0: torch.Tensor):
            mu = torch.clamp(self.head(self.net(obs_0)), -1.0, 1.0)
            one = torch.ones(1)
            return one * 3.0, one * 0.0, mu * 1.0, one * 1.0, mu

    names = ["version_number", "memory_size", "continuous_actions", "continuous_action_output_shape",
             "deterministic_continuous_actions"]
    a.out.parent.mkdir(parents=True, exist_ok=True)
    onnx_tmp = tmp[a.out]
    torch.onnx.export(Export(), (torch.zeros(1, rdw.OBS_SIZE),), str(onnx_tmp), input_names=["obs_0"],
                      output_names=names, dynamic_axes={"obs_0": {0: "batch"}, "continuous_actions": {0: "batch"},
                                                        "deterministic_continuous_actions": {0: "batch"}},
                      opset_version=13, dynamo=False)
    import onnx

    m = onnx.load(str(onnx_tmp))
    m.metadata_props.add(key="rdw.component", value="curvature")
    onnx.save(m, str(onnx_tmp))

    with open(tmp[outs[1]], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["steps", "mean_reward_per_step"])
        w.writerows(curve)
    # The model and curve in place, then the 100 km evaluation against the heuristic (by the
    # CLI's own evaluation, naming the model's file) and the card, last.
    for o in outs[:2]:
        os.replace(tmp[o], o)
    res = {
        "rl": rdw.evaluate(None, curvature=f"rl:{a.out}", distance=100.0, seed=1000004),
        "heuristic": rdw.evaluate(None, distance=100.0, seed=1000004),
    }
    tmp[outs[2]].write_text(json.dumps(res, indent=2))
    os.replace(tmp[outs[2]], outs[2])
    print(json.dumps({k: {"resets": v["resets"], "resets_per_100m": v["resets_per_100m"]} for k, v in res.items()}))


if __name__ == "__main__":
    main()

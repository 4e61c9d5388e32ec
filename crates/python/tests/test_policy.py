"""Our trained models from Python: `rdw.Policy` acting on the Gymnasium env's observations
walks exactly the journey `rl:FILE` walks inside the core (the same observation, the same
action mapping), so the env is the one the models were trained and are evaluated on."""

from __future__ import annotations

import numpy as np
import pytest

import rdw

STEPS = 5000


@pytest.mark.parametrize("seed", [1, 2])
def test_policy_in_the_env_equals_rl_part(root, seed):
    model = root / "models" / "rl-curvature.onnx"
    p = rdw.Policy(model)
    assert p.component == "curvature" and p.actions == 1
    env = rdw.RdwEnv("curvature", episode_steps=STEPS)
    obs, info = env.reset(seed=seed)
    for _ in range(STEPS):
        obs, _, _, _, info = env.step(p.act(obs))
    ev = rdw.evaluate(None, curvature=f"rl:{model}", steps=STEPS, seed=seed)
    assert ev["resets"] > 0
    assert info["episode_resets"] == ev["resets"]
    assert info["physical_m"] == ev["physical_m"]
    assert info["virtual_m"] == ev["virtual_m"]


def test_policy_batch_and_bad_input(root):
    p = rdw.Policy(root / "models" / "rl-curvature.onnx")
    obs = np.random.default_rng(0).uniform(-1, 1, (4, 64)).astype(np.float32)
    batch = p.act(obs)
    assert batch.shape == (4, 1)
    assert np.array_equal(batch[2], p.act(obs[2]))
    assert np.all(np.abs(batch) <= 1)
    with pytest.raises(ValueError, match="obs"):
        p.act(np.zeros(10, np.float32))
    with pytest.raises(ValueError, match="path"):
        rdw.Policy(root / "no-such-model.onnx")
    with pytest.raises(ValueError, match="actions"):
        rdw.Policy(root / "models" / "rl-curvature.onnx", actions=0)

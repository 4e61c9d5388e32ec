"""The vector env (one Rust call for N environments, next-step autoreset) equals N single
environments stepped by hand with Gymnasium's next-step rule."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import rdw


@pytest.mark.parametrize("component, episode_steps, steps", [("curvature", 23, 80), ("reset", 400, 40)])
def test_vector_equals_single_envs(component, episode_steps, steps):
    n = 5
    kw = {"obstacles": 1, "episode_steps": episode_steps}
    vec = rdw.RdwVectorEnv(component, n, **kw)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    singles = [rdw.RdwEnv(component, **kw) for _ in range(n)]
    obs, infos = vec.reset(seed=100)
    for i, e in enumerate(singles):
        o, info = e.reset(seed=100 + i)
        assert np.array_equal(obs[i], o)
        assert infos["physical_m"][i] == info["physical_m"]
    rng = np.random.default_rng(0)
    ended = [False] * n
    autoresets = 0
    for _ in range(steps):
        actions = rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        obs, rew, term, trunc, infos = vec.step(actions)
        for i, e in enumerate(singles):
            if ended[i]:  # Gymnasium's next step: reset, reward 0, not done
                o, info = e.reset()
                r, te, tr = 0.0, False, False
                ended[i] = False
                autoresets += 1
            else:
                o, r, te, tr, info = e.step(actions[i])
                ended[i] = te or tr
            assert np.array_equal(obs[i], o)
            assert rew[i] == np.float32(r)
            assert (term[i], trunc[i]) == (te, tr)
            for k in ("sim_steps", "resets", "episode_resets", "physical_m", "virtual_m",
                      "translation_gain", "curvature_gain"):
                assert infos[k][i] == info[k], k
            assert np.array_equal(infos["phys_pose"][i], info["phys_pose"])
    assert autoresets >= n  # the comparison went through autoresets


def test_reset_mask_resets_only_those():
    vec = rdw.RdwVectorEnv("curvature", 3, episode_steps=100)
    vec.reset(seed=1)
    for _ in range(5):
        obs, *_ = vec.step(np.zeros((3, 1), np.float32))
    mask = np.array([True, False, False])
    new, _ = vec.reset(seed=1, options={"reset_mask": mask})
    first, _ = rdw.RdwEnv("curvature", episode_steps=100).reset(seed=1)
    assert np.array_equal(new[0], first)
    # Environments 1 and 2 keep their episode going (and their last observation).
    assert np.array_equal(new[1:], obs[1:])
    o2, *_ = vec.step(np.zeros((3, 1), np.float32))
    assert not np.array_equal(o2[1], first)


def test_gymnasium_make_vec():
    import gymnasium as gym

    v = gym.make_vec("rdw/Curvature-v0", num_envs=3, vectorization_mode="vector_entry_point", episode_steps=50)
    obs, _ = v.reset(seed=0)
    assert obs.shape == (3, 64)
    obs, r, te, tr, _ = v.step(v.action_space.sample())
    assert r.shape == (3,)

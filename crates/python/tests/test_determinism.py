"""Same seed, same trajectory as the Rust environment: the Python environment's walk hashed
exactly as `_rdw.env_fingerprint` hashes its walk of `rdw_core::Env` (not through the
binding's VecEnv), bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import fnv1a

import rdw
from rdw import _rdw

DECISIONS = 150


def python_fingerprint(component: str, episode_steps: int, seed: int, **kw) -> int:
    env = rdw.RdwEnv(component, episode_steps=episode_steps, **kw)
    obs, _ = env.reset(seed=seed)
    h = fnv1a(obs.astype("<f4").tobytes())
    n = env.action_space.shape[0]
    for k in range(DECISIONS):
        a = np.array([_rdw.fingerprint_action(k * n + j) for j in range(n)], np.float32)
        want = [((i * 7919) % 2001) / 1000.0 - 1.0 for i in range(k * n, k * n + n)]
        assert np.array_equal(a, np.array(want, np.float32))  # the formula, in Python too
        obs, r, _, trunc, info = env.step(a)
        h = fnv1a(obs.astype("<f4").tobytes(), h)
        h = fnv1a(np.float32(r).astype("<f4").tobytes(), h)
        h = fnv1a(np.uint64(info["sim_steps"]).astype("<u8").tobytes(), h)
        h = fnv1a(np.uint64(info["resets"]).astype("<u8").tobytes(), h)
        h = fnv1a(bytes([int(trunc)]), h)
        if trunc:
            env.reset(seed=seed + 1 + k)
    return h


@pytest.mark.parametrize("component, episode_steps", [("curvature", 60), ("translation", 60), ("reset", 2500), ("joint", 2500)])
def test_same_trajectory_as_rust(component, episode_steps):
    kw = {"obstacles": 1}
    py = python_fingerprint(component, episode_steps, 7, **kw)
    rust = _rdw.env_fingerprint(rdw.scenario(kw), component, episode_steps, 7, DECISIONS)
    assert py == rust
    # The fingerprint sees the seed: another seed walks elsewhere.
    assert rust != _rdw.env_fingerprint(rdw.scenario(kw), component, episode_steps, 8, DECISIONS)


def test_seeded_reset_repeats_and_unseeded_continues():
    env = rdw.RdwEnv("curvature", episode_steps=40)
    a = [env.reset(seed=11)[0]] + [env.step([0.2])[0] for _ in range(10)]
    b = [env.reset(seed=11)[0]] + [env.step([0.2])[0] for _ in range(10)]
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    # Without a seed the next episode's seed comes from np_random: reproducible after a seed.
    env.reset(seed=11)
    c = env.reset()[0]
    env.reset(seed=11)
    d = env.reset()[0]
    assert np.array_equal(c, d)

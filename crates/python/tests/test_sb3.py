"""The Stable-Baselines3 VecEnv adapter: same-step reset with terminal_observation, without
SB3 installed; with SB3 (and torch) a few PPO updates run on it."""

from __future__ import annotations

import numpy as np
import pytest

import rdw
from rdw.sb3 import HAVE_SB3, RdwSB3VecEnv


def test_adapter_same_step_reset():
    n, length = 3, 12
    v = RdwSB3VecEnv("curvature", n, episode_steps=length)
    v.seed(5)
    obs = v.reset()
    single = rdw.RdwEnv("curvature", episode_steps=length)
    assert np.array_equal(obs[0], single.reset(seed=5)[0])
    for k in range(length):
        v.step_async(np.zeros((n, 1), np.float32))
        obs, rew, dones, infos = v.step_wait()
        o, r, _, tr, _ = single.step([0.0])
        assert rew[0] == np.float32(r)
        if k < length - 1:
            assert not dones.any() and np.array_equal(obs[0], o)
    assert dones.all()
    assert np.array_equal(infos[0]["terminal_observation"], o)
    assert infos[0]["TimeLimit.truncated"] is True
    # The returned observation is the next episode's first (drawn from np_random as RdwEnv draws).
    assert np.array_equal(obs[0], single.reset()[0])
    assert len(infos) == n and "sim_steps" in infos[1]


def test_adapter_returns_arrays_the_caller_owns():
    """SB3 keeps the last observation across the next step (``_last_obs``) and wrappers such
    as ``VecNormalize`` write into it: what the adapter returns is the caller's own copy, not
    the vector env's arrays (it steps them with ``copy=False``)."""
    v = RdwSB3VecEnv("curvature", 2, episode_steps=5)
    assert v.venv.copy is False and v.venv.info == "step"
    obs = v.reset()
    first = obs.copy()
    for _ in range(7):  # through an episode end and its same-step reset
        v.step_async(np.full((2, 1), 0.8, np.float32))
        new, rew, dones, infos = v.step_wait()
        assert np.array_equal(obs, first)  # not overwritten by the step
        for a in (new, rew, dones):
            a[...] = a  # writable
        obs, first = new, new.copy()


@pytest.mark.skipif(not HAVE_SB3, reason="stable-baselines3 is not installed")
def test_sb3_ppo_runs():  # pragma: no cover - optional
    from stable_baselines3 import PPO

    env = RdwSB3VecEnv("curvature", 4, episode_steps=64)
    PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, seed=0).learn(256)

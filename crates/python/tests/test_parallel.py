"""``rdw.parallel_env`` (issue 25): PettingZoo's own API test, one user equal to the
Gymnasium environment bit for bit, several users sharing one policy, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import rdw

pettingzoo = pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test  # noqa: E402

FOUR_USERS = """reset_buffer = 0.2
[room]
width = 8.0
depth = 8.0
[[users]]
x = -2.0
z = -2.0
heading = 45.0
[[users]]
x = 2.0
z = -2.0
heading = 135.0
[[users]]
x = -2.0
z = 1.0
heading = -45.0
[[users]]
x = 0.5
z = 0.5
heading = 180.0
[[obstacles.moving]]
path = [[-3.0, 3.0], [3.0, 3.0]]
speed = 0.28
radius = 0.3
"""


def test_parallel_api_test_passes():
    # Episodes of 60 cycles in 100: the test sees every agent truncated and removed. Its
    # warnings (an agent given a value after it left, ...) fail this test.
    env = rdw.parallel_env(users=4, episode_steps=60, room="8x8")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(env, num_cycles=100)
    assert env.possible_agents == ["user_0", "user_1", "user_2", "user_3"]


def test_room_file_with_users_and_a_moving_obstacle(tmp_path):
    f = tmp_path / "four.toml"
    f.write_text(FOUR_USERS)
    env = rdw.parallel_env(room_file=f, episode_steps=400)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(env, num_cycles=50)
    obs, infos = env.reset(seed=3)
    assert sorted(obs) == env.possible_agents == [f"user_{i}" for i in range(4)]
    total = 0
    for _ in range(400):
        obs, rew, term, trunc, infos = env.step({a: np.array([0.3], np.float32) for a in env.agents})
        for a in obs:
            assert env.observation_space(a).contains(obs[a]), a
            assert not term[a]
        total += sum(infos[a]["resets"] for a in infos)
        if not env.agents:
            break
    assert not env.agents and all(trunc.values())
    s = env.summary()
    assert s["users"] == 4 and s["resets"] == total > 0
    by = s["by_cause"]
    assert by["wall"] + by["obstacle"] + by["user"] + by["sync"] + by["inside"] == total
    assert by["user"] > 0, s
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_one_user_is_the_gymnasium_env_bit_for_bit():
    kw = dict(episode_steps=1500, room="6x5", reset_buffer=0.3)
    single = rdw.RdwEnv("curvature", **kw)
    crowd = rdw.parallel_env(users=1, **kw)
    for seed in (2, 11):
        o1, i1 = single.reset(seed=seed)
        o2, i2 = crowd.reset(seed=seed)
        assert o1.tobytes() == o2["user_0"].tobytes()
        resets = 0
        for k in range(1500):
            a = np.array([np.sin(0.37 * k)], np.float32)
            o1, r1, te1, tr1, i1 = single.step(a)
            o2, r2, te2, tr2, i2 = crowd.step({"user_0": a})
            assert o1.tobytes() == o2["user_0"].tobytes(), k
            assert np.float32(r1).tobytes() == np.float32(r2["user_0"]).tobytes(), k
            assert (te1, tr1) == (te2["user_0"], tr2["user_0"]), k
            for key in ("resets", "episode_resets", "physical_m", "virtual_m", "curvature_gain"):
                assert i1[key] == i2["user_0"][key], (k, key)
            assert np.array_equal(i1["phys_pose"], i2["user_0"]["phys_pose"]), k
            resets += i1["resets"]
            if tr1:
                break
        assert k == 1499 and not crowd.agents
        assert resets > 0


def test_same_seed_same_walk_and_seeding_from_np_random():
    def walk(env, seed):
        obs, _ = env.reset(seed=seed)
        out = [obs[a].tobytes() for a in env.possible_agents]
        for _ in range(50):
            obs, rew, *_ = env.step({a: np.array([0.5], np.float32) for a in env.agents})
            out += [obs[a].tobytes() for a in env.possible_agents] + [np.float32(rew[a]).tobytes() for a in rew]
        return out

    env = rdw.parallel_env(users=3, episode_steps=100)
    assert walk(env, 4) == walk(rdw.parallel_env(users=3, episode_steps=100), 4)
    assert walk(env, 4) != walk(env, 5)
    # reset() without a seed draws one from np_random, seeded by the last reset(seed=).
    env.reset(seed=9)
    a, _ = env.reset()
    env.reset(seed=9)
    b, _ = env.reset()
    assert all(a[k].tobytes() == b[k].tobytes() for k in a)


def test_bad_input_names_the_field():
    with pytest.raises(ValueError, match="users"):
        rdw.parallel_env(users=9)
    with pytest.raises(ValueError, match="users"):
        rdw.parallel_env(users=0)
    with pytest.raises(ValueError, match="episode_steps"):
        rdw.parallel_env(users=2, episode_steps=0)
    with pytest.raises(ValueError, match="obstacles.random"):
        rdw.parallel_env(users=2, obstacles=3)
    env = rdw.parallel_env(users=2, episode_steps=10)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="actions: no action for 'user_1'"):
        env.step({"user_0": 0.0})
    with pytest.raises(ValueError, match="actions"):
        env.step({"user_0": 0.0, "user_1": 0.0, "user_7": 0.0})
    with pytest.raises(ValueError, match="actions"):
        env.step({"user_0": float("nan"), "user_1": 0.0})
    with pytest.raises(ValueError, match="agent"):
        env.action_space("user_5")


def test_evaluate_of_a_crowd_is_rdw_eval_json(rdw_bin, tmp_path):
    import json
    import subprocess

    f = tmp_path / "four.toml"
    f.write_text(FOUR_USERS)
    got = rdw.evaluate({"room_file": f}, steps=1500)
    out = subprocess.run([rdw_bin, "eval", "--json", "--room-file", str(f), "--steps", "1500"],
                         check=True, capture_output=True, text=True).stdout
    assert got == json.loads(out)
    assert list(got) == ["crowd", "users"] and len(got["users"]) == 4
    assert got["crowd"]["resets"] == sum(u["resets"] for u in got["users"]) > 0

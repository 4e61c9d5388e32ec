"""The vector env (one Rust call for N environments, next-step autoreset) equals N single
environments stepped by hand with Gymnasium's next-step rule."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import rdw
from rdw import _rdw


@pytest.mark.parametrize("component, episode_steps, steps", [("curvature", 23, 80), ("reset", 400, 40)])
def test_vector_equals_single_envs(component, episode_steps, steps):
    n = 5
    kw = {"obstacles": 1, "episode_steps": episode_steps}
    vec = rdw.RdwVectorEnv(component, n, info="step", **kw)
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


def _old_infos(counts: np.ndarray, state: np.ndarray) -> dict:
    """The infos the vector env built from the native ``step``'s new arrays (before the
    buffers): the reference for ``current_infos`` and ``info="step"``."""
    infos = {name: counts[:, j] for j, name in enumerate(_rdw.COUNTS)}
    infos.update({name: state[:, j] for j, name in enumerate(_rdw.STATE[:4])})
    infos["phys_pose"], infos["virt_pose"] = state[:, 4:7], state[:, 7:10]
    return infos


@pytest.mark.parametrize("component, episode_steps", [("curvature", 37), ("joint", 90), ("reset", 700)])
def test_buffer_path_equals_the_new_arrays_path(component, episode_steps):
    """``step_into``/``reset_into`` (the env's own arrays) give bit for bit what ``step``/
    ``reset`` (new arrays per call) give, over a few hundred steps with autoresets in them;
    the vector env's infos equal the ones built from the new arrays."""
    n, kw = 9, {"obstacles": 2}
    k = 3 if component == "joint" else 1
    old = _rdw.VecEnv(rdw.scenario(kw), component, episode_steps, n)
    new = _rdw.VecEnv(rdw.scenario(kw), component, episode_steps, n)
    bufs = new.buffers()
    assert all(a is b for a, b in zip(bufs, new.buffers()))  # the same arrays every call
    seeds = np.arange(40, 40 + n, dtype=np.uint64)
    want = old.reset(seeds)
    assert new.reset_into(seeds) == (0, 0)
    for a, b in zip(want, bufs):
        assert np.array_equal(a, b)
    rng = np.random.default_rng(3)
    ended_total = resets_total = 0
    for step in range(300):
        actions = rng.uniform(-1.2, 1.2, size=n * k).astype(np.float32)
        next_seeds = rng.integers(0, 2**63, size=n, dtype=np.uint64)
        want = old.step(actions, next_seeds, True)
        ended, resets = new.step_into(actions, next_seeds, True)
        for name, a, b in zip(("obs", "reward", "done", "autoreset", "counts", "state"), want, bufs):
            assert a.dtype == b.dtype and a.shape == b.shape, name
            assert a.tobytes() == b.tobytes(), (name, step)
        assert (ended, resets) == (int(want[2].sum()), int(want[3].sum()))
        ended_total += ended
        resets_total += resets
        if step == 150:  # a masked reset in the middle, both ways
            mask = np.arange(n) % 2 == 0
            want = old.reset(seeds + 7, mask)
            new.reset_into(seeds + 7, mask)
            for a, b in zip(want, bufs):
                assert a.tobytes() == b.tobytes()
    assert ended_total > n and resets_total > n  # the comparison went through autoresets


def test_copy_false_hands_out_the_env_arrays_read_only():
    n = 4
    fast = rdw.RdwVectorEnv("curvature", n, episode_steps=50, copy=False, info="step")
    safe = rdw.RdwVectorEnv("curvature", n, episode_steps=50, info="step")
    assert safe.copy is True  # Gymnasium's SyncVectorEnv default
    o_fast, i_fast = fast.reset(seed=9)
    o_safe, i_safe = safe.reset(seed=9)
    assert np.array_equal(o_fast, o_safe)
    first_obs = o_safe.copy()
    for step in range(120):
        a = np.full((n, 1), np.float32(np.sin(step)))
        res_fast = fast.step(a)
        res_safe = safe.step(a)
        for x, y in zip(res_fast[:4], res_safe[:4]):
            assert x.tobytes() == y.tobytes() and x.dtype == y.dtype
        for key, v in res_safe[4].items():
            assert np.array_equal(res_fast[4][key], v), key
        if step == 0:
            first = res_fast
            with pytest.raises(ValueError):
                res_fast[0][0, 0] = 1.0  # read-only: only the Rust side writes
    # The same arrays every step, overwritten; copies are the caller's to keep.
    assert all(a is b for a, b in zip(first[:4], res_fast[:4]))
    assert res_safe[0] is not safe.step(np.zeros((n, 1), np.float32))[0]
    assert np.array_equal(o_safe, first_obs)  # a copy kept from reset did not change
    assert np.array_equal(o_fast, res_fast[0]) and not np.array_equal(o_fast, first_obs)


def test_info_modes():
    n, length = 3, 20
    envs = {m: rdw.RdwVectorEnv("curvature", n, episode_steps=length, info=m) for m in rdw.envs.INFO_MODES}
    for v in envs.values():
        v.reset(seed=4)
    ends = 0
    for step in range(3 * length + 5):
        a = np.full((n, 1), 0.5, np.float32)
        out = {m: v.step(a) for m, v in envs.items()}
        full = envs["step"].current_infos()
        trunc = out["step"][3]
        assert out["none"][4] == {}
        if trunc.any():
            ends += 1
            end = out["end"][4]
            for key in ("sim_steps", "episode_resets", "physical_m", "phys_pose"):
                assert np.array_equal(end[key], full[key]), key
                assert np.array_equal(end["_" + key], trunc), key
        else:
            assert out["end"][4] == {}
        for key, value in _old_infos(envs["step"]._counts, envs["step"]._state).items():
            assert np.array_equal(out["step"][4][key], value) and out["step"][4]["_" + key].all()
    assert ends == 3  # every environment ends at steps 19, 40, 61 (next-step autoreset)
    with pytest.raises(ValueError, match="info"):
        rdw.RdwVectorEnv("curvature", 2, info="sometimes")
    with pytest.raises(ValueError, match="copy"):
        rdw.RdwVectorEnv("curvature", 2, copy="yes")


def test_native_buffers_check_their_input():
    v = _rdw.VecEnv(rdw.scenario(), "curvature", 10, 3)
    with pytest.raises(ValueError, match="actions"):
        v.step_into(np.zeros(2, np.float32), np.zeros(3, np.uint64))
    with pytest.raises(ValueError, match="next_seeds"):
        v.step_into(np.zeros(3, np.float32), np.zeros(4, np.uint64))
    with pytest.raises(ValueError, match="actions"):
        v.step_into(np.array([0.0, np.nan, 0.0], np.float32), np.zeros(3, np.uint64))
    with pytest.raises(ValueError, match="mask"):
        v.reset_into(np.zeros(3, np.uint64), np.zeros(2, np.bool_))
    # A strided (non-contiguous) action array is read as well as a contiguous one.
    v.reset_into(np.arange(3, dtype=np.uint64))
    w = _rdw.VecEnv(rdw.scenario(), "curvature", 10, 3)
    w.reset_into(np.arange(3, dtype=np.uint64))
    strided = np.array([0.3, 9.0, -0.2, 9.0, 0.7, 9.0], np.float32)[::2]
    v.step_into(strided, np.zeros(3, np.uint64))
    w.step_into(np.ascontiguousarray(strided), np.zeros(3, np.uint64))
    assert v.buffers()[0].tobytes() == w.buffers()[0].tobytes()


def _walk(env, actions_seq, seeds_seq):
    out = []
    for a, s in zip(actions_seq, seeds_seq):
        env.step_into(a, s, True)
        out.append(tuple(b.tobytes() for b in env.buffers()))
    return out


def test_shared_steps_equal_one_env_at_a_time_and_threads_do_not_mix():
    """From 8 environments a call shares them with helper threads: 16 of them in one call
    equal 16 one-environment calls bit for bit; two Python threads stepping two vector envs
    at once (one call has the helpers, the other works alone) each get their own walk."""
    import threading

    n, length, steps = 16, 31, 120
    rng = np.random.default_rng(8)
    actions = [rng.uniform(-1, 1, size=n).astype(np.float32) for _ in range(steps)]
    seeds = [rng.integers(0, 2**63, size=n, dtype=np.uint64) for _ in range(steps)]
    start = np.arange(500, 500 + n, dtype=np.uint64)

    def batch():
        v = _rdw.VecEnv(rdw.scenario(obstacles=1), "curvature", length, n)
        v.reset_into(start)
        return v

    ones = [_rdw.VecEnv(rdw.scenario(obstacles=1), "curvature", length, 1) for _ in range(n)]
    for i, e in enumerate(ones):
        e.reset_into(start[i:i + 1])
    want_obs = []
    for a, s in zip(actions, seeds):
        rows = []
        for i, e in enumerate(ones):
            e.step_into(a[i:i + 1], s[i:i + 1], True)
            rows.append(e.buffers()[0].copy())
        want_obs.append(np.concatenate(rows))
    got = _walk(batch(), actions, seeds)
    for k, (w, g) in enumerate(zip(want_obs, got)):
        assert w.tobytes() == g[0], k
    results = [None, None]

    def run(j):
        results[j] = _walk(batch(), actions, seeds)

    threads = [threading.Thread(target=run, args=(j,)) for j in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == got and results[1] == got


@pytest.mark.parametrize("value, want", [("1", 1), ("3", 3), ("0", None), ("many", None)])
def test_rdw_vec_threads_sets_the_threads(value, want):
    """``RDW_VEC_THREADS`` (read once per process) sets the threads a call steps on; a value
    that is not a whole number from 1 leaves the default (the CPUs, at most 16)."""
    import os
    import subprocess
    import sys

    def threads(**extra):
        env = {k: v for k, v in os.environ.items() if k != "RDW_VEC_THREADS"} | extra
        code = "from rdw import _rdw; print(_rdw.vec_threads())"
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        return int(out.stdout)

    default = threads()
    assert 1 <= default <= 16
    assert threads(RDW_VEC_THREADS=value) == (want if want is not None else default)

"""Environment steps per second from Python, and CPU time per step (``time.process_time``
over the calls: every thread of the process), in one run: a minimal pure-Python reference
step (naive redirected walking with the 60-ray observation, for comparison only), the single
Gymnasium env, the vector env (one Rust call for N environments, GIL released) with and
without ``copy``, and the native calls alone.

    python crates/python/bench/speed.py [--seconds S] [--n 64]

Prints one table and a JSON line. Speed is measured, not tested."""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np

import rdw
from rdw import _rdw


class PurePythonRdw:
    """Naive redirected walking in plain Python, for the comparison only (no rule of the
    package comes from here): a 15 x 15 m room, 0.1 m steps along the heading, steer-to-centre
    curvature bent by the agent's action, a reset (turn to the centre) when the next step would
    come within 0.2 m of a wall, and the 64-value observation: position, angle to the centre,
    60 rays against the walls, the previous action."""

    W = D = 15.0
    RAYS = 60
    STEP = 0.1
    BUFFER = 0.2
    MAX_CURV = 1.0 / 7.5

    def __init__(self, seed: int = 0) -> None:
        import random

        self.rng = random.Random(seed)
        self.x, self.z, self.h = 0.0, 0.0, 0.0
        self.prev = 0.0
        self.diag = math.hypot(self.W, self.D)

    def ray(self, x: float, z: float, ang: float) -> float:
        dx, dz = math.cos(ang), math.sin(ang)
        hw, hd = self.W / 2, self.D / 2
        best = self.diag
        if dx > 1e-9:
            best = min(best, (hw - x) / dx)
        elif dx < -1e-9:
            best = min(best, (-hw - x) / dx)
        if dz > 1e-9:
            best = min(best, (hd - z) / dz)
        elif dz < -1e-9:
            best = min(best, (-hd - z) / dz)
        return best

    def step(self, action: float) -> tuple[list[float], float]:
        g_c = max(-1.0, min(1.0, action)) * self.MAX_CURV
        nx = self.x + self.STEP * math.cos(self.h)
        nz = self.z + self.STEP * math.sin(self.h)
        reward = 0.0
        if abs(nx) > self.W / 2 - self.BUFFER or abs(nz) > self.D / 2 - self.BUFFER:
            self.h = math.atan2(-self.z, -self.x)  # reset: face the centre
            reward -= 45.0
        else:
            self.x, self.z = nx, nz
            self.h += g_c * self.STEP
        rays = [self.ray(self.x, self.z, self.h + 2 * math.pi * k / self.RAYS) for k in range(self.RAYS)]
        reward += 0.2 * (min(rays) / max(rays) - 1.0) - 0.01 * (g_c / self.MAX_CURV) ** 2
        to_c = math.atan2(-self.z, -self.x) - self.h
        obs = [self.x / (self.W / 2), self.z / (self.D / 2), math.remainder(to_c, 2 * math.pi) / math.pi]
        obs += [r / self.diag for r in rays]
        obs.append(action)
        self.prev = action
        return obs, reward


def rate(fn, seconds: float, per_call: int) -> tuple[float, float]:
    """Env steps per second (wall clock) and CPU microseconds per env step (all threads of
    the process, ``time.process_time``) over repeated calls of ``fn``."""
    fn()  # warm
    n, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        fn()
        n += 1
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return n * per_call / wall, cpu / (n * per_call) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--n", type=int, default=64)
    a = ap.parse_args()
    episode = 1_000_000  # long episodes: the figure is steps, not resets of episodes
    out: dict[str, tuple[float, float]] = {}

    ref = PurePythonRdw()
    out["pure_python_reference"] = rate(lambda: ref.step(0.3), a.seconds, 1)

    env = rdw.RdwEnv("curvature", episode_steps=episode)
    env.reset(seed=1)
    act = np.array([0.3], np.float32)
    out["single_env"] = rate(lambda: env.step(act), a.seconds, 1)

    acts = np.full((a.n, 1), 0.3, np.float32)
    # The vector env: copy=False (the env's own arrays, nothing made per step) and the
    # default copy=True (Gymnasium's SyncVectorEnv default: copies of them).
    for copy in (False, True):
        vec = rdw.RdwVectorEnv("curvature", a.n, episode_steps=episode, copy=copy)
        vec.reset(seed=1)
        out[f"vector_env_n{a.n}" + ("_copy" if copy else "")] = rate(lambda: vec.step(acts), a.seconds, a.n)

    # The native calls alone (no Python layer): into the env's own arrays, and the older
    # call that returns new arrays.
    nat = _rdw.VecEnv(rdw.scenario(), "curvature", episode, a.n)
    nat.reset_into(np.arange(a.n, dtype=np.uint64))
    flat, seeds = acts.reshape(-1), np.zeros(a.n, np.uint64)
    out[f"native_step_into_n{a.n}"] = rate(lambda: nat.step_into(flat, seeds, True), a.seconds, a.n)
    out[f"native_step_n{a.n}"] = rate(lambda: nat.step(flat, seeds, True), a.seconds, a.n)

    ref_rate = out["pure_python_reference"][0]
    print(f"rdw speed ({platform.processor() or platform.machine()}, {os.cpu_count()} logical cores, "
          f"Python {platform.python_version()}, curvature env, {a.seconds:.0f} s each, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())})")
    for k, (v, cpu) in out.items():
        print(f"  {k:<26} {v:>12,.0f} env steps/s  {cpu:>7.3f} us CPU/step  "
              f"{v / ref_rate:>7.1f}x the pure-Python reference")
    print(json.dumps({k: {"steps_per_s": round(v), "cpu_us_per_step": round(cpu, 4)} for k, (v, cpu) in out.items()}))


if __name__ == "__main__":
    main()

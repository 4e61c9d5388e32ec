"""Scaling out on Ray: suite cells as Ray tasks merged into the same results.json, and
training sweeps (Ray Tune) that call our trainer (``crates/train``'s binary).

``ray.init()`` is local unless ``address`` is given (``"auto"`` or ``"ray://host:10001"``). On
a cluster every node needs this package and the repository (the suite file, recorded walks
and models it names) at the same path, e.g. through ``runtime_env={"working_dir": ...}``."""

from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path
from typing import Any

from . import _command, _default_suite, _rdw, suite_results


def init(address: str | None = None, **kw: Any) -> None:
    """``ray.init`` once: local by default, the cluster at ``address`` when given."""
    import ray

    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, **kw)


def _walk_remote():
    import ray

    @ray.remote
    def walk(path: str, jobs: list[tuple[int, int, int]]) -> list[str]:
        from rdw import _rdw as native

        return native.suite_walk(path, [tuple(j) for j in jobs])

    return walk


def suite(
    suite: str | os.PathLike | None = None,
    *,
    controllers: str | None = None,
    quick: bool = False,
    cells: str | None = None,
    address: str | None = None,
    tasks: int | None = None,
    out: str | os.PathLike | None = None,
    **init_kw: Any,
) -> dict[str, Any]:
    """``rdw suite run`` with the runs spread over Ray tasks (``tasks`` of them; default
    four per CPU of the cluster), merged by the CLI library's statistics into results.json
    (equal to :func:`rdw.suite`'s for the same selection, whatever the split)."""
    import ray

    init(address, **init_kw)
    path = str(Path(suite if suite is not None else _default_suite()).resolve())
    t0 = time.perf_counter()
    jobs = _rdw.suite_jobs(path, controllers, quick, cells)
    n = tasks or max(1, 4 * int(ray.cluster_resources().get("CPU", 1)))
    n = min(n, len(jobs)) or 1
    walk = _walk_remote()
    shares = [jobs[i::n] for i in range(n)]
    runs = [r for part in ray.get([walk.remote(path, s) for s in shares]) for r in part]
    secs = time.perf_counter() - t0
    return suite_results(path, runs, controllers=controllers, quick=quick, cells=cells, wall_seconds=secs,
                         command=_command("rdw.ray.suite", path, controllers, quick), out=out)


# -- training sweeps ----------------------------------------------------------------------

TRAIN_FLAGS = ("component", "obstacles", "path", "steps", "seed", "lambda", "envs", "episode_steps", "eval_steps", "config")


def train(config: dict[str, Any], out: str | os.PathLike, *, binary: str | os.PathLike | None = None,
          overwrite: bool = False) -> dict[str, Any]:
    """One run of our PPO trainer (``train --out OUT.onnx`` with ``config``'s keys as flags:
    component, obstacles, path, steps, seed, lambda, envs, episode_steps, eval_steps, config);
    returns the card it wrote (OUT.json). ``binary`` defaults to ``$RDW_TRAIN`` or ``train`` on
    the PATH (``cargo build --release -p train``)."""
    unknown = sorted(set(config) - set(TRAIN_FLAGS))
    if unknown:
        raise ValueError(f"{unknown[0]}: not a trainer flag (allowed: {', '.join(TRAIN_FLAGS)})")
    exe = os.fspath(binary or os.environ.get("RDW_TRAIN", "train"))
    out = Path(out)
    cmd = [exe, "--out", str(out), "--quiet"]
    for k, v in config.items():
        cmd += [f"--{k.replace('_', '-')}", str(v)]
    if overwrite:
        cmd.append("--overwrite")
    subprocess.run(cmd, check=True)
    return json.loads(out.with_suffix(".json").read_text())


def tune_trainable(out_dir: str | os.PathLike, binary: str | os.PathLike | None = None):
    """A Ray Tune function trainable: each trial trains with its config and reports the card's
    evaluation (``resets_per_100m`` of the policy and of the heuristic, the ratio)."""

    def trainable(config: dict[str, Any]) -> dict[str, Any]:
        name = "_".join(f"{k}-{v}" for k, v in sorted(config.items()))
        card = train(config, Path(out_dir) / f"{name}.onnx", binary=binary, overwrite=True)
        e = card["evaluation"]
        return {
            "resets_per_100m": e["rl"]["resets_per_100m"],
            "heuristic_resets_per_100m": e["heuristic"]["resets_per_100m"],
            "rl_resets_vs_heuristic": e["rl_resets_vs_heuristic"],
        }

    return trainable

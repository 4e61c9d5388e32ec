"""Stable-Baselines3's own ``VecEnv`` interface over :class:`rdw.RdwVectorEnv` (SB3 does not
take Gymnasium's vector API). Importable without SB3: then the class derives from ``object``
with the same methods.

SB3 resets an environment in the step its episode ends: the returned observation is the next
episode's first, the last one is in ``infos[i]["terminal_observation"]`` and
``infos[i]["TimeLimit.truncated"]`` is True (an episode only ends by its length here)."""

from __future__ import annotations

from typing import Any, Iterable, Sequence

import numpy as np

from .envs import RdwVectorEnv

try:  # pragma: no cover - depends on the environment
    from stable_baselines3.common.vec_env import VecEnv as _Base

    HAVE_SB3 = True
except ImportError:  # pragma: no cover
    _Base = object
    HAVE_SB3 = False


class RdwSB3VecEnv(_Base):  # type: ignore[misc, valid-type]
    """``num_envs`` environments of one part as an SB3 ``VecEnv`` (same-step reset, the
    batch stepped in one Rust call). Keywords go to :class:`rdw.RdwVectorEnv`; by default
    ``info="step"`` (SB3 hands every step's infos to its callbacks) and ``copy=False``
    (``step_wait`` copies what it returns)."""

    def __init__(self, component: str = "curvature", num_envs: int = 8, **kw: Any) -> None:
        kw.setdefault("info", "step")
        kw.setdefault("copy", False)
        self.venv = RdwVectorEnv(component, num_envs, **kw)
        self.render_mode = None
        self._actions: np.ndarray | None = None
        self._seeds: list[int | None] = [None] * num_envs
        self._reset_called = False
        if HAVE_SB3:
            super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        else:
            self.num_envs = num_envs
            self.observation_space = self.venv.single_observation_space
            self.action_space = self.venv.single_action_space

    # -- the VecEnv interface ------------------------------------------------------------
    def seed(self, seed: int | None = None) -> Sequence[None | int]:
        """Seeds for the next reset: ``seed + i`` for environment i (SB3's rule)."""
        self._seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        return self._seeds

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, _ = self.venv.reset(seed=seeds)
        self._seeds = [None] * self.num_envs
        self._reset_called = True
        return obs.copy()  # SB3 keeps it across the next step (the env's arrays change)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        if not self._reset_called:
            raise RuntimeError("step: call reset() first")
        assert self._actions is not None
        obs, reward, _, done, infos = self.venv.step(self._actions)
        # Copies first: the masked reset below rewrites the env's arrays.
        obs, reward, done = obs.copy(), reward.astype(np.float32), done.copy()
        rows = self._rows(infos)
        if done.any():
            for i in np.flatnonzero(done):
                rows[i]["terminal_observation"] = obs[i].copy()
                rows[i]["TimeLimit.truncated"] = True
            new, _ = self.venv.reset(options={"reset_mask": done.copy()})
            obs[done] = new[done]
        return obs, reward, done, rows

    def close(self) -> None:
        pass

    def _rows(self, infos: dict[str, Any]) -> list[dict[str, Any]]:
        keys = [k for k in infos if not k.startswith("_")]
        return [{k: infos[k][i] for k in keys} for i in range(self.num_envs)]

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        raise AttributeError(f"{attr_name}: the Rust environments have no settable attributes")

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any) -> list[Any]:
        raise AttributeError(f"{method_name}: the Rust environments have no per-environment methods")

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs

    def _indices(self, indices: Any) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices

"""The nonlinear channel stepped from Python: ChannelEnv and VectorEnv (Gymnasium's signature).

    env = hinflow.ChannelEnv("examples/cfd_short.toml", cfd__t_end=50)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

What the numbers are (src/hinflow/cfd/env.hpp has the details; [cfd.env] keys in
examples/defaults.toml):
    observation  the wall-shear perturbation du'/dy at each sensor of cfd.sensors.x;
    action       one pump input u per panel pair of cfd.actuators.x0, in the units of a .mat
                 controller's output (`hinflow design` writes them), clipped to the action
                 space, held over cfd.env.steps_per_action solver steps;
    reward       minus the mean squared wall-shear perturbation over the downstream window
                 [cfd.env.reward_x_start, cfd.env.reward_x_end] (default: last sensor to outflow);
    terminated   the flow diverged; truncated: t reached cfd.t_end.
With controller="K.mat" (or cfd.control.type = "statespace" in the configuration) the controller
runs inside, solved together with the flow exactly as in `hinflow simulate`, and the action is
added to its pump inputs: action 0 then reproduces `hinflow simulate` bit for bit.
"""
from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from . import _hinflow as _core


class Box:
    """A box of real vectors (gymnasium.spaces.Box's attributes, without gymnasium)."""

    def __init__(self, low: float, high: float, shape: tuple, dtype=np.float64):
        self.low = np.full(shape, low, dtype=dtype)
        self.high = np.full(shape, high, dtype=dtype)
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)

    def sample(self, rng: np.random.Generator | None = None) -> np.ndarray:
        rng = rng if rng is not None else np.random.default_rng()
        return rng.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _settings(config, overrides, keywords, controller, extra=None) -> tuple:
    from . import _config, _overrides

    ov = _overrides(overrides, keywords)
    if controller is not None:
        ov["cfd.control.type"] = "statespace"
        ov["cfd.control.file"] = os.fspath(controller)
    ov.update(extra or {})
    return _config(config), ov


class ChannelEnv:
    """One nonlinear channel flow with its sensors and panel pairs (see the module docstring)."""

    metadata: dict = {"render_modes": []}

    def __init__(self, config=None, *, controller=None, overrides=None, **keywords):
        cfg, ov = _settings(config, overrides, keywords, controller)
        self._env = _core.Env(cfg, ov)
        self._init(self._env)

    @classmethod
    def _wrap(cls, core_env) -> "ChannelEnv":
        self = cls.__new__(cls)
        self._env = core_env
        self._init(core_env)
        return self

    def _init(self, e) -> None:
        self.observation_space = Box(-e.max_shear, e.max_shear, (e.observations,))
        self.action_space = Box(-e.action_bound, e.action_bound, (e.actions,))
        self.dt = e.dt * e.steps_per_action  # time per env.step
        self.sensor_x = np.asarray(e.sensor_x)

    # Gymnasium's signature
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs = self._env.reset(seed)
        return obs, self._info()

    def step(self, action):
        a = np.zeros(self._env.actions) if action is None else np.asarray(action, dtype=np.float64).reshape(-1)
        obs, reward, terminated, truncated, message = self._env.step(a)
        info = self._info()
        if message:
            info["message"] = message
        return obs, reward, terminated, truncated, info

    def save(self, path) -> None:
        """The whole state (flow, pumps, controller inside, time, generator) to an HDF5 file."""
        self._env.save(os.fspath(path))

    def load(self, path) -> None:
        """Continues bit-identically from a file save() wrote for the same configuration."""
        self._env.load(os.fspath(path))

    def close(self) -> None:
        pass

    # more to look at
    @property
    def time(self) -> float:
        return self._env.time

    @property
    def controller_inside(self) -> bool:
        return self._env.controller_inside

    def wall_shear(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, du'/dy at the lower wall) on the solver's grid, fringe included (x >= cfd.length)."""
        return self._env.x, self._env.wall_shear()

    def _info(self) -> dict:
        q, u = self._env.actuator_state()
        return {"t": self._env.time, "q": q, "u": u, "phases": list(self._env.phases)}


class VectorEnv:
    """n independent channels stepped together, one thread each (cfd.threads = 1 per flow).

    per_env: n dicts of further overrides, one per flow (another Re, another disturbance);
    reset(seed=s) seeds flow i with s + i. A flow whose episode ends is reset in the same step
    (its last observation in infos[i]["final_observation"]).
    """

    def __init__(self, config=None, n: int = 2, *, per_env: Sequence[dict] | None = None, controller=None,
                 overrides=None, **keywords):
        if n < 1:
            raise _core.InputError(f"VectorEnv: n must be >= 1, got {n}")
        if per_env is not None and len(per_env) != n:
            raise _core.InputError(f"VectorEnv: per_env has {len(per_env)} entries for n = {n}")
        self.envs = []
        for i in range(n):
            extra = {"cfd.threads": 1}
            extra.update(per_env[i] if per_env else {})
            cfg, ov = _settings(config, overrides, keywords, controller, extra)
            self.envs.append(ChannelEnv._wrap(_core.Env(cfg, ov)))
        self.num_envs = n
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        out = [e.reset(seed=None if seed is None else seed + i) for i, e in enumerate(self.envs)]
        return np.stack([o for o, _ in out]), [i for _, i in out]

    def step(self, actions):
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        res = _core.step_many([e._env for e in self.envs], a)
        obs, rew, term, trunc, infos = [], [], [], [], []
        for e, (o, r, te, tr, msg) in zip(self.envs, res):
            info: dict[str, Any] = e._info()
            if msg:
                info["message"] = msg
            if te or tr:
                info["final_observation"] = o
                o, _ = e.reset()
            obs.append(o), rew.append(r), term.append(te), trunc.append(tr), infos.append(info)
        return np.stack(obs), np.asarray(rew), np.asarray(term), np.asarray(trunc), infos

    def close(self) -> None:
        pass

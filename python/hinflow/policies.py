"""Reference policies for ChannelEnv, and the score of an episode.

    ZeroPolicy          no action (the uncontrolled flow, or the controller inside alone)
    RandomPolicy        uniform in the action space (a baseline a learner must beat)
    ProportionalPolicy  u_j = gain * y_{sensor_j}: each panel pair driven by one sensor
    LinearPolicy        a linear controller (A, B, C, D: u = K y), e.g. a design's H-infinity
                        controller, run in Python outside the flow solver (Tustin discretisation
                        at the env's action period, one action period of delay)
The H-infinity controller solved together with the flow (as `hinflow simulate` runs it) is
ChannelEnv(config, controller="design/controller.mat") with ZeroPolicy.
"""
from __future__ import annotations

import numpy as np


class ZeroPolicy:
    def __init__(self, env):
        self.n = env.action_space.shape[0]

    def reset(self) -> None:
        pass

    def __call__(self, obs) -> np.ndarray:
        return np.zeros(self.n)


class RandomPolicy:
    def __init__(self, env, seed: int = 0, scale: float = 1.0):
        self.space, self.scale, self.seed = env.action_space, scale, seed
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        self.rng = np.random.default_rng(self.seed)

    def __call__(self, obs) -> np.ndarray:
        return self.scale * self.space.sample(self.rng)


class ProportionalPolicy:
    """u_j = gain * obs[sensors[j]] (default: sensor j for pair j)."""

    def __init__(self, env, gain: float, sensors=None):
        n = env.action_space.shape[0]
        self.gain = gain
        self.sensors = list(sensors) if sensors is not None else list(range(n))
        if len(self.sensors) != n:
            raise ValueError(f"ProportionalPolicy: {len(self.sensors)} sensors for {n} panel pairs")

    def reset(self) -> None:
        pass

    def __call__(self, obs) -> np.ndarray:
        return self.gain * np.asarray(obs)[self.sensors]


class LinearPolicy:
    """u = K y for a continuous controller x' = A x + B y, u = C x + D y, discretised by Tustin.

    sensors: the observations the controller reads, in its input order (default: all).
    """

    def __init__(self, env, controller, sensors=None):
        from . import as_statespace

        k = as_statespace(controller)
        a, b, c, d = (np.array(m) for m in k)
        h = env.dt
        n = a.shape[0]
        self.sensors = list(sensors) if sensors is not None else list(range(env.observation_space.shape[0]))
        if len(self.sensors) != b.shape[1]:
            raise ValueError(f"LinearPolicy: the controller has {b.shape[1]} inputs, {len(self.sensors)} sensors given")
        if d.shape[0] != env.action_space.shape[0]:
            raise ValueError(f"LinearPolicy: the controller has {d.shape[0]} outputs, "
                             f"the env {env.action_space.shape[0]} panel pairs")
        m = np.eye(n) - 0.5 * h * a
        self.ad = np.linalg.solve(m, np.eye(n) + 0.5 * h * a)
        self.bd = np.linalg.solve(m, b) * h
        self.c, self.d = c, d
        self.x = np.zeros(n)

    def reset(self) -> None:
        self.x[:] = 0

    def __call__(self, obs) -> np.ndarray:
        y = np.asarray(obs)[self.sensors]
        u = self.c @ self.x + self.d @ y
        self.x = self.ad @ self.x + self.bd @ y
        return u


def evaluate(env, policy, *, seed: int | None = None, max_steps: int | None = None) -> dict:
    """One episode: {'score': sum of rewards, 'steps', 'terminated', 'mean_reward', 't'}."""
    obs, info = env.reset(seed=seed)
    policy.reset()
    score, steps, terminated = 0.0, 0, False
    while max_steps is None or steps < max_steps:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        score += reward
        steps += 1
        if terminated or truncated:
            break
    return {"score": score, "steps": steps, "terminated": bool(terminated), "mean_reward": score / max(steps, 1),
            "t": info["t"]}

"""A random-policy and a proportional-policy episode in the nonlinear channel, next to no control:
what a learning loop sees (observations: sensor shear; actions: pump inputs; reward: minus the
downstream shear energy). Run: PYTHONPATH=build/python /usr/bin/python3 python/examples/episodes.py"""
import numpy as np
import hinflow

cfg = {"cfd.control.type": "none", "cfd.grid.nx": 384, "cfd.grid.ny": 33, "cfd.dt": 0.05, "cfd.t_end": 60.0,
       "cfd.env.reward_x_end": 120.0}
env = hinflow.ChannelEnv("examples/cfd_controller.toml", overrides=cfg)
print("observation space", env.observation_space, "action space", env.action_space)
for name, policy in [("no control", hinflow.ZeroPolicy(env)),
                     ("random", hinflow.RandomPolicy(env, seed=0, scale=0.1)),
                     # pair j driven by the sensor before it (the upstream sensor for pair 1)
                     ("proportional", hinflow.ProportionalPolicy(env, gain=-1e-4, sensors=[0, 1, 2, 3]))]:
    r = hinflow.evaluate(env, policy, seed=0)
    print(f"{name:>13}: score {r['score']:.4e} in {r['steps']} steps (terminated: {r['terminated']})")

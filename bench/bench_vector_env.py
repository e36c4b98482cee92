"""VectorEnv throughput against n ChannelEnvs stepped one after the other, in the same run.

Run (after the build):  PYTHONPATH=build/python /usr/bin/python3 bench/bench_vector_env.py [NX NY STEPS]
Default: the shortened setting of the main job (768 x 49, dt 0.025), 200 actions of 10 solver steps
per flow; n = 1, 2, 4. Prints env steps (actions) per second for both and their ratio (the speed-up of
stepping the flows together on the cores). Each flow runs its solver on one thread (cfd.threads = 1)
in both, so the ratio is what the cores give, not a change of solver.
"""
import os
import sys
import time

import numpy as np

import hinflow

here = os.path.dirname(os.path.abspath(__file__))
nx, ny, steps = (int(a) for a in sys.argv[1:4]) if len(sys.argv) > 3 else (768, 49, 200)
cfg = os.path.join(here, "..", "examples", "cfd_controller.toml")
ov = {"cfd.control.type": "none", "cfd.grid.nx": nx, "cfd.grid.ny": ny, "cfd.t_end": 1e6, "cfd.threads": 1,
      "cfd.env.steps_per_action": 10}
rng = np.random.default_rng(0)
print(f"bench_vector_env: {nx} x {ny}, {steps} actions x 10 solver steps per flow, {os.cpu_count()} cores")
print(f"{'n':>3} {'sequential env steps/s':>24} {'VectorEnv env steps/s':>23} {'ratio':>6}")
for n in (1, 2, 4):
    actions = 1e-4 * rng.uniform(-1, 1, (steps, n, 4))
    singles = [hinflow.ChannelEnv(cfg, overrides=ov) for _ in range(n)]
    for e in singles:
        e.reset()
    t0 = time.perf_counter()
    for k in range(steps):
        for i, e in enumerate(singles):
            e.step(actions[k, i])
    seq = n * steps / (time.perf_counter() - t0)
    vec = hinflow.VectorEnv(cfg, n, overrides=ov)
    vec.reset()
    t0 = time.perf_counter()
    for k in range(steps):
        vec.step(actions[k])
    par = n * steps / (time.perf_counter() - t0)
    print(f"{n:>3} {seq:>24.1f} {par:>23.1f} {par / seq:>6.2f}")

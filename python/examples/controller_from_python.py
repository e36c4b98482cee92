"""The paper's robust design from Python, its controller closed around the plant in numpy, and the
controller in the nonlinear loop, stepped from Python (a short, coarse run).

Run: PYTHONPATH=build/python /usr/bin/python3 python/examples/controller_from_python.py
(about a minute: the design is the paper's, the flow 384 x 33 up to t = 100)."""
import numpy as np
import hinflow

fast = {"design.paper_weights_check": False, "design.reduction.orders": [32], "design.reduction.smallest_order": False}
d = hinflow.design("examples/paper.toml", overrides=fast, out="design_py")
print(f"gamma = {d.gamma:.6f} (guaranteed: {d.guaranteed}), controller order {d.controller.states}")
print("reduction factor at omega = 0.22:", d.report["closed_loop_analysis"]["reduction_factor_at_0.22"])
A, B, C, D = d.controller  # numpy arrays, as python-control's ss() takes them

coarse = {"cfd.grid.nx": 384, "cfd.grid.ny": 33, "cfd.dt": 0.05, "cfd.t_end": 100.0, "cfd.env.reward_x_end": 120.0}
for name, kw in [("no control", {"overrides": dict(coarse, **{"cfd.control.type": "none"})}),
                 ("H-infinity", {"overrides": coarse, "controller": "design_py/controller.mat"})]:
    env = hinflow.ChannelEnv("examples/cfd_controller.toml", **kw)
    r = hinflow.evaluate(env, hinflow.ZeroPolicy(env))
    print(f"{name:>12}: score {r['score']:.4e} over t = {r['t']:.0f} (mean downstream shear energy {-r['mean_reward']:.3e})")

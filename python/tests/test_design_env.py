"""The design and the stepping interface against the CLI, on one paper design (computed once by
the CLI and once from Python, with the fast settings of tests/cli/test_design.sh):

  - hinflow.design gives the CLI's gamma, controller and report; the loop closed in numpy from
    the exported (A, B, C, D) has that gamma; scipy takes the matrices as they are;
  - ChannelEnv with the H-infinity controller inside and action 0 reproduces `hinflow simulate`
    with the same controller bit for bit (sensor shears, panel amplitudes, pump inputs);
  - save/load restores the whole state (flow, pumps, controller, external actions): bit-identical;
  - the H-infinity controller as the reference policy scores above the uncontrolled flow and a
    random policy; reset(seed) draws reproducible inlet phases; VectorEnv equals n single envs;
  - hinflow.cascade with the design's controller in memory gives the CLI's cascade.json from the
    controller file, bit for bit, and its arrays are cascade.h5's;
  - bad input raises InputError naming the culprit.
"""
import json

import h5py
import numpy as np
import pytest

import hinflow
from conftest import EXAMPLES, run_cli

FAST = {"design.paper_weights_check": False, "design.reduction.orders": [32], "design.reduction.smallest_order": False}
# The nonlinear loop on a coarse grid (the design pipeline's nonlinear test uses 384 x 33 too).
LOOP = {"cfd.grid.nx": 384, "cfd.grid.ny": 33, "cfd.dt": 0.05, "cfd.t_end": 10.0, "cfd.output.series_every": 1,
        "cfd.output.wall_times": [10.0], "cfd.output.field_times": [10.0], "cfd.output.checkpoint_every": 0.0,
        "cfd.inflow.os_n": 80, "cfd.env.steps_per_action": 1}


@pytest.fixture(scope="module")
def designs(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    sets = [x for k, v in FAST.items() for x in ("--set", f"{k}={json.dumps(v).lower()}")]
    run_cli("design", EXAMPLES / "paper.toml", "--out", d / "cli", "--no-figures", *sets)
    py = hinflow.design(EXAMPLES / "paper.toml", overrides=FAST, out=d / "py", progress=False)
    return d, py


def lft(p, k, nmeas, ncon):
    """F_l(P, K) in numpy (u = K y), the independent check of the exported closing convention."""
    a, b, c, d = (np.array(m) for m in p)
    ak, bk, ck, dk = (np.array(m) for m in k)
    nw, nz = b.shape[1] - ncon, c.shape[0] - nmeas
    b1, b2, c1, c2 = b[:, :nw], b[:, nw:], c[:nz], c[nz:]
    d11, d12, d21, d22 = d[:nz, :nw], d[:nz, nw:], d[nz:, :nw], d[nz:, nw:]
    r = np.linalg.inv(np.eye(ncon) - dk @ d22)
    s = np.linalg.inv(np.eye(nmeas) - d22 @ dk)
    acl = np.block([[a + b2 @ r @ dk @ c2, b2 @ r @ ck], [bk @ s @ c2, ak + bk @ s @ d22 @ ck]])
    bcl = np.vstack([b1 + b2 @ r @ dk @ d21, bk @ s @ d21])
    ccl = np.hstack([c1 + d12 @ r @ dk @ c2, d12 @ r @ ck])
    dcl = d11 + d12 @ r @ dk @ d21
    return acl, bcl, ccl, dcl


def test_design_equals_the_cli(designs):
    d, py = designs
    with open(d / "cli" / "design.json") as f:
        j = json.load(f)
    assert py.guaranteed and py.gamma < 1
    assert py.succeeded == j["succeeded"] and py.amplifies == (not j["reduced_downstream"])
    assert py.gamma == j["synthesis"]["gamma"]
    assert py.report["synthesis"]["rho"] == j["synthesis"]["rho"]
    k = hinflow.read_statespace(d / "cli" / "controller.mat")
    assert all(np.array_equal(a, b) for a, b in zip(py.controller, k))
    p = hinflow.read_statespace(d / "cli" / "plant.mat")
    assert all(np.array_equal(a, b) for a, b in zip(py.plant, p))
    # the loop closed in numpy from the exported matrices has the design's gamma
    cl = lft(py.plant, py.controller, py.nmeas, py.ncon)
    assert np.max(np.linalg.eigvals(cl[0]).real) < 0
    g = hinflow.hinfnorm(cl)["hinf_norm"]
    print(f"gamma {py.gamma:.8f}, numpy-closed loop {g:.8f}")
    assert g == pytest.approx(py.gamma, rel=1e-6)  # measured agreement ~1e-9
    red = [r for r in py.reduced if r["order"] == 32 and r["primary"]]
    assert red and red[0]["gamma"] < 1
    # the matrices are plain float64 numpy arrays: scipy's StateSpace (as python-control) takes them
    scipy_signal = pytest.importorskip("scipy.signal")
    sys = scipy_signal.StateSpace(*py.controller)
    assert sys.A.shape == (py.controller.states, py.controller.states)


def test_cascade_equals_the_cli(designs, tmp_path):
    d, py = designs
    shifts = {"cascade.shifts": ["0", "40pi"]}
    j = json.loads(run_cli("cascade", EXAMPLES / "paper.toml", "--out", tmp_path / "cli", "--no-figures", "--json",
                           "--set", 'cascade.shifts=["0", "40pi"]',
                           "--set", f'cascade.controllers=["{d / "py" / "controller.mat"}"]').stdout)
    r = hinflow.cascade(EXAMPLES / "paper.toml", overrides=shifts, controllers=py.controller, out=tmp_path / "py",
                        progress=False)
    print(f"two blocks 40 pi apart: {r['total']['at_0.22']:.6g} at 0.22, coupling {r['coupling']['at_0.22']:.6g}")
    for k in ("at_0.22", "worst_in_band", "band_rms", "worst_omega"):
        assert r["total"][k] == j["total"][k], k  # the same computation on the same matrices
    assert r["coupling"]["max_abs_log10_in_band"] == j["coupling"]["max_abs_log10_in_band"]
    assert r["controllers"] == ["controllers[0]", "controllers[0]"]
    with h5py.File(tmp_path / "cli" / "cascade.h5", "r") as f:
        zc = f["Z_controlled"][()]
        assert np.array_equal(r["Z_controlled"], zc)  # h5py reads the compound {r, i} as complex
        assert np.array_equal(r["x"], f["x"][()])
    assert r["Z_controlled_prefix"][-1].shape == r["Z_controlled"].shape
    # one model per block, and their number checked
    r2 = hinflow.cascade(EXAMPLES / "paper.toml", overrides=shifts, controllers=[py.controller, py.controller],
                         progress=False)
    assert r2["total"]["at_0.22"] == r["total"]["at_0.22"]
    with pytest.raises(hinflow.InputError, match="one model for every block or one per block"):
        hinflow.cascade(EXAMPLES / "paper.toml", overrides=shifts, controllers=[py.controller] * 3, progress=False)
    with pytest.raises(hinflow.InputError, match="overlaps"):
        hinflow.cascade(EXAMPLES / "paper.toml", overrides={"cascade.shifts": ["0", "4pi"]}, controllers=py.controller,
                        progress=False)


def loop_config(controller):
    cfg = dict(LOOP)
    cfg["cfd.control.file"] = str(controller)
    return cfg


def test_env_with_the_controller_inside_reproduces_simulate(designs, tmp_path):
    d, _ = designs
    ov = loop_config(d / "cli" / "controller.mat")
    hinflow.simulate(EXAMPLES / "cfd_controller.toml", out=tmp_path / "sim", overrides=ov, progress=False)
    env = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov)
    assert env.controller_inside
    obs, info = env.reset()
    ys, qs, us = [obs], [info["q"]], [info["u"]]
    while True:
        obs, reward, terminated, truncated, info = env.step(None)
        ys.append(obs), qs.append(info["q"]), us.append(info["u"])
        if terminated or truncated:
            break
    assert truncated and not terminated
    with h5py.File(tmp_path / "sim" / "simulation.h5", "r") as f:
        assert np.array_equal(np.array(ys), f["series/sensor_shear"][()])
        assert np.array_equal(np.array(qs), f["series/q"][()])
        assert np.array_equal(np.array(us), f["series/u"][()])
    print(f"{len(ys)} samples bit-identical; |q| max {np.abs(qs).max():.3e}")
    with pytest.raises(hinflow.InputError, match="episode has ended"):
        env.step(None)


def test_save_and_load_restore_the_whole_state(designs, tmp_path):
    d, _ = designs
    ov = loop_config(d / "cli" / "controller.mat")
    env = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov)
    rng = np.random.default_rng(7)
    print("seed 7")
    env.reset()
    actions = [0.3 * env.action_space.sample(rng) for _ in range(120)]
    for a in actions[:60]:
        env.step(a)
    env.save(tmp_path / "state.h5")
    first = [env.step(a)[:2] for a in actions[60:]]
    env.load(tmp_path / "state.h5")
    again = [env.step(a)[:2] for a in actions[60:]]
    other = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov)
    other.load(tmp_path / "state.h5")
    fresh = [other.step(a)[:2] for a in actions[60:]]
    for (o1, r1), (o2, r2), (o3, r3) in zip(first, again, fresh):
        assert np.array_equal(o1, o2) and r1 == r2
        assert np.array_equal(o1, o3) and r1 == r3
    with h5py.File(tmp_path / "state.h5", "r") as f:
        assert "configuration" in f.attrs and "/loop/state" in f and "/external/state" in f
    # a state of another configuration is refused by name
    bad = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=dict(ov, **{"cfd.grid.nx": 256}))
    with pytest.raises(hinflow.InputError, match="state.h5.*psih"):
        bad.load(tmp_path / "state.h5")


def scores(env_kw, policy_of):
    # t <= 150 (the controlled shear settles by t ~ 300-400 at the paper's setting), the reward
    # window from the last sensor to x = 110, one action every 10 solver steps
    ov = dict(LOOP, **{"cfd.t_end": 150.0, "cfd.env.steps_per_action": 10, "cfd.env.reward_x_start": 91.6,
                       "cfd.env.reward_x_end": 110.0})
    ov.update(env_kw.pop("overrides", {}))
    env = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov, **env_kw)
    return hinflow.evaluate(env, policy_of(env))


def test_reference_policy_beats_no_control_and_random(designs):
    d, py = designs
    none = {"overrides": {"cfd.control.type": "none"}}
    zero = scores(dict(none), hinflow.ZeroPolicy)
    rand = scores(dict(none), lambda e: hinflow.RandomPolicy(e, seed=3))
    hinf = scores({"controller": d / "cli" / "controller.mat"}, hinflow.ZeroPolicy)
    outside = scores(dict(none), lambda e: hinflow.LinearPolicy(e, py.controller))
    print(f"scores: none {zero['score']:.4e}, random (seed 3) {rand['score']:.4e}, H-inf inside {hinf['score']:.4e}, "
          f"H-inf from Python {outside['score']:.4e}; energy ratios {zero['score'] / hinf['score']:.3f}, "
          f"{zero['score'] / outside['score']:.3f}")
    assert not any(s["terminated"] for s in (zero, rand, hinf, outside))
    # downstream shear energy over t <= 150: measured 3.03x less with the controller inside, 3.00x
    # with it run from Python (Tustin, one action period late); random actions raise it (11.6x more)
    assert zero["score"] / hinf["score"] > 2.5
    assert zero["score"] / outside["score"] > 2.5
    assert rand["score"] < zero["score"]


def test_reset_seeds_and_vector_env():
    ov = dict(LOOP, **{"cfd.control.type": "none", "cfd.env.random_phase": True, "cfd.t_end": 2.0})
    env = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov)
    o1, i1 = env.reset(seed=11)
    o2, i2 = env.reset(seed=11)
    o3, i3 = env.reset(seed=12)
    assert i1["phases"] == i2["phases"] != i3["phases"] and np.array_equal(o1, o2) and not np.array_equal(o1, o3)
    per = [{"cfd.re": 9000.0}, {"cfd.re": 11000.0}]
    vec = hinflow.VectorEnv(EXAMPLES / "cfd_controller.toml", 2, per_env=per, overrides=ov)
    singles = [hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=dict(ov, **p, **{"cfd.threads": 1}))
               for p in per]
    obs, _ = vec.reset(seed=5)
    single_obs = [s.reset(seed=5 + i)[0] for i, s in enumerate(singles)]
    assert np.array_equal(obs, np.stack(single_obs))
    rng = np.random.default_rng(1)
    for _ in range(40):  # t_end = 2: both episodes end, and the vector env resets them in that step
        a = np.stack([vec.single_action_space.sample(rng) for _ in range(2)])
        o, r, te, tr, infos = vec.step(a)
        for i, s in enumerate(singles):
            so, sr, ste, str_, _ = s.step(a[i])
            assert r[i] == sr and (te[i], tr[i]) == (ste, str_)
            assert np.array_equal(infos[i]["final_observation"] if te[i] or tr[i] else o[i], so)
            if ste or str_:
                assert np.array_equal(o[i], s.reset()[0])


def test_bad_input():
    ov = dict(LOOP, **{"cfd.control.type": "none"})
    env = hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=ov)
    env.reset()
    with pytest.raises(hinflow.InputError, match="4 actuators"):
        env.step(np.zeros(3))
    with pytest.raises(hinflow.InputError, match="not finite"):
        env.step(np.array([0, np.nan, 0, 0]))
    with pytest.raises(hinflow.InputError, match="cfd.env.steps_per_action"):
        hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=dict(ov, **{"cfd.env.steps_per_action": 0}))
    with pytest.raises(hinflow.InputError, match="reward"):
        hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", overrides=dict(ov, **{"cfd.env.reward_x_end": 1000.0}))
    with pytest.raises(hinflow.InputError, match="K.mat"):
        hinflow.ChannelEnv(EXAMPLES / "cfd_controller.toml", controller="/no/such/K.mat", overrides=LOOP)

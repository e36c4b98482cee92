"""import hinflow against the CLI on the same inputs: os, freqresp, hinfnorm, synth, reduce,
simulate (bit-identical files), configuration as path / dict / keywords, and bad input raising
the CLI's message. The random models are seeded (seed printed)."""
import h5py
import numpy as np
import pytest

import hinflow
from conftest import EXAMPLES, cli_json, run_cli

SEED = 2027


def test_version():
    assert run_cli("--version").stdout.strip() == hinflow.__version__


@pytest.mark.parametrize("args,kw", [
    (["--re", "10000", "--alpha", "1"], dict(re=1e4, alpha=1.0)),
    (["--re", "10000", "--omega", "0.22"], dict(re=1e4, omega=0.22)),
    (["--re", "8000", "--alpha-r", "1"], dict(re=8000, alpha_r=1.0)),
])
def test_os_equals_the_cli(args, kw):
    j = cli_json("os", *args)
    r = hinflow.os(**kw)
    for key in ("alpha", "omega", "c"):
        assert r[key] == complex(*j[key]), key  # the same code: identical numbers
    if "growth_per_2pi" in j:
        assert r["growth_per_2pi"] == j["growth_per_2pi"]
    # Orszag's temporal eigenvalue (REFERENCES.md): c = 0.23752649 + 0.00373967i at alpha = 1
    if "alpha" in kw:
        assert abs(r["c"] - (0.23752649 + 0.00373967j)) < 1e-8


def test_os_neutral_and_bad_input():
    j = cli_json("os", "--re", "10000", "--neutral")
    assert hinflow.os(re=1e4, neutral=True)["neutral_frequencies"] == j["neutral_frequencies"]
    with pytest.raises(hinflow.InputError, match="exactly one"):
        hinflow.os(re=1e4)
    with pytest.raises(hinflow.InputError, match="stability.re"):
        hinflow.os(re=-5, alpha=1.0)


def test_freqresp_equals_the_cli_file_and_is_a_view(tmp):
    cli_out = tmp / "cli.h5"
    run_cli("freqresp", EXAMPLES / "paper.toml", "--omega", "0.2,0.22", "--out", cli_out)
    fr = hinflow.freqresp(EXAMPLES / "paper.toml", omega=[0.2, 0.22], out=tmp / "py.h5", progress=False)
    with h5py.File(cli_out, "r") as f:
        g = f["G_uz"][()]
        g = g["r"] + 1j * g["i"] if g.dtype.names else g
        assert np.array_equal(fr.omega, f["omega"][()])
        assert np.array_equal(fr.x, f["x"][()])
        assert np.array_equal(fr.G, g)
    with h5py.File(tmp / "py.h5", "r") as f:
        assert "configuration" in f.attrs and "git_revision" in f.attrs
    # no copy: the arrays look into the C++ result, and stay valid while they live
    assert not fr.G.flags.owndata and fr.G.base is not None
    G = fr.G
    del fr
    assert G.shape == (2, len(G[0])) and np.isfinite(G).all()


def test_configuration_as_path_dict_and_keywords():
    a = hinflow.config(EXAMPLES / "cfd_short.toml", cfd__t_end=5.0)
    b = hinflow.config(str(EXAMPLES / "cfd_short.toml"), overrides={"cfd.t_end": 5.0})
    assert a == b and "t_end = 5.0" in a
    c = hinflow.config({"cfd": {"re": 8000, "grid": {"nx": 96, "ny": 17}, "sensors": {"x": [1.0, 2.0]}}})
    d = hinflow.config({"cfd.re": 8000.0, "cfd.grid.nx": 96, "cfd.grid.ny": 17, "cfd.sensors.x": [1.0, 2.0]})
    assert c == d and "re = 8000.0" in c


def cli_error(*args):
    r = run_cli(*args, check=False)
    assert r.returncode == 2, (args, r.returncode, r.stderr)
    return r.stderr.strip().removeprefix("hinflow: error: ")


@pytest.mark.parametrize("override,key", [
    ("cfd.grid.nxx=10", "nxx"),          # unknown key
    ("cfd.dt=-1", "cfd.dt"),             # non-physical value
    ("cfd.grid.nx=97", "cfd.grid.nx"),   # cross-key check
    ('cfd.re="high"', "cfd.re"),         # wrong type
])
def test_bad_input_raises_the_cli_message(tmp, override, key):
    message = cli_error("simulate", EXAMPLES / "cfd_short.toml", "--out", tmp / "x", "--set", override)
    k, v = override.split("=", 1)
    value = {"10": 10, "-1": -1.0, "97": 97, '"high"': "high"}[v]
    with pytest.raises(hinflow.InputError) as e:
        hinflow.simulate(EXAMPLES / "cfd_short.toml", out=tmp / "y", overrides={k: value}, progress=False)
    assert key in str(e.value)
    assert str(e.value) == message


def test_missing_file_and_bad_models(tmp):
    with pytest.raises(hinflow.InputError, match="no_such.toml"):
        hinflow.config(tmp / "no_such.toml")
    with pytest.raises(hinflow.InputError, match="no_such.mat"):
        hinflow.hinfnorm(tmp / "no_such.mat")
    with pytest.raises(hinflow.InputError, match="inconsistent"):
        hinflow.as_statespace((np.eye(2), np.ones((3, 1)), np.ones((1, 2)), np.zeros((1, 1))))
    with pytest.raises(hinflow.InputError, match="nmeas"):
        hinflow.synth((np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))))


def random_stable(rng, n, p, m):
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 0.5) * np.eye(n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n)), rng.standard_normal((p, m))


def test_hinfnorm_reduce_and_files_equal_the_cli(tmp):
    print("seed", SEED)
    rng = np.random.default_rng(SEED)
    g = hinflow.StateSpace(*random_stable(rng, 8, 2, 3))
    hinflow.write_statespace(g, tmp / "G.mat")
    j = cli_json("hinfnorm", "--model", tmp / "G.mat")
    assert hinflow.hinfnorm(g) == {k: j[k] for k in ("hinf_norm", "linf_norm", "peak_frequency", "stable", "order")}
    j = cli_json("reduce", "--model", tmp / "G.mat", "--order", 4, "--method", "hankel", "--out", tmp / "Gr.mat")
    r = hinflow.reduce(tmp / "G.mat", 4, "hankel", progress=False)
    gr = hinflow.read_statespace(tmp / "Gr.mat")
    for a, b in zip(r["model"], gr):
        assert np.array_equal(a, b)
    assert r["error_bound"] == j["error_bound"]
    # the .mat written from Python reads back equal, and a model's matrices are read-only views
    back = hinflow.read_statespace(tmp / "G.mat")
    assert all(np.array_equal(a, b) for a, b in zip(g, back))
    assert not g.A.flags.writeable and not g.A.flags.owndata


def test_synth_equals_the_cli(tmp):
    # the MIT known-answer problem is in the C++ tests; here a random plant, 2 measurements, 1 control
    print("seed", SEED + 1)
    rng = np.random.default_rng(SEED + 1)
    n, nz, nw, ny, nu = 5, 2, 2, 2, 1
    a, _, _, _ = random_stable(rng, n, 1, 1)
    b = rng.standard_normal((n, nw + nu))
    c = rng.standard_normal((nz + ny, n))
    d = np.zeros((nz + ny, nw + nu))
    d[:nz, nw:] = np.eye(nz, nu)  # D12 full column rank
    d[nz:, :nw] = np.eye(ny, nw)  # D21 full row rank
    hinflow.write_statespace((a, b, c, d), tmp / "P.mat")
    j = cli_json("synth", "--plant", tmp / "P.mat", "--nmeas", ny, "--ncon", nu, "--out", tmp / "K.mat")
    s = hinflow.synth((a, b, c, d), nmeas=ny, ncon=nu)
    assert s.gamma == j["gamma"] and s.closed_loop_stable
    k = hinflow.read_statespace(tmp / "K.mat")
    assert all(np.array_equal(x, y) for x, y in zip(s.controller, k))
    # the closed loop closed in numpy has the norm synth reports
    assert hinflow.hinfnorm(s.closed_loop)["hinf_norm"] == pytest.approx(s.closed_loop_norm, rel=1e-7)


def test_simulate_is_bit_identical_to_the_cli(tmp):
    small = ["cfd.grid.nx=120", "cfd.grid.ny=25", "cfd.t_end=6.0", "cfd.output.wall_times=[6.0]",
             "cfd.output.field_times=[6.0]"]
    sets = [x for s in small for x in ("--set", s)]
    run_cli("simulate", EXAMPLES / "cfd_short.toml", "--out", tmp / "cli", *sets)
    ov = {"cfd.grid.nx": 120, "cfd.grid.ny": 25, "cfd.t_end": 6.0, "cfd.output.wall_times": [6.0],
          "cfd.output.field_times": [6.0]}
    summary = hinflow.simulate(EXAMPLES / "cfd_short.toml", out=tmp / "py", overrides=ov, progress=False)
    assert summary["status"] == "ok"
    with h5py.File(tmp / "cli" / "simulation.h5", "r") as a, h5py.File(tmp / "py" / "simulation.h5", "r") as b:
        for k in ("series/t", "series/sensor_shear", "wall/shear", "wall/v"):
            assert np.array_equal(a[k][()], b[k][()]), k
        assert a.attrs["configuration"] == b.attrs["configuration"]

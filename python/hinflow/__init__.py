"""hinflow — robust H-infinity feedback control of spatially developing 2-D channel flow.

The C++ stages of hinflow (Baramov, Tutty & Rogers, IEEE TCST 2004), for notebooks and learning
loops. Every function takes its configuration the way the CLI does, validated by the same schema:

    config     a TOML path, a dict ({"channel": {"re": 8000}} or {"channel.re": 8000}), or None
               (the defaults);
    overrides  a dict of dotted keys, applied like --set ({"cfd.t_end": 50});
    **keywords the same with "__" for the dots (cfd__t_end=50).

Bad input raises hinflow.InputError (a ValueError) with the CLI's message. Long calls show the
CLI's progress bar on stderr (progress=False: none), release the GIL, and stop at Ctrl-C with
KeyboardInterrupt. Matrices are numpy arrays; StateSpace.A/B/C/D are read-only views of the C++
data, so python-control takes a model as it is: control.ss(*K) or control.ss(K.A, K.B, K.C, K.D).

    os            Orr-Sommerfeld modes (temporal, spatial, neutral frequencies)
    freqresp      frequency responses G_uz(j omega, x - x0) of the channel
    design        the robust design: gamma, plant, controllers, report (design.json as a dict)
    cascade       N copies of the design's block along the channel, one coupled linear loop
    synth         gamma-optimal H-infinity controller of a generalised plant
    hinfnorm      H-infinity norm of a model
    reduce        model and controller reduction (the methods of `hinflow reduce`)
    simulate      the nonlinear solver with a controller in the loop (`hinflow simulate`)
    ChannelEnv    the nonlinear channel stepped from Python (reset/step/save/load)
    VectorEnv     n independent channels stepped together on the cores
"""
from __future__ import annotations

import json
import os as _os
from typing import Any, Mapping

from . import _hinflow as _core
from ._hinflow import (
    FrequencyResponse,
    InputError,
    OrrSommerfeld,
    OsMode,
    StateSpace,
    as_statespace,
)
from .env import Box, ChannelEnv, VectorEnv
from .policies import LinearPolicy, ProportionalPolicy, RandomPolicy, ZeroPolicy, evaluate

__version__ = _core.__version__

__all__ = [
    "Box", "ChannelEnv", "FrequencyResponse", "InputError", "LinearPolicy", "OrrSommerfeld", "OsMode",
    "ProportionalPolicy", "RandomPolicy", "StateSpace", "VectorEnv", "ZeroPolicy", "as_statespace", "cascade", "config",
    "design", "evaluate", "freqresp", "hinfnorm", "os", "read_statespace", "reduce", "simulate", "synth",
    "write_statespace",
]


def read_statespace(path) -> StateSpace:
    """A, B, C, D from a .mat (MATLAB/Octave) or .h5 file, as hinflow writes them."""
    return _core.read_statespace(_os.fspath(path))


def write_statespace(sys, path) -> None:
    """Writes A, B, C, D with provenance: .mat (MATLAB/Octave), or .h5 by the extension."""
    _core.write_statespace(_source(sys), _os.fspath(path))


def _overrides(overrides: Mapping[str, Any] | None, keywords: Mapping[str, Any]) -> dict:
    """Dotted overrides from a dict and from keywords (cfd__t_end=50 -> "cfd.t_end")."""
    out = dict(overrides or {})
    for k, v in keywords.items():
        out[k.replace("__", ".")] = v
    return out


def _config(config):
    """A path-like as its str (the C++ side takes str paths); anything else as it is."""
    return _os.fspath(config) if isinstance(config, _os.PathLike) else config


_source = _config  # models given as .mat/.h5 paths


def config(config=None, *, overrides=None, **keywords) -> str:
    """The validated, resolved configuration as TOML text (every default the stages read)."""
    return _core.resolved_config(_config(config), _overrides(overrides, keywords))


def os(re: float | None = None, *, alpha: complex | None = None, omega: complex | None = None,
       alpha_r: float | None = None, neutral: bool = False, n: int | None = None, omega_min: float = 0.05,
       omega_max: float = 0.6, config=None, overrides=None, **keywords) -> dict:
    """Orr-Sommerfeld modes of plane Poiseuille flow, as `hinflow os --json` (complex numbers as complex).

    Exactly one of alpha (temporal least stable mode), omega (spatial TS mode), alpha_r (the real
    omega whose TS mode has Re alpha = alpha_r) or neutral=True (the neutral frequencies).
    """
    given = sum(x is not None for x in (alpha, omega, alpha_r)) + bool(neutral)
    if given != 1:
        raise InputError("os: give exactly one of omega, alpha, alpha_r, neutral")
    ov = _overrides(overrides, keywords)
    if re is not None:
        ov["stability.re"] = float(re)
    if n is not None:
        ov["stability.n"] = int(n)
    solver = OrrSommerfeld(_config(config), ov)
    out: dict = {"re": solver.re, "n": solver.n}
    if alpha is not None:
        if complex(alpha) == 0:
            raise InputError("alpha: must be nonzero (c = omega/alpha)")
        m = solver.temporal_mode(complex(alpha))
        out.update(problem="temporal", alpha=m.alpha, omega=m.omega, c=m.c, growth_rate=m.omega.imag, mode=m)
    elif neutral:
        out.update(problem="neutral", omega_min=omega_min, omega_max=omega_max,
                   neutral_frequencies=solver.neutral_frequencies(omega_min, omega_max))
    else:
        m = solver.spatial_mode(complex(omega)) if omega is not None else solver.spatial_mode_for_alpha_r(alpha_r)
        out.update(problem="spatial", alpha=m.alpha, omega=m.omega, c=m.c, growth_per_2pi=m.growth_per_2pi,
                   wavelength=2 * 3.141592653589793 / m.alpha.real, mode=m)
    return out


def freqresp(config=None, *, omega=None, method: str | None = None, out=None, progress: bool = True,
             overrides=None, **keywords) -> FrequencyResponse:
    """Frequency responses G_uz(j omega, x - x0) of the channel ([channel], [freqresp] keys).

    Returns omega (K), x (P) and G (K x P complex) as numpy views of the C++ result; out: also
    write the HDF5 file `hinflow freqresp --out` writes.
    """
    ov = _overrides(overrides, keywords)
    if omega is not None:
        ov["freqresp.omega"] = [float(w) for w in (omega if hasattr(omega, "__len__") else [omega])]
    if method is not None:
        ov["freqresp.method"] = method
    return _core.freqresp(_config(config), ov, _os.fspath(out) if out else "", progress)


def design(config=None, *, out=None, progress: bool = True, overrides=None, **keywords):
    """The robust design of Sections II-B to III-B (`hinflow design`), in memory.

    The result has gamma, guaranteed, amplifies (the shear grows downstream of the last sensor
    somewhere in the growth band), succeeded (what `hinflow design` exits 0 for), status, plant and
    controller (physical units, as the .mat files), nmeas, ncon, reduced (a list of dicts: order, method, gamma, controller), warnings and
    report (design.json as a dict); out: also write the design folder (result.write(dir) later).
    """
    return _core.design(_config(config), _overrides(overrides, keywords), _os.fspath(out) if out else "", progress)


def cascade(config=None, *, controllers=None, out=None, progress: bool = True, overrides=None, **keywords):
    """The coupled linear loop of N control blocks along the channel (`hinflow cascade`).

    The blocks are cascade.shifts of the configuration; controllers: one model (a StateSpace,
    (A, B, C, D), a python-control model, e.g. design(...).controller) for every block, or one per
    block; None: the files of cascade.controllers. Returns cascade.json as a dict (per block and
    total reductions at x_end, the coupling) with the arrays omega, x, Z_uncontrolled,
    Z_controlled (omega x x, complex) and Z_controlled_prefix (blocks 1..n); out: also write
    cascade.h5 and cascade.json there.
    """
    ks = None if controllers is None else [controllers] if _is_model(controllers) else list(controllers)
    return _core.cascade(_config(config), _overrides(overrides, keywords), ks, _os.fspath(out) if out else "", progress)


def _is_model(obj) -> bool:
    """One model (not a list of models): a StateSpace, a python-control model, or (A, B, C, D) of arrays."""
    if isinstance(obj, StateSpace) or hasattr(obj, "A"):
        return True
    return isinstance(obj, tuple) and len(obj) == 4 and all(hasattr(m, "__len__") and not _is_model(m) for m in obj) \
        and not isinstance(obj[0], StateSpace)


def _loop_sizes(plant, nmeas, ncon):
    if isinstance(plant, (str, _os.PathLike)):
        path = _os.fspath(plant)
        nmeas = nmeas if nmeas is not None else _core.mat_scalar(path, "nmeas")
        ncon = ncon if ncon is not None else _core.mat_scalar(path, "ncon")
    if nmeas is None or ncon is None:
        raise InputError("nmeas and ncon are needed (or a plant .mat holding them, as hinflow design writes it)")
    return int(nmeas), int(ncon)


def synth(plant, nmeas: int | None = None, ncon: int | None = None, *, gamma_tol: float = 1e-4,
          gamma_max: float = 1e8):
    """Gamma-optimal H-infinity controller for a generalised plant (`hinflow synth`).

    plant: a StateSpace, (A, B, C, D), a python-control model or a .mat path (nmeas/ncon read
    from it when not given). Returns controller, closed_loop, gamma, gamma_lower, ...
    """
    nmeas, ncon = _loop_sizes(plant, nmeas, ncon)
    return _core.synth(_source(plant), nmeas, ncon, gamma_tol, gamma_max)


def hinfnorm(sys) -> dict:
    """{'hinf_norm', 'linf_norm', 'peak_frequency', 'stable', 'order'} (AB13DD), as `hinflow hinfnorm --json`."""
    return _core.hinfnorm(_source(sys))


def reduce(model, order: int, method: str = "hankel", *, plant=None, nmeas: int | None = None,
           ncon: int | None = None, gamma_p: float | None = None, levels=None, refine: int = 0,
           progress: bool = True) -> dict:
    """Model or controller reduction (`hinflow reduce`): the reduced model and its numbers.

    method: hankel or balanced (open loop), or, with the plant the controller sits in,
    performance, closed_loop or sb16ad; refine: rounds of the fixed-order descent.
    """
    kw = {}
    if plant is not None:
        nmeas, ncon = _loop_sizes(plant, nmeas, ncon)
        kw = dict(plant=_source(plant), nmeas=nmeas, ncon=ncon)
    if levels is not None:
        kw["levels"] = [float(x) for x in levels]
    return _core.reduce(_source(model), int(order), method, gamma_p=float(gamma_p or 0.0), refine=int(refine),
                        progress=progress, **kw)


def simulate(config=None, *, out, restart=None, progress: bool = True, overrides=None, **keywords) -> dict:
    """The nonlinear run `hinflow simulate CONFIG --out OUT` writes (same files, same numbers).

    Returns summary.json as a dict. A diverged flow is not an exception: status "diverged".
    """
    _core.simulate(_config(config), _overrides(overrides, keywords), _os.fspath(out),
                   _os.fspath(restart) if restart else "", progress)
    with open(_os.path.join(_os.fspath(out), "summary.json")) as f:
        return json.load(f)

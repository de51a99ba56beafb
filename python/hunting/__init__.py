"""hunting: nonlinear dynamics of railway wheelsets in Python.

The rolling wheelset of Knudsen, Feldberg & True, "Bifurcations and chaos in a model of a
rolling railway wheelset", Phil. Trans. R. Soc. Lond. A 338 (1992) 455-469 (4 states: lateral
displacement x1 [m], its rate x2 [m/s], yaw angle x3 [rad], its rate x4 [rad/s]), and a
Cooperrider-type two-axle bogie (``model="bogie"``, 14 states, a reconstruction), computed by
the Rust library of the ``hunting`` command line, with the same defaults. SI units throughout
(m, s, N, rad, m/s).

Every model function takes ``model=``, ``params=`` (a dict such as ``hunting.params()``
returns) and parameter overrides as keywords (``hunting.hopf(k2=1e5)``; ``lambda``, a Python
keyword, goes in ``params={"lambda": 0.06}``). Long calls release the GIL, show a tqdm bar
where tqdm is installed (``progress=False`` for none, or a callable ``progress(done,
total)``), and stop on Ctrl-C with ``KeyboardInterrupt``. Bad input raises ``ValueError``, a
failed computation ``RuntimeError``, with the library's message.

>>> import hunting
>>> hunting.hopf()            # doctest: +SKIP
HopfPoint(V = ... m/s (+- 1.0e-09), omega = ... rad/s, period = ... s)
"""

from __future__ import annotations

from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._progress import Progress, progress_for
from ._results import (Branch, Diagram, Eigen, HopfPoint, Lyapunov, LyapunovScan, Record,
                       ReturnMap, Section, Simulation, Sweep)

__version__ = _native.__version__
__all__ = [
    "params", "parameter_info", "state_names", "simulate", "eigen", "hopf", "sweep",
    "section", "return_map", "follow", "lyapunov", "symbolic", "critical", "vector_field",
    "Simulation", "Eigen", "HopfPoint", "Sweep", "Section", "ReturnMap", "Branch", "Diagram",
    "Lyapunov", "LyapunovScan", "Record",
]

State = Union[None, Sequence[float], Mapping[str, float], np.ndarray]


def _values(params: Optional[Mapping[str, float]], overrides: Mapping[str, float]) -> Dict[str, float]:
    values = {k: float(v) for k, v in (params or {}).items()}
    values.update({k: float(v) for k, v in overrides.items()})
    return values


def _state(model: str, x0: State) -> Optional[list]:
    """``x0`` as N numbers: a sequence in the order of the coordinates, or a dict of named
    coordinates (the others zero)."""
    if x0 is None:
        return None
    if isinstance(x0, Mapping):
        names = _native.state_names(model)[0]
        unknown = set(x0) - set(names)
        if unknown:
            raise ValueError(f"the {model} has no coordinate {sorted(unknown)}; "
                             f"its coordinates are {','.join(names)}")
        return [float(x0.get(n, 0.0)) for n in names]
    return [float(v) for v in np.asarray(x0, dtype=float).ravel()]


def params(model: str = "wheelset", *, set_name: Optional[str] = None,
           params: Optional[Mapping[str, float]] = None, **overrides: float) -> Dict[str, float]:
    """The parameters of a model as a dict ``{name: value}`` in SI units (the wheelset: table 1
    of the paper and the speed ``V`` = 12 m/s; the bogie: the built-in set ``set_name``,
    default ``"L"``), with ``params`` and ``overrides`` applied and every value checked.
    ``hunting.parameter_info(model)`` gives the units and meanings."""
    return dict(_native.params(model, _values(params, overrides), set_name))


def parameter_info(model: str = "wheelset") -> Dict[str, Tuple[str, str]]:
    """``{name: (unit, meaning)}`` of every parameter of the model."""
    return {n: (u, m) for n, u, m in _native.parameter_info(model)}


def state_names(model: str = "wheelset") -> Tuple[list, list]:
    """The names and SI units of the model's state coordinates."""
    names, units = _native.state_names(model)
    return list(names), list(units)


def simulate(speed: Optional[float] = None, duration: float = 20.0, *, transient: float = 0.0,
             x0: State = None, every: float = 0.01, locate_kinks: bool = True,
             method: str = "dop853", rtol: float = 1e-10, atol: float = 1e-12,
             max_steps: int = 50_000_000, model: str = "wheelset",
             set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
             **overrides: float) -> Simulation:
    """Integrates the model (``hunting simulate``) and samples the dense output.

    Args:
        speed: V [m/s] (default: the parameters' V, 12 m/s for the wheelset).
        duration: recorded time [s]; transient: time integrated first, not recorded [s].
        x0: start state (N numbers, or named coordinates ``{"x1": 0.005}``); default 0.001 m
            in the first coordinate.
        every: sampling interval [s]; locate_kinks: event-locate the flange kinks.
        method: ``verner65``, ``dop853``, ``stiff`` or ``auto``; rtol, atol: tolerances
            (atol in the state's units); max_steps: step attempts allowed.
    Returns:
        A :class:`Simulation` (``t`` [s], ``x``, the flange ``contacts``).
    """
    d = _native.simulate((model, _values(params, overrides), set_name), speed, duration,
                         transient, _state(model, x0), every, locate_kinks, method, rtol,
                         atol, max_steps)
    return Simulation._of(d, *state_names(model))


def eigen(speed: Optional[float] = None, *, model: str = "wheelset",
          set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
          **overrides: float) -> Eigen:
    """Eigenvalues [1/s] of the Jacobian at the trivial solution x = 0 (``hunting eigen``) at
    the speed ``speed`` [m/s] (default: the parameters' V)."""
    d = _native.eigen((model, _values(params, overrides), set_name), speed)
    return Eigen(d["re"] + 1j * d["im"], d["backward_error"], d["asymptotically_stable"],
                 d["speed"], d["jacobian"])


def hopf(from_speed: float = 1.0, to: Optional[float] = None, *, tol: float = 1e-9,
         model: str = "wheelset", set_name: Optional[str] = None,
         params: Optional[Mapping[str, float]] = None, **overrides: float) -> HopfPoint:
    """The speed where the trivial solution loses stability (``hunting hopf``): bisection on
    the spectral abscissa in ``[from_speed, to]`` [m/s] (``to`` defaults to 50 m/s for the
    wheelset, 100 m/s for the bogie) to ``tol`` [m/s]."""
    return HopfPoint._of(_native.hopf((model, _values(params, overrides), set_name),
                                      from_speed, to, tol))


def _grid(speeds: Union[Tuple[float, float], Sequence[float], np.ndarray],
          points: Optional[int]) -> Tuple[float, float, int]:
    """``(start, end, points)`` of an evenly spaced grid given as a range and a count, or as
    the array of speeds itself."""
    s = np.asarray(speeds, dtype=float).ravel()
    if points is not None:
        if len(s) != 2:
            raise ValueError("with points=, speeds must be a range (start, end) in m/s")
        return float(s[0]), float(s[1]), int(points)
    if len(s) < 2:
        raise ValueError("speeds needs at least two values, or a range (start, end) and points=")
    if not np.allclose(s, np.linspace(s[0], s[-1], len(s)), rtol=0, atol=1e-12 * abs(s).max()):
        raise ValueError("speeds must be evenly spaced (np.linspace); or give (start, end) and points=")
    return float(s[0]), float(s[-1]), len(s)


def sweep(speeds: Union[Tuple[float, float], Sequence[float], np.ndarray],
          points: Optional[int] = None, *, transient: float = 1000.0, record: int = 300,
          minima: bool = False, direction: str = "up", mode: str = "follow", x0: State = None,
          chunk_len: int = 50, warmup: Optional[float] = None, method: str = "dop853",
          rtol: float = 1e-8, atol: float = 1e-12, max_steps: int = 50_000_000,
          class_tol: float = 1e-6, threads: int = 0, journal: Optional[str] = None,
          restart: bool = False, fsync: bool = True, progress: Progress = None,
          model: str = "wheelset", set_name: Optional[str] = None,
          params: Optional[Mapping[str, float]] = None, **overrides: float) -> Sweep:
    """Brute-force amplitude diagram (``hunting sweep``; the paper's figures 3, 4, 7-9, 13).

    At each speed [m/s] of an evenly spaced grid (``speeds=(start, end), points=n`` or an
    array from ``np.linspace``), the maxima of x1 on the section x2 = 0 after ``transient``
    [s], ``record`` of them, with the flange contacts and the attractor's class; in parallel on
    ``threads`` threads (0: all cores). ``mode="follow"``: each speed starts from the previous
    one's attractor (in chunks of ``chunk_len`` speeds, each warmed up for ``warmup`` [s],
    default 2 x transient); ``"fresh"``: every speed from ``x0``. ``direction``: ``up``,
    ``down`` or ``both``. Integration: DOP853 at rtol 1e-8 (the CLI's defaults).

    ``journal=PATH``: finished speeds are journalled; after Ctrl-C the same call resumes
    (``restart=True`` discards the journal). Returns a :class:`Sweep`.
    """
    start, end, n = _grid(speeds, points)
    with progress_for(progress, "speed", "sweep") as cb:
        d = _native.sweep(start, end, n, (model, _values(params, overrides), set_name),
                          transient, record, minima, direction, mode, _state(model, x0),
                          chunk_len, warmup, method, rtol, atol, max_steps, class_tol, threads,
                          journal, restart, fsync, cb)
    names, _ = state_names(model)
    return Sweep._of(d, names, 1 if model == "wheelset" else 7)


def section(speed: float, points: int = 2000, *, transient: float = 1000.0, x0: State = None,
            method: str = "dop853", rtol: float = 1e-11, atol: float = 1e-12,
            max_steps: int = 200_000_000, model: str = "wheelset",
            set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
            **overrides: float) -> Section:
    """The Poincare section x2 = 0 of the attractor at ``speed`` [m/s] (``hunting section``;
    figures 11, 12): ``points`` maxima (and the minima between) after ``transient`` [s]."""
    d = _native.section(speed, (model, _values(params, overrides), set_name), points, transient,
                        _state(model, x0), method, rtol, atol, max_steps)
    names, _ = state_names(model)
    return Section._of(d, names, 1 if model == "wheelset" else 7)


def return_map(speed: float, points: int = 2000, *, transient: float = 1000.0,
               x0: State = None, method: str = "dop853", rtol: float = 1e-11,
               atol: float = 1e-12, max_steps: int = 200_000_000, model: str = "wheelset",
               set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
               **overrides: float) -> ReturnMap:
    """The first return map of x1 at ``speed`` [m/s] (``hunting return-map``; figure 14):
    ``points`` pairs (x1 at maximum n, at maximum n + 1) [m] after ``transient`` [s], with the
    flange contacts between them and the interval I1..I5."""
    d = _native.return_map(speed, (model, _values(params, overrides), set_name), points,
                           transient, _state(model, x0), method, rtol, atol, max_steps)
    return ReturnMap._of(d)


def follow(speed: Optional[float] = None, to: float = 50.0, *, auto: bool = False,
           max_step: float = 0.25, tol: float = 1e-10, method: str = "dop853",
           rtol: float = 1e-12,
           locate_tol: float = 1e-7, segments: int = 1, depth: int = 2,
           seeds: Optional[Sequence[float]] = None, transient: float = 300.0,
           gap_spacing: float = 0.02, gap_samples: int = 32, search_rtol: float = 1e-8,
           threads: int = 0, x0: State = None, hopf_amplitude: float = 1e-4,
           max_branches: int = 40, model: str = "wheelset", set_name: Optional[str] = None,
           params: Optional[Mapping[str, float]] = None, **overrides: float) -> Diagram:
    """Path following of periodic orbits in the speed from the Hopf point (``hunting follow``,
    the paper's program PATH): the branch with Floquet multipliers, stability and the special
    points (folds, pitchforks, period doublings, grazing), between ``speed`` (default 0.5 m/s
    below the Hopf point) and ``to`` [m/s], at most ``max_step`` [m/s] apart. ``auto=True``:
    the whole diagram (switching up to ``depth``, seeds from attractors at ``seeds`` [m/s],
    default 10.5, 11.5, ..., 49.5, and the gaps searched every ``gap_spacing`` [m/s]).
    ``method``, ``rtol``: the shooting's integration (the CLI's defaults: DOP853 at 1e-12).
    Returns a :class:`Diagram`."""
    d = _native.follow((model, _values(params, overrides), set_name), speed, to, max_step, tol,
                       rtol, locate_tol, segments, auto, depth,
                       None if seeds is None else [float(v) for v in seeds], transient,
                       gap_spacing, gap_samples, search_rtol, threads, _state(model, x0),
                       hopf_amplitude, max_branches, method)
    return Diagram._of(d)


def lyapunov(speed: Union[float, Tuple[float, float]], points: Optional[int] = None, *,
             transient: float = 1000.0, align: float = 100.0, duration: float = 2000.0,
             segments: int = 10, interval: float = 1.0, x0: State = None,
             method: str = "dop853", rtol: float = 1e-9, atol: float = 1e-12,
             max_steps: int = 50_000_000, threads: int = 0, progress: Progress = None,
             model: str = "wheelset", set_name: Optional[str] = None,
             params: Optional[Mapping[str, float]] = None,
             **overrides: float) -> Union[Lyapunov, LyapunovScan]:
    """The Lyapunov spectrum [1/s] (``hunting lyapunov``): QR re-orthonormalisation of the
    variational equations (Benettin et al. 1980) after ``transient`` [s] and ``align`` [s],
    averaged over ``duration`` [s] in ``segments`` segments (the standard errors), at least
    every ``interval`` [s]. ``speed`` [m/s] gives a :class:`Lyapunov`; a range
    ``(start, end)`` with ``points`` a :class:`LyapunovScan` computed in parallel."""
    choice = (model, _values(params, overrides), set_name)
    settings = dict(transient=transient, align=align, duration=duration, segments=segments,
                    interval=interval, method=method, rtol=rtol, atol=atol, max_steps=max_steps)
    state = _state(model, x0)
    if points is None:
        d = _native.lyapunov(float(speed), choice, settings, state)
        return Lyapunov._of(float(speed), d)
    start, end = (float(v) for v in speed)  # type: ignore[union-attr]
    with progress_for(progress, "speed", "lyapunov") as cb:
        d = _native.lyapunov_scan(start, end, int(points), choice, settings, state, threads, cb)
    return LyapunovScan(d["speed"], d["exponents"], d["stderr"], d["message"])


def symbolic(matrix: Union[None, str, Sequence[Sequence[int]], np.ndarray] = None,
             up_to: int = 20) -> Record:
    """Symbolic dynamics of a 0/1 transition matrix (``hunting symbolic``; default: the
    paper's matrix A): irreducibility, period, the characteristic polynomial, the spectral
    radius and the topological entropy, and ``rows``: k, tr(A^k), the prime periodic orbits of
    length k, for k = 1..up_to (table 2). ``matrix``: rows as ``"00001,00011,..."`` or a
    nested sequence / array of 0 and 1."""
    if matrix is not None and not isinstance(matrix, str):
        m = np.asarray(matrix)
        if m.ndim != 2:
            raise ValueError("matrix must be two-dimensional")
        matrix = ",".join("".join(str(int(v)) for v in row) for row in m)
    return Record(_native.symbolic(matrix, up_to))


def critical(from_speed: float = 1.0, to: float = 200.0, *, floor: Optional[float] = None,
             ceiling: Optional[float] = None, max_step: float = 0.25, rtol: float = 1e-11,
             convergence: bool = True, threads: int = 0, model: str = "wheelset",
             set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
             **overrides: float) -> Record:
    """The critical speeds of a parameter set (``hunting critical``, without the attractor
    searches and the ramp): ``hopf`` (V_L [m/s]), ``criticality``, ``nonlinear`` (V_NL [m/s],
    the lowest speed of a stable hunting orbit, with ``error``, ``bound`` and ``method``),
    ``bistable`` (``[V_NL, V_L]`` where both the trivial solution and hunting are stable),
    the ``branch`` from the Hopf point and its ``special`` points, and the ``convergence``
    study at tolerances / 10 (``convergence=False`` skips it)."""
    return Record(_native.critical((model, _values(params, overrides), set_name), from_speed,
                                   to, floor, ceiling, max_step, rtol, convergence, threads))


def vector_field(speed: Optional[float] = None, *, model: str = "wheelset",
                 set_name: Optional[str] = None, params: Optional[Mapping[str, float]] = None,
                 **overrides: float) -> "_native.Model":
    """The model's vector field for Python's own integrators: ``f.rhs(t, x)`` (dx/dt, SI
    units) and ``f.jacobian(t, x)``, e.g. ``scipy.integrate.solve_ivp(f.rhs, (0, 10),
    x0)``. The flange kinks are not located there: that is the library integrators' job."""
    return _native.Model(model, _values(params, overrides), set_name, speed)

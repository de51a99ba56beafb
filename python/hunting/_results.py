"""Result objects: dataclasses of numpy arrays (SI units), each with ``.to_pandas()`` where a
table fits. pandas is imported only by ``to_pandas``."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

import numpy as np


def _frame(columns: Dict[str, Any]):
    import pandas as pd

    return pd.DataFrame(columns)


class Record(dict):
    """A dict whose keys are also attributes (``r.entropy`` is ``r["entropy"]``); nested
    dicts are records too."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        for k, v in self.items():
            self[k] = _wrap(v)

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _wrap(v: Any) -> Any:
    if isinstance(v, dict) and not isinstance(v, Record):
        return Record(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


def _complex(values: Sequence[Dict[str, float]]) -> np.ndarray:
    return np.array([complex(e["re"], e["im"]) for e in values], dtype=complex)


@dataclass(repr=False)
class Simulation:
    """A time series (``hunting.simulate``).

    Attributes:
        t: sample times [s], shape ``(n,)``, from 0 every ``every`` seconds.
        x: states, shape ``(n, N)``; columns ``state_names`` in ``state_units`` (the wheelset:
            x1 [m], x2 [m/s], x3 [rad], x4 [rad/s]).
        contacts: flange contacts, a structured array with fields ``t`` [s], ``x1`` [m] (the
            first coordinate at the contact) and ``rail`` (``'R'``: x1 = +delta entered,
            ``'L'``: x1 = -delta).
        crossings: every located crossing of a switching surface: ``t`` [s], ``surface``,
            ``rising``, ``x``.
        speed: the speed V [m/s]; method, stats (integration counters), final_state,
            wall_time_s [s] (the integration alone).
    """

    t: np.ndarray
    x: np.ndarray
    state_names: List[str]
    state_units: List[str]
    contacts: np.ndarray
    crossings: Dict[str, np.ndarray]
    speed: float
    method: str
    stats: Record
    final_state: np.ndarray
    wall_time_s: float

    @classmethod
    def _of(cls, d: Dict[str, Any], names: List[str], units: List[str]) -> "Simulation":
        c = d["contacts"]
        contacts = np.zeros(len(c["t"]), dtype=[("t", "f8"), ("x1", "f8"), ("rail", "U1")])
        contacts["t"] = c["t"]
        contacts["x1"] = c["x"][:, 0] if len(c["t"]) else []
        contacts["rail"] = list(c["rail"])
        return cls(d["t"], d["x"], names, units, contacts, d["crossings"], d["speed"],
                   d["method"], Record(d["stats"]), d["final_state"], d["wall_time_s"])

    def to_pandas(self):
        """The series as a DataFrame: ``t`` and one column per state (the CLI's CSV)."""
        cols = {"t": self.t}
        cols.update({n: self.x[:, i] for i, n in enumerate(self.state_names)})
        return _frame(cols)

    def __repr__(self) -> str:
        return (f"Simulation(V={self.speed} m/s, {len(self.t)} samples to t={self.t[-1]:g} s, "
                f"{len(self.contacts)} flange contacts, method={self.method})")


@dataclass(repr=False)
class Eigen:
    """Eigenvalues of the Jacobian at the trivial solution x = 0 (``hunting.eigen``).

    Attributes:
        eigenvalues: complex array [1/s], by decreasing real part.
        backward_error: the eigenvalues are exact for J + E with |E| about this [1/s].
        asymptotically_stable: True/False, or None when max Re is within the backward error.
        speed: V [m/s]; jacobian: the matrix J(0).
    """

    eigenvalues: np.ndarray
    backward_error: float
    asymptotically_stable: Optional[bool]
    speed: float
    jacobian: np.ndarray

    def to_pandas(self):
        """``re`` [1/s] and ``im`` [rad/s] of every eigenvalue."""
        return _frame({"re": self.eigenvalues.real, "im": self.eigenvalues.imag})

    def __repr__(self) -> str:
        s = {True: "stable", False: "unstable", None: "undecided"}[self.asymptotically_stable]
        return f"Eigen(V={self.speed} m/s, max Re = {self.eigenvalues.real.max():.6e} 1/s, {s})"


@dataclass(repr=False)
class HopfPoint:
    """Where the trivial solution loses stability (``hunting.hopf``).

    Attributes:
        speed: the Hopf speed V [m/s]; bracket: its error bound [m/s].
        omega: the critical pair's imaginary part [rad/s]; period: 2 pi / omega [s].
        transversality: d(Re lambda)/dV there [1/m].
        eigenvalues: complex array [1/s] at the crossing.
    """

    speed: float
    bracket: float
    omega: float
    period: float
    transversality: float
    eigenvalues: np.ndarray
    parameter: str = "V"

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "HopfPoint":
        return cls(d["value"], d["bracket"], d["omega"], d["period"], d["transversality"],
                   _complex(d["eigenvalues"]), d["parameter"])

    def __repr__(self) -> str:
        return (f"HopfPoint(V = {self.speed:.9f} m/s (+- {self.bracket:.1e}), "
                f"omega = {self.omega:.9f} rad/s, period = {self.period:.9f} s)")


def _returns_frame(r: Dict[str, Any], names: List[str], section: int, sweep: bool):
    cols: Dict[str, Any] = {}
    if sweep:
        cols["speed"] = r["speed"]
    for i, n in enumerate(names):
        if i != section:
            cols[n] = r["x"][:, i]
    cols["t"] = r["t"]
    if sweep:
        cols["direction"] = r["direction"]
    cols["return_index" if sweep else "n"] = r["index"]
    cols["extremum"] = r["extremum"]
    cols["contacts"] = r["contacts"]
    return _frame(cols)


@dataclass(repr=False)
class Sweep:
    """A brute-force amplitude diagram (``hunting.sweep``).

    Attributes:
        speed, x, t, direction, index, extremum, contacts: one entry per recorded return
            (the CLI's returns CSV): the speed [m/s], the state at the return (shape
            ``(n, N)``), its time [s], the pass (``up``/``down``), its number, ``max`` or
            ``min``, and the flange-contact word since the previous return.
        classes: one Record per speed: ``speed``, ``direction``, ``attractor`` (the
            classification: ``class``, ``period`` [s], ``symmetric``, ...) and ``message``.
        computed, resumed: speeds computed now and read back from the journal.
    """

    speed: np.ndarray
    x: np.ndarray
    t: np.ndarray
    direction: List[str]
    index: np.ndarray
    extremum: List[str]
    contacts: List[str]
    classes: List[Record]
    state_names: List[str]
    section_index: int
    computed: int
    resumed: int

    @classmethod
    def _of(cls, d: Dict[str, Any], names: List[str], section: int) -> "Sweep":
        r = d["returns"]
        return cls(r["speed"], r["x"], r["t"], r["direction"], r["index"], r["extremum"],
                   r["contacts"], [Record(c) for c in d["classes"]], names, section,
                   d["computed"], d["resumed"])

    @property
    def amplitude(self) -> np.ndarray:
        """The first coordinate at each return (the wheelset: x1 [m]): figure 4's ordinate."""
        return self.x[:, 0]

    def to_pandas(self):
        """The returns as the CLI's CSV: ``speed``, the state without the section
        coordinate, ``t``, ``direction``, ``return``, ``extremum``, ``contacts``."""
        r = {"speed": self.speed, "x": self.x, "t": self.t, "direction": self.direction,
             "index": self.index, "extremum": self.extremum, "contacts": self.contacts}
        return _returns_frame(r, self.state_names, self.section_index, True)

    def classes_frame(self):
        """One row per speed: speed, direction, class, period [s], symmetric, message."""
        def get(c: Record, k: str) -> Any:
            return (c.attractor or {}).get(k)
        return _frame({
            "speed": [c.speed for c in self.classes],
            "direction": [c.direction for c in self.classes],
            "class": [get(c, "class") or ("failed" if c.attractor is None else None)
                      for c in self.classes],
            "period": [get(c, "period") for c in self.classes],
            "symmetric": [get(c, "symmetric") for c in self.classes],
            "message": [c.message for c in self.classes],
        })

    def __repr__(self) -> str:
        return (f"Sweep({len(self.classes)} speeds from {self.classes[0].speed} to "
                f"{self.classes[-1].speed} m/s, {len(self.t)} returns)")


@dataclass(repr=False)
class Section:
    """A Poincare section at one speed (``hunting.section``): the returns to the section
    (the wheelset: x2 = 0), ``max`` (x1 at a maximum: the upper part) and ``min``.

    Attributes:
        x: states at the returns (shape ``(n, N)``); t [s]; index; extremum; contacts.
        attractor: its classification; speed [m/s]; stop; stats; wall_time_s [s].
    """

    x: np.ndarray
    t: np.ndarray
    index: np.ndarray
    extremum: np.ndarray
    contacts: List[str]
    attractor: Record
    speed: float
    stop: Record
    stats: Record
    wall_time_s: float
    state_names: List[str]
    section_index: int

    @classmethod
    def _of(cls, d: Dict[str, Any], names: List[str], section: int) -> "Section":
        r = d["returns"]
        return cls(r["x"], r["t"], r["index"], np.array(r["extremum"]), r["contacts"],
                   Record(d["attractor"]), d["speed"], Record(d["stop"]), Record(d["stats"]),
                   d["wall_time_s"], names, section)

    def part(self, extremum: str) -> np.ndarray:
        """The states at the returns of one kind, ``"max"`` or ``"min"``."""
        return self.x[self.extremum == extremum]

    def to_pandas(self):
        """The CLI's section CSV: the state without the section coordinate, ``t``, ``n``,
        ``extremum`` (the CLI's ``direction``), ``contacts``."""
        r = {"x": self.x, "t": self.t, "index": self.index, "extremum": list(self.extremum),
             "contacts": self.contacts}
        return _returns_frame(r, self.state_names, self.section_index, False)

    def __repr__(self) -> str:
        return (f"Section(V={self.speed} m/s, {int((self.extremum == 'max').sum())} maxima, "
                f"{int((self.extremum == 'min').sum())} minima, {self.attractor.get('class')})")


@dataclass(repr=False)
class ReturnMap:
    """The first return map of x1 over consecutive maxima (``hunting.return_map``, figure 14).

    Attributes:
        x_n, x_next: x1 [m] at maximum n and n + 1; t_n [s]; n; contacts (the flange contacts
            between the two); interval (``"I1"``..``"I5"`` of figure 14, or None).
        transitions: the 5 x 5 matrix of observed transitions between the intervals.
    """

    x_n: np.ndarray
    x_next: np.ndarray
    t_n: np.ndarray
    n: np.ndarray
    contacts: List[str]
    interval: List[Optional[str]]
    transitions: np.ndarray
    attractor: Record
    speed: float
    wall_time_s: float

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "ReturnMap":
        return cls(d["x_n"], d["x_next"], d["t_n"], d["n"], d["contacts"], d["interval"],
                   np.array(d["transitions"], dtype=np.int64), Record(d["attractor"]),
                   d["speed"], d["wall_time_s"])

    def to_pandas(self):
        """The CLI's CSV: ``x1_n, x1_next, contacts, interval, n, t_n``."""
        return _frame({"x1_n": self.x_n, "x1_next": self.x_next, "contacts": self.contacts,
                       "interval": self.interval, "n": self.n, "t_n": self.t_n})

    def __repr__(self) -> str:
        return f"ReturnMap(V={self.speed} m/s, {len(self.x_n)} pairs)"


@dataclass(repr=False)
class Branch:
    """One branch of periodic orbits (``hunting.follow``).

    Attributes:
        speed [m/s], period [s], max and min of x1 [m], stable, unstable_dimension: one entry
        per point; multipliers: the Floquet multipliers of each point (complex arrays).
        id, symmetric, origin, parent, stop: what the branch is and why it ended.
    """

    id: int
    symmetric: bool
    origin: str
    parent: Optional[int]
    stop: str
    speed: np.ndarray
    period: np.ndarray
    max: np.ndarray
    min: np.ndarray
    stable: np.ndarray
    unstable_dimension: np.ndarray
    multipliers: List[np.ndarray] = field(default_factory=list)

    @classmethod
    def _of(cls, b: Dict[str, Any]) -> "Branch":
        pts = b["points"]
        col = lambda k, t=float: np.array([p[k] for p in pts], dtype=t)  # noqa: E731
        return cls(b["id"], b["symmetric"], b["origin"], b.get("parent"), b["stop"],
                   col("speed"), col("period"), col("max"), col("min"), col("stable", bool),
                   col("unstable_dimension", np.int64),
                   [_complex(p["multipliers"]) for p in pts])

    def __repr__(self) -> str:
        lo, hi = (self.speed.min(), self.speed.max()) if len(self.speed) else (np.nan, np.nan)
        kind = "symmetric" if self.symmetric else "asymmetric"
        return f"Branch({self.id}, {kind}, {len(self.speed)} points, V {lo:.4f}..{hi:.4f} m/s)"


@dataclass(repr=False)
class Diagram:
    """A bifurcation diagram of periodic orbits (``hunting.follow``).

    Attributes:
        hopf: the Hopf point the first branch starts at; branches: the Branch list;
        special: the located special points (Records: ``kind``, ``speed`` [m/s], ``bracket``,
        ``period`` [s], ``max``/``min`` [m], ``multiplier``, ``branch``, ``detail``);
        errors: branches that could not be computed; seeds: notes of the seeding.
    """

    hopf: Optional[HopfPoint]
    branches: List[Branch]
    special: List[Record]
    errors: List[str]
    seeds: List[str]

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Diagram":
        return cls(HopfPoint._of(d["hopf"]) if d.get("hopf") else None,
                   [Branch._of(b) for b in d["branches"]],
                   [Record(s) for s in d["special"]], d["errors"], d.get("seeds", []))

    def to_pandas(self):
        """Every point of every branch: branch, speed, period, max, min, stable."""
        rows: Dict[str, list] = {k: [] for k in
                                 ("branch", "speed", "period", "max", "min", "stable")}
        for b in self.branches:
            n = len(b.speed)
            rows["branch"].extend([b.id] * n)
            for k in ("speed", "period", "max", "min", "stable"):
                rows[k].extend(getattr(b, k).tolist())
        return _frame(rows)

    def special_frame(self):
        """The special points: kind, speed [m/s], bracket, period [s], max [m], branch."""
        keys = ("kind", "speed", "bracket", "period", "max", "min", "branch", "detail")
        return _frame({k: [s.get(k) for s in self.special] for k in keys})

    def __repr__(self) -> str:
        return f"Diagram({len(self.branches)} branches, {len(self.special)} special points)"


@dataclass(repr=False)
class Lyapunov:
    """The Lyapunov spectrum at one speed (``hunting.lyapunov``).

    Attributes:
        exponents [1/s] in decreasing order with their stderr over the segments; segments
        (shape ``(K, N)``); mean_divergence (the time average of tr J [1/s]) with its stderr;
        sum, sum_mismatch; kaplan_yorke_dimension; averaging_time [s]; start/final state.
    """

    speed: float
    exponents: np.ndarray
    stderr: np.ndarray
    segments: np.ndarray
    mean_divergence: float
    divergence_stderr: float
    sum: float
    sum_mismatch: float
    kaplan_yorke_dimension: float
    averaging_time: float
    reorthonormalisations: int
    start_state: np.ndarray
    final_state: np.ndarray
    stats: Record

    @classmethod
    def _of(cls, speed: float, d: Dict[str, Any]) -> "Lyapunov":
        keys = ("exponents", "stderr", "segments", "mean_divergence", "divergence_stderr",
                "sum", "sum_mismatch", "kaplan_yorke_dimension", "averaging_time",
                "reorthonormalisations", "start_state", "final_state")
        return cls(speed, *(d[k] for k in keys), Record(d["stats"]))

    def to_pandas(self):
        """One row per exponent: exponent [1/s] and its standard error."""
        return _frame({"exponent": self.exponents, "stderr": self.stderr})

    def __repr__(self) -> str:
        e = ", ".join(f"{v:+.4f} +- {s:.1e}" for v, s in zip(self.exponents, self.stderr))
        return f"Lyapunov(V={self.speed} m/s: [{e}] 1/s)"


@dataclass(repr=False)
class LyapunovScan:
    """Lyapunov spectra over a speed range (``hunting.lyapunov`` with ``points``).

    Attributes:
        speed [m/s] (shape ``(P,)``); exponents and stderr [1/s] (shape ``(P, N)``, NaN where
        the computation failed); message: None, or why it failed at that speed.
    """

    speed: np.ndarray
    exponents: np.ndarray
    stderr: np.ndarray
    message: List[Optional[str]]

    def to_pandas(self):
        """speed, then ``l1..lN`` and ``err1..errN``."""
        cols: Dict[str, Any] = {"speed": self.speed}
        for i in range(self.exponents.shape[1]):
            cols[f"l{i + 1}"] = self.exponents[:, i]
        for i in range(self.exponents.shape[1]):
            cols[f"err{i + 1}"] = self.stderr[:, i]
        cols["message"] = self.message
        return _frame(cols)

    def __repr__(self) -> str:
        return f"LyapunovScan({len(self.speed)} speeds)"

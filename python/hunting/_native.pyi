"""Type stubs of the native module ``hunting._native`` (crates/python). Use the ``hunting``
package's functions: they take the same arguments with keywords, SI units and the command
line's defaults, and wrap these dicts in result objects."""

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

__version__: str

Values = Dict[str, float]
ProgressFn = Optional[Callable[[int, int], object]]

def params(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None) -> List[Tuple[str, float]]:
    """The model's parameters after the overrides, validated: ``[(name, value)]``, SI units."""
def parameter_info(model: str = "wheelset") -> List[Tuple[str, str, str]]:
    """``(name, unit, meaning)`` of every parameter."""
def state_names(model: str = "wheelset") -> Tuple[List[str], List[str]]:
    """Names and units of the state coordinates."""
def noop() -> None:
    """Does nothing (measures the cost of a call)."""
def eigen(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, speed: Optional[float] = None) -> Dict[str, Any]:
    """``re`` [1/s], ``im`` [rad/s], ``backward_error``, ``asymptotically_stable``, ``jacobian``, ``speed`` [m/s]."""
def hopf(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, from_speed: float = 1.0, to: Optional[float] = None, tol: float = 1e-9) -> Dict[str, Any]:
    """The Hopf point: ``value`` [m/s], ``bracket``, ``omega`` [rad/s], ``period`` [s], ``transversality``, ``eigenvalues``."""
def simulate(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, speed: Optional[float] = None, duration: float = 20.0, transient: float = 0.0, x0: Optional[Sequence[float]] = None, every: float = 0.01, locate_kinks: bool = True, method: str = "dop853", rtol: float = 1e-10, atol: float = 1e-12, max_steps: int = 50000000) -> Dict[str, Any]:
    """``t`` [s], ``x`` (n, N), ``crossings``, ``contacts``, ``stats``, ``final_state``, ``wall_time_s``."""
def sweep(start: float, end: float, points: int, model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, transient: float = 1000.0, record: int = 300, minima: bool = False, direction: str = "up", mode: str = "follow", x0: Optional[Sequence[float]] = None, chunk_len: int = 50, warmup: Optional[float] = None, method: str = "dop853", rtol: float = 1e-8, atol: float = 1e-12, max_steps: int = 50000000, class_tol: float = 1e-6, threads: int = 0, journal: Optional[str] = None, restart: bool = False, fsync: bool = True, progress: ProgressFn = None) -> Dict[str, Any]:
    """``returns`` (columns of the recorded returns), ``classes`` (one dict per speed), ``computed``, ``resumed``."""
def section(speed: float, model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, points: int = 2000, transient: float = 1000.0, x0: Optional[Sequence[float]] = None, method: str = "dop853", rtol: float = 1e-11, atol: float = 1e-12, max_steps: int = 200000000) -> Dict[str, Any]:
    """``returns``, ``attractor``, ``stop``, ``stats``, ``maxima``, ``minima``, ``wall_time_s``."""
def return_map(speed: float, model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, points: int = 2000, transient: float = 1000.0, x0: Optional[Sequence[float]] = None, method: str = "dop853", rtol: float = 1e-11, atol: float = 1e-12, max_steps: int = 200000000) -> Dict[str, Any]:
    """``x_n``, ``x_next`` [m], ``t_n`` [s], ``n``, ``contacts``, ``interval``, ``transitions`` (5 x 5)."""
def lyapunov(speed: float, model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, transient: float = 1000.0, align: float = 100.0, duration: float = 2000.0, segments: int = 10, interval: float = 1.0, x0: Optional[Sequence[float]] = None, method: str = "dop853", rtol: float = 1e-9, atol: float = 1e-12, max_steps: int = 50000000) -> Dict[str, Any]:
    """The spectrum: ``exponents``, ``stderr`` [1/s], ``segments``, ``mean_divergence``, ..."""
def lyapunov_scan(start: float, end: float, points: int, model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, transient: float = 1000.0, align: float = 100.0, duration: float = 2000.0, segments: int = 10, interval: float = 1.0, x0: Optional[Sequence[float]] = None, method: str = "dop853", rtol: float = 1e-9, atol: float = 1e-12, max_steps: int = 50000000, threads: int = 0, progress: ProgressFn = None) -> Dict[str, Any]:
    """``speed`` [m/s], ``exponents`` and ``stderr`` (P, N) [1/s], ``message``."""
def symbolic(matrix: Optional[str] = None, up_to: int = 20) -> Dict[str, Any]:
    """The symbolic-dynamics report of a transition matrix (default: the paper's A)."""
def follow(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, speed: Optional[float] = None, to: float = 50.0, max_step: float = 0.25, tol: float = 1e-10, rtol: float = 1e-12, locate_tol: float = 1e-7, segments: int = 1, auto: bool = False, depth: int = 2, seeds: Optional[Sequence[float]] = None, transient: float = 300.0, gap_spacing: float = 0.02, gap_samples: int = 32, search_rtol: float = 1e-8, threads: int = 0, x0: Optional[Sequence[float]] = None, hopf_amplitude: float = 1e-4, max_branches: int = 40, method: str = "dop853") -> Dict[str, Any]:
    """The diagram: ``hopf``, ``branches``, ``special``, ``errors``, ``seeds``."""
def critical(model: str = "wheelset", values: Values = ..., set_name: Optional[str] = None, from_speed: float = 1.0, to: float = 200.0, floor: Optional[float] = None, ceiling: Optional[float] = None, max_step: float = 0.25, rtol: float = 1e-11, convergence: bool = True, threads: int = 0) -> Dict[str, Any]:
    """The critical speeds: ``hopf``, ``criticality``, ``nonlinear``, ``bistable``, ``branch``, ``special``, ``convergence``, ``notes``."""

"""Every public function on small inputs: shapes, units and the relations that must hold."""

import math

import numpy as np
import pytest

import hunting


def test_params_defaults_overrides_and_info():
    p = hunting.params()
    assert p["V"] == 12.0 and "k2" in p and "lambda" in p
    q = hunting.params(k2=1e5, params={"lambda": 0.06})
    assert q["k2"] == 1e5 and q["lambda"] == 0.06
    assert {k: v for k, v in q.items() if k not in ("k2", "lambda")} == \
        {k: v for k, v in p.items() if k not in ("k2", "lambda")}
    info = hunting.parameter_info()
    assert set(info) == set(p) and info["V"][0] == "m/s"
    b = hunting.params("bogie")
    assert "V" in b and len(b) > len(p)
    assert hunting.state_names() == (["x1", "x2", "x3", "x4"], ["m", "m/s", "rad", "rad/s"])
    assert len(hunting.state_names("bogie")[0]) == 14


def test_params_pass_through_every_function():
    # The same parameters by params= or by keyword give the same model.
    a = hunting.eigen(11.0, params={"k1": 2e4})
    b = hunting.eigen(11.0, k1=2e4)
    c = hunting.eigen(11.0)
    assert np.array_equal(a.eigenvalues, b.eigenvalues)
    assert not np.array_equal(a.eigenvalues, c.eigenvalues)


def test_vector_field_matches_eigen_and_checks_the_state_length():
    # The Jacobian of vector_field is eigen's (the same model, the same derivative), the
    # trivial solution is an equilibrium, and a state of the wrong length is refused.
    for model, n in (("wheelset", 4), ("bogie", 14)):
        f = hunting.vector_field(20.0, model=model)
        assert f.dim == n and f.speed == 20.0
        zero = np.zeros(n)
        assert np.array_equal(f.rhs(0.0, zero), zero)
        j = f.jacobian(0.0, zero)
        assert j.shape == (n, n)
        assert np.array_equal(j, hunting.eigen(20.0, model=model).jacobian)
        with pytest.raises(ValueError, match=f"x has 3 values; the model has {n} states"):
            f.rhs(0.0, np.zeros(3))
        with pytest.raises(ValueError, match=f"the model has {n} states"):
            f.jacobian(0.0, np.zeros(n + 1))


def test_eigen_changes_stability_at_the_hopf_point():
    h = hunting.hopf()
    assert h.bracket <= 1e-9 and h.omega > 0
    assert h.period == pytest.approx(2 * math.pi / h.omega, rel=1e-12)
    below = hunting.eigen(h.speed - 1e-3)
    above = hunting.eigen(h.speed + 1e-3)
    assert below.asymptotically_stable is True and above.asymptotically_stable is False
    assert below.eigenvalues.shape == (4,) and below.jacobian.shape == (4, 4)
    assert "HopfPoint(V = " in repr(h)
    assert list(below.to_pandas().columns) == ["re", "im"]


def test_bogie_eigen_and_hopf():
    e = hunting.eigen(20.0, model="bogie")
    assert e.eigenvalues.shape == (14,)
    h = hunting.hopf(model="bogie")
    assert 1.0 < h.speed < 100.0


def test_simulate_grid_states_and_contacts():
    s = hunting.simulate(12.0, 5.0, every=0.01)
    assert s.t.shape == (501,) and s.x.shape == (501, 4)
    assert s.t[0] == 0.0 and s.t[-1] == pytest.approx(5.0)
    assert np.array_equal(s.x[0], [0.001, 0, 0, 0])
    assert np.array_equal(s.x[-1], s.final_state)
    assert s.x.flags["C_CONTIGUOUS"]
    df = s.to_pandas()
    assert list(df.columns) == ["t", "x1", "x2", "x3", "x4"]
    # Every contact lies on a flange: |x1| = delta there.
    delta = hunting.params()["delta"]
    assert np.allclose(np.abs(s.contacts["x1"]), delta, rtol=1e-9)
    assert set(s.contacts["rail"]) <= {"R", "L"}
    named = hunting.simulate(12.0, 1.0, x0={"x1": 0.001})
    assert np.array_equal(named.x, hunting.simulate(12.0, 1.0).x)


def test_simulate_transient_continues_the_same_trajectory():
    a = hunting.simulate(12.0, 2.0, transient=1.0, every=0.5)
    b = hunting.simulate(12.0, 1.0, every=1.0)
    # The recorded series starts where the transient ended.
    assert np.array_equal(a.x[0], b.final_state)


def test_sweep_small():
    s = hunting.sweep((10.1, 10.3), points=3, transient=50.0, record=20, progress=False)
    assert sorted(set(s.speed)) == pytest.approx([10.1, 10.2, 10.3])
    assert len(s.classes) == 3 and s.x.shape[1] == 4
    assert all(e == "max" for e in s.extremum)
    df = s.to_pandas()
    assert list(df.columns) == ["speed", "x1", "x3", "x4", "t", "direction", "return_index",
                                "extremum", "contacts"]
    assert list(s.classes_frame().columns)[:3] == ["speed", "direction", "class"]
    # An evenly spaced array is the same grid.
    t = hunting.sweep(np.linspace(10.1, 10.3, 3), transient=50.0, record=20, progress=False)
    assert np.array_equal(s.x, t.x)


def test_sweep_progress_callback():
    seen = []
    hunting.sweep((10.1, 10.2), points=2, transient=20.0, record=5,
                  progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (2, 2)


def test_section_and_return_map():
    sec = hunting.section(12.0, points=20, transient=100.0)
    assert len(sec.part("max")) == 20 and sec.attractor["class"] == "periodic"
    assert np.allclose(sec.part("max")[:, 1], 0.0, atol=1e-12)
    assert list(sec.to_pandas().columns) == ["x1", "x3", "x4", "t", "n", "extremum",
                                             "contacts"]
    rm = hunting.return_map(12.0, points=20, transient=100.0)
    assert len(rm.x_n) == 20 and np.array_equal(rm.x_n[1:], rm.x_next[:-1])
    assert rm.transitions.shape == (5, 5)
    assert list(rm.to_pandas().columns) == ["x1_n", "x1_next", "contacts", "interval", "n",
                                            "t_n"]


def test_follow_from_the_hopf_point():
    h = hunting.hopf()
    d = hunting.follow(to=h.speed + 0.5, max_step=0.1)
    assert d.hopf is not None and d.hopf.speed == pytest.approx(h.speed, abs=1e-9)
    b = d.branches[0]
    assert b.symmetric and len(b.speed) > 2
    assert np.all(b.period > 0) and np.all(b.max >= 0)
    # The multipliers (the trivial one left out) say the stability.
    for stable, mu in zip(b.stable, b.multipliers):
        assert 3 <= len(mu) <= 4
        assert stable == bool(np.all(np.abs(mu) <= 1 + 1e-6)) or not stable
    df = d.to_pandas()
    assert len(df) == sum(len(x.speed) for x in d.branches)


def test_lyapunov_one_speed_and_scan():
    ly = hunting.lyapunov(12.0, transient=50.0, align=10.0, duration=100.0, segments=4)
    assert ly.exponents.shape == (4,) and ly.segments.shape == (4, 4)
    assert np.all(np.diff(ly.exponents) <= 0)
    # The sum of the exponents is the mean divergence (Liouville).
    assert ly.sum == pytest.approx(ly.mean_divergence, abs=10 * ly.divergence_stderr + 1e-6)
    sc = hunting.lyapunov((11.0, 12.0), points=2, transient=50.0, align=10.0, duration=100.0,
                          segments=4, progress=False)
    assert sc.exponents.shape == (2, 4) and sc.message == [None, None]
    assert np.array_equal(sc.exponents[1], ly.exponents)
    assert list(sc.to_pandas().columns)[:2] == ["speed", "l1"]


def test_symbolic_default_and_given_matrix():
    r = hunting.symbolic(up_to=8)
    assert r.irreducible and len(r.rows) == 8
    assert r.entropy == pytest.approx(math.log(r.spectral_radius), rel=1e-12)
    full = hunting.symbolic([[1, 1], [1, 1]], up_to=4)
    assert full.entropy == pytest.approx(math.log(2))
    assert [int(row.trace) for row in full.rows] == [2, 4, 8, 16]


def test_critical_speeds():
    c = hunting.critical(convergence=False, max_step=0.5)
    h = hunting.hopf()
    assert c.hopf.value == pytest.approx(h.speed, abs=1e-8)
    assert c.criticality in ("supercritical", "subcritical", "undecided")
    assert c.nonlinear is None or c.nonlinear.speed <= c.hopf.value + 1e-6


def test_trivial_call_and_version():
    assert hunting._native.noop() is None
    assert hunting.__version__


def test_follow_takes_the_clis_method():
    # The CLI's default (DOP853 at rtol 1e-12) and the paper's RK 6(5) give the same branch to
    # within the tolerances; an unknown method is a ValueError.
    h = hunting.hopf()
    a = hunting.follow(to=h.speed + 0.2, max_step=0.1)
    b = hunting.follow(to=h.speed + 0.2, max_step=0.1, method="verner65")
    # The located special points (the grazing of the flange, 10.0555 m/s) agree, although the
    # continuation points themselves fall at slightly different speeds.
    ka = [(s.kind, s.speed) for s in a.special]
    kb = [(s.kind, s.speed) for s in b.special]
    assert ka and [k for k, _ in ka] == [k for k, _ in kb]
    assert np.allclose([v for _, v in ka], [v for _, v in kb], rtol=0, atol=1e-6)
    with pytest.raises(ValueError):
        hunting.follow(to=h.speed + 0.2, method="euler")

"""Bad input raises ValueError, a failed computation RuntimeError; nothing aborts Python."""

import pytest

import hunting


@pytest.mark.parametrize("call", [
    lambda: hunting.params(nosuch=1.0),
    lambda: hunting.params(m=-1.0),
    lambda: hunting.params("tram"),
    lambda: hunting.params("wheelset", set_name="L"),
    lambda: hunting.params("bogie", set_name="Q"),
    lambda: hunting.simulate(-1.0),
    lambda: hunting.simulate(12.0, 0.0),
    lambda: hunting.simulate(12.0, 1.0, every=float("nan")),
    lambda: hunting.simulate(12.0, 1.0, method="euler"),
    lambda: hunting.simulate(12.0, 1.0, rtol=1.5),
    lambda: hunting.simulate(12.0, 1.0, x0=[1.0, 2.0]),
    lambda: hunting.simulate(12.0, 1.0, x0={"q1": 1.0}),
    lambda: hunting.simulate(12.0, 1.0, x0=[float("inf"), 0, 0, 0]),
    lambda: hunting.eigen(0.0),
    lambda: hunting.hopf(20.0, 10.0),
    lambda: hunting.hopf(tol=-1.0),
    lambda: hunting.sweep((10.5, 10.0), points=3, progress=False),
    lambda: hunting.sweep((10.0, 10.5), points=3, record=0, progress=False),
    lambda: hunting.sweep((10.0, 10.5), points=3, direction="sideways", progress=False),
    lambda: hunting.sweep((10.0, 10.5), points=3, mode="lazy", progress=False),
    lambda: hunting.sweep([10.0, 10.1, 10.5], progress=False),
    lambda: hunting.section(12.0, points=0),
    lambda: hunting.return_map(12.0, points=0),
    lambda: hunting.lyapunov(12.0, segments=1),
    lambda: hunting.lyapunov((12.0, 11.0), points=3, progress=False),
    lambda: hunting.follow(segments=0),
    lambda: hunting.follow(speed=60.0, to=50.0),
    lambda: hunting.symbolic("012,110"),
    lambda: hunting.symbolic("11,1"),
    lambda: hunting.critical(from_speed=50.0, to=10.0),
])
def test_bad_input_is_a_value_error(call):
    with pytest.raises(ValueError):
        call()


def test_messages_are_the_librarys():
    with pytest.raises(ValueError, match="k2"):
        hunting.params(k2=-1.0)
    with pytest.raises(ValueError, match="x1,x2,x3,x4"):
        hunting.simulate(12.0, 1.0, x0={"q1": 1.0})


def test_failed_computations_are_runtime_errors():
    # No Hopf point below 5 m/s: the trivial solution stays stable.
    with pytest.raises(RuntimeError, match="Hopf"):
        hunting.hopf(1.0, 5.0)
    # Too few steps for the integration.
    with pytest.raises(RuntimeError):
        hunting.simulate(12.0, 10.0, max_steps=10)
    with pytest.raises(RuntimeError):
        hunting.lyapunov(12.0, transient=10.0, align=1.0, duration=10.0, segments=2,
                         max_steps=10)


def test_journal_of_another_sweep_is_refused(tmp_path):
    j = str(tmp_path / "sweep.journal")
    hunting.sweep((10.1, 10.2), points=2, transient=10.0, record=5, journal=j,
                  progress=False)
    # A completed sweep removes its journal; a journal of other settings is refused.
    import os
    assert not os.path.exists(j)
    with open(j, "w") as f:
        f.write("not a journal of this sweep\n")
    with pytest.raises((ValueError, RuntimeError)):
        hunting.sweep((10.1, 10.2), points=2, transient=10.0, record=5, journal=j,
                      progress=False)


@pytest.mark.parametrize("call, name", [
    (lambda: hunting.eigen(12.0, model=3), "model"),
    (lambda: hunting.hopf(model="bogie", set_name=5), "set_name"),
    (lambda: hunting.section(12.0, model=None), "model"),
    (lambda: hunting.lyapunov(12.0, segments="a"), "segments"),
    (lambda: hunting.lyapunov((10.0, 11.0), 2, method=3, progress=False), "method"),
])
def test_a_wrongly_typed_argument_is_named(call, name):
    # The model and the Lyapunov settings reach the extension grouped; a member of the
    # wrong type is still the TypeError of that argument by its own name.
    with pytest.raises(TypeError, match=f"^argument '{name}': "):
        call()

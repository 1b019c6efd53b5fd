"""The constraints a scene fixes hold on their own scale, to 1e-9 relative, whatever the
residual's scale (which grows as c0^2, p0 and w^2): a result whose area or volume is off
is not converged; c0 R beyond where double precision can hold them is refused; and a
scene made from a computed result takes round-off at the edge of an input range."""

import math

import pytest
from conftest import run_cli
from mpi4py import MPI

from fenics_membrane import InputError, Scene, ShapeSolver, solve
from fenics_membrane.core.scene import AREA_RANGE, C0_LIMIT
from fenics_membrane.geometry import guesses
from fenics_membrane.io.results import CONSTRAINT_RTOL, own_checks

COMM = MPI.COMM_SELF


def test_a_converged_result_meets_its_constraints_on_their_own_scale():
    s = ShapeSolver(Scene(reduced_volume=0.75, c0=500.0, cells=16, degree=4), COMM)
    res = solve(s.scene, solver=s, comm=COMM)
    assert res.converged
    errors = s.constraint_errors()
    assert set(errors) == {"turning", "area", "volume"}
    assert max(errors.values()) <= CONSTRAINT_RTOL
    assert abs(res.reduced_volume - 0.75) < 1e-9 and abs(res.area / (4 * math.pi) - 1) < 1e-9


def test_the_area_error_is_measured_relative_to_the_area():
    """A sphere of the scene's area scaled by 1 + eps: the area is off by 2 eps relative,
    the volume by 3 eps."""
    sc = Scene(reduced_volume=1.0, cells=16, degree=4)
    s = ShapeSolver(sc, COMM)
    eps = 1e-6
    g = guesses.sphere(sc.area * (1 + eps) ** 2)
    s.set_guess(dict(g, p0=6.0, p_ext=-12.0))
    errors = s.constraint_errors()
    assert errors["area"] == pytest.approx(2 * eps, rel=1e-3)
    assert errors["volume"] == pytest.approx(3 * eps, rel=1e-3)


def test_a_small_residual_with_the_constraints_off_is_not_converged(monkeypatch):
    """The residual's tolerance scales with its terms; were it large enough to pass an
    iterate whose volume is off, the result is still not converged."""
    sc = Scene(reduced_volume=0.75, cells=16, degree=4)
    s = ShapeSolver(sc, COMM)
    res = solve(sc, solver=s, comm=COMM)
    assert res.converged and own_checks(s) is None
    X = s.state()
    g = res.guess()
    s.set_guess(dict(g, r=[r * (1 + 1e-7) for r in g["r"]]))  # the volume off by 3e-7
    monkeypatch.setattr(type(s), "residual_tolerances", lambda self: (1e3, 1e3))
    why = own_checks(s)
    assert why is not None and "volume" in why and "own scale" in why
    s.set_state(X)


@pytest.mark.parametrize("c0", [C0_LIMIT * 1.01, 1e12, -1e7])
def test_c0_beyond_the_limit_is_refused(c0):
    with pytest.raises(InputError, match="c0 R must be at most"):
        Scene(reduced_volume=0.75, c0=c0)


def test_c0_beyond_the_limit_is_one_line_on_the_command_line(capsys):
    code, out, err = run_cli(capsys, "solve", "--reduced-volume", 0.75, "--c0", "1e12",
                             "--cells", 16, "--degree", 4)
    assert code == 2 and out == "" and len(err) == 1 and "c0 R must be at most" in err[0]


def test_c0_at_the_limit_meets_the_constraints():
    res = solve(Scene(reduced_volume=0.75, c0=C0_LIMIT, cells=16, degree=4), comm=COMM)
    assert res.converged
    assert abs(res.reduced_volume - 0.75) < 1e-9 * 0.75


def test_a_scene_from_a_result_takes_round_off_at_the_range_edge():
    lo = AREA_RANGE[0]
    assert Scene.derived(reduced_volume=0.9, area=lo * (1 - 4e-16)).area == lo
    assert Scene.derived(reduced_volume=1 + 1e-15).reduced_volume == 1.0
    with pytest.raises(InputError):
        Scene.derived(reduced_volume=0.9, area=lo * 0.5)  # not round-off: refused


def test_stability_at_the_smallest_area():
    """A solve at area 1e-30 with its stability: the measured area, 1e-30 less round-off,
    is the stability's scene (not refused as input)."""
    from fenics_membrane.studies import spectra
    res = solve(Scene(reduced_volume=0.9, area=1e-30, cells=16, degree=4), comm=COMM)
    assert res.converged
    spectra.attach(res, modes=1, comm=COMM)
    assert res.stability is not None


@pytest.mark.mpi
def test_stability_at_the_smallest_area_on_two_ranks(capsys):
    from conftest import assert_collective, run_cli_on_ranks, shared_folder
    with shared_folder() as d:
        codes, errors, err = run_cli_on_ranks(capsys, [
            "solve", "--reduced-volume", "0.9", "--area", "1e-30", "--cells", "16",
            "--degree", "4", "--stability", "--json", f"{d}/ar.json"])
        assert_collective(codes == [0, 0] and errors == 0, msg=f"{codes} {err}")

"""Deflation finds distinct solutions at one (w, Vhat); two of them are the paper's. On 2 ranks
discover spreads its starts over the ranks and finds the serial run's solutions.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import numpy as np
import pytest
from conftest import TABLES, assert_collective, matches_printed
from mpi4py import MPI

from fenics_membrane import Scene, points_at, solve
from fenics_membrane.studies.drivers import arclength
from fenics_membrane.core.solver import ShapeSolver
from fenics_membrane.studies.discover import default_guesses, discover, rest_starts
from fenics_membrane.core.scene import DISCOVER_PASSES, discover_passes


comm = MPI.COMM_WORLD


@pytest.fixture(scope="module")
def found():
    """From the named starts only (the generic families of default_guesses cost 70 s
    here; tests/studies/test_discover_completeness.py checks them against the scan)."""
    sc = Scene(reduced_volume=0.85, w=4.0, cells=128)
    return discover(sc, starts=default_guesses(sc))


def test_discover_finds_several_distinct_solutions(found):
    assert len(found) >= 4
    p0 = np.array([r.p0 for r in found])
    assert np.min(np.abs(p0[:, None] - p0[None, :]) + np.eye(len(p0)) * 1e9) > 1e-3
    for r in found:  # each is a solution of the undeflated problem too
        again = solve(Scene(reduced_volume=0.85, w=4.0, cells=128), r)
        assert again.converged and again.newton_iterations <= 2
        assert abs(again.p0 - r.p0) < 1e-8 * max(1, abs(r.p0))


# The paper's scheme (midpoint sums on about 100 intervals) underestimates the volume by
# 3e-4 .. 4e-3 and the area by 1e-4 .. 6e-4 on these shapes, so its Vhat is the true one
# less 1e-4 .. 1.5e-3. Every printed row is met on our branch within that window.
OFFSETS = np.arange(0.0, 2.0e-3 + 1e-12, 1e-4)


def _printed_at(solver, start, v, p0, p_ext):
    """The first Vhat offset in OFFSETS at which continuation from `start` (at v) meets
    both printed values, or None."""
    res = start
    for dv in OFFSETS:
        res = solve(solver.scene.with_(reduced_volume=v + dv), res, solver=solver)
        assert res.converged
        if matches_printed(res.p0, p0) and matches_printed(res.p_ext, p_ext):
            return round(float(dv), 6)
    return None


def _branch_of(found, table):
    """The found solution whose continuation from 0.85 is the table's branch: all rows met
    within the window, most at the printed Vhat itself."""
    t = TABLES[table]
    sc = Scene(reduced_volume=0.85, w=4.0, cells=128)
    for r in found:
        ok, pts = points_at(sc, t["Vhat"], 0.85, r)
        if not ok or not matches_printed(pts[t["Vhat"].index(0.85)].p0, t["p0"][t["Vhat"].index(0.85)]):
            continue
        solver = ShapeSolver(sc)
        offsets = [_printed_at(solver, p, v, p0, pe) for p, v, p0, pe in
                zip(pts, t["Vhat"], t["p0"], t["p_ext"])]
        print(table, dict(zip(t["Vhat"], offsets)))
        return offsets
    return None


def test_the_sand_watch_of_fig7_is_among_them(found):
    """The solution from the prolate spheroid, continued in Vhat, is Fig. 7's sand watch.
    Four rows of six match at the printed Vhat; at 0.62 (the neck nearly closed, r = 0.034,
    p0 changing by 25 per unit Vhat) and 0.85 the printed pair is met 5e-4 and 1e-4 higher,
    as the paper's volume error predicts."""
    offsets = _branch_of(found, "fig7_sand_watch")
    assert offsets is not None and None not in offsets
    assert offsets.count(0.0) >= 4


def test_the_first_oblique_shape_of_fig8_is_among_them(found):
    """A solution from the sphere plus S4, continued in Vhat, is Fig. 8's first oblique
    branch. Five rows of seven match at the printed Vhat; at 0.45 and 0.35, where the shape
    has four and six necks and the paper's volume error is largest, the printed pair is
    met a little higher."""
    offsets = _branch_of(found, "fig8_oblique_I")
    assert offsets is not None and None not in offsets
    assert offsets.count(0.0) >= 5


def test_the_sand_watch_branch_ends_where_its_neck_pinches_off(found):
    """Pseudo-arclength down the sand watch branch: the neck closes near Vhat = 0.614
    (the paper: 'for Vhat < 0.62 the neck is closing'); the branch turns there and its
    next point crosses the axis, so the branch ends, flagged, instead of running on
    through shapes that are no surfaces."""
    sc = Scene(reduced_volume=0.85, w=4.0, cells=128)
    sand = min(found, key=lambda r: abs(r.p0 - 7.82))
    start = solve(sc.with_(reduced_volume=0.666), points_at(sc, [0.666], 0.85, sand)[1][0])
    br = arclength(sc, "reduced_volume", 0.666, 0.5, 0.01, guess=start, bounds=(0.5, 0.7))
    last, before = br.points[-1], br.points[-2]
    assert not br.completed and last.crosses_axis and last.notes[0].startswith("branch ends")
    assert not any(p.crosses_axis for p in br.points[:-1])
    assert 0 < min(n["r"] for n in before.necks) < 0.02
    assert abs(min(p.reduced_volume for p in br.points) - 0.6143) < 1e-3


def test_the_passes_only_add_to_the_search_from_the_starts(found):
    """discover(passes=()) is the search from the starts alone: the first solutions of the
    whole search, in the same order and to the last digits; every one after them comes from
    a pass (its note names it). A name not among the passes is refused."""
    sc = Scene(reduced_volume=0.85, w=4.0, cells=128)
    alone = discover(sc, starts=default_guesses(sc), passes=())
    assert 0 < len(alone) < len(found)
    assert [r.p0 for r in alone] == [r.p0 for r in found[:len(alone)]]
    assert all("from the start '" in r.notes[0] for r in alone)
    assert all("from the start '" not in r.notes[0] for r in found[len(alone):])
    with pytest.raises(ValueError, match="unknown discover pass 'folds'"):
        discover(sc, starts=default_guesses(sc), passes=("eigenmodes", "folds"))
    # the CLI's spelling: comma-separated, "none" for no pass
    assert discover_passes(" fold , eigenmodes") == ("fold", "eigenmodes")
    assert discover_passes("none") == () and discover_passes(None) == DISCOVER_PASSES


def test_a_start_on_a_found_solution_does_not_find_it_again():
    """Newton from a known solution takes a zero step; deflation must not count it twice."""
    sc = Scene(reduced_volume=0.75, cells=32)
    known = solve(sc, "oblate")
    found = discover(sc, starts=[("the solution", known.guess()), ("it again", known.guess())],
                     per_start=3)
    assert len(found) == 1 and abs(found[0].p0 - known.p0) < 1e-8 * abs(known.p0)


def test_the_rest_pass_reaches_fig4s_disc_at_w_64():
    """Fig. 4's disc at (w, Vhat) = (64, 0.51), p0 = -4183 in the paper's table, which no
    start at the scene reaches (plain Newton from the oblate spheroid fails there, and
    discover without the rest pass found only prolates), is reached by the rest pass:
    the resting oblate followed in w up to the scene, as the paper reached it."""
    sc = Scene(reduced_volume=0.51, w=64.0)
    assert not solve(sc, "oblate").converged  # why the pass is needed
    assert rest_starts(sc.with_(w=0.0)) == [] and rest_starts(sc.with_(angular_momentum=1.0)) == []
    got = [solve(sc, g) for label, g in rest_starts(sc) if "oblate" in label]
    disc = [r for r in got if r.converged and r.klass == "oblate"]
    assert len(disc) == 1 and matches_printed(disc[0].p0, TABLES["fig4_disc_w_sweep"]["p0"][6])
    assert not disc[0].self_intersecting and not disc[0].crosses_axis


@pytest.mark.mpi
def test_discover_spreads_its_starts_over_the_ranks():
    """Each rank deflates from its share of the starts on its own communicator (as sweep
    does; on 2 ranks the shared mesh made discover 7x slower than serial); the gathered
    solutions are distinct and are those of the serial run from the same starts."""
    from fenics_membrane.studies.discover import default_guesses, discover
    from fenics_membrane.algorithms.deflation import same_solution
    sc = Scene(reduced_volume=0.85, w=4.0, cells=64)
    starts = default_guesses(sc)[:4]
    par = discover(sc, starts=starts, comm=comm)
    ser = discover(sc, starts=starts, comm=MPI.COMM_SELF)
    distinct = all(not same_solution(a, b) for i, a in enumerate(par) for b in par[:i])
    same = len(par) == len(ser) >= 2 and all(any(same_solution(a, b) for b in ser) for a in par)
    assert_collective(distinct and same and all(r.ranks == 1 for r in par),
                      msg=f"{[r.p0 for r in par]} vs {[r.p0 for r in ser]}")

"""Deflated continuation maps the branches over Vhat without a start file."""

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.studies import drivers, discover, diagram
from fenics_membrane.algorithms import deflation


pytestmark = pytest.mark.heavy

# the stomatocyte's fold, located by tests/algorithms/test_arclength.py on P4/48
FOLD = 0.66085032


@pytest.fixture(scope="module")
def rest():
    return diagram.diagram(Scene(cells=32, degree=4), "reduced-volume", [0.6, 0.63, 0.66, 0.69],
                           comm=MPI.COMM_SELF)


def test_w0_diagram_finds_the_three_families_and_the_stomatocyte_fold(rest):
    """At rest over Vhat 0.6 .. 0.69 (P4/32): deflation from the named guesses finds the
    oblate, prolate and stomatocyte families at 0.6; the stomatocyte branch cannot be
    continued past 0.66, is followed by arclength through its fold, which is located at
    the fold of the arclength test (to the mesh's difference, 1e-6), and back down."""
    d = rest
    classes = [b["class"] for b in d["branches"]]
    assert {"oblate", "prolate", "stomatocyte"} <= set(classes), classes
    for b in d["branches"]:
        assert all(p.converged for p in b["points"])
    assert len(d["folds"]) == 1
    fold = d["folds"][0]
    assert fold["located"] and abs(fold["reduced_volume"] - FOLD) < 1e-6
    cup = d["branches"][fold["branch"]]
    assert cup["class"] == "stomatocyte" and cup["points"][-1].reduced_volume == \
        pytest.approx(fold["reduced_volume"], abs=1e-9)
    # both halves of the fold, on the grid below it: two cups at each Vhat, the lower p0
    # the half past the fold (found by the search or solved from the fold)
    for v in (0.6, 0.63, 0.66):
        cups = sorted(p.p0 for b in d["branches"] for p in b["points"]
                      if abs(p.reduced_volume - v) < 1e-9 and p.klass == "stomatocyte"
                      and p.p0 < 3)
        assert len(cups) == 2 and cups[1] - cups[0] > 0.2, (v, cups)
    # every branch that reaches 0.69 has a distinct solution there
    assert diagram.count(d, 0.69) == sum(1 for b in d["branches"] if b["ended"] is None)


@pytest.mark.parametrize("eps", [1e-14, -1e-14])
def test_the_search_does_not_hang_on_rounding(rest, monkeypatch, eps):
    """The inner product scaled by 1 + eps (a change in its last bits, as another BLAS
    or a different summation order makes): the same branches at 0.6 and the same fold.
    Without plain Newton first from the guesses (diagram.PLAIN) the search was chaotic
    here: 4 of 5 such perturbations lost every stomatocyte at 0.6 (9 solutions there fell
    to 4)."""
    from fenics_membrane.core.solver import ShapeSolver
    inner = ShapeSolver.inner
    monkeypatch.setattr(ShapeSolver, "inner", lambda self, X, Y: inner(self, X, Y) * (1 + eps))
    d = diagram.diagram(Scene(cells=32, degree=4), "reduced-volume", [0.6, 0.63, 0.66, 0.69],
                        comm=MPI.COMM_SELF)

    def at06(d):
        return sorted((b["class"], round(b["points"][0].p0, 6)) for b in d["branches"]
                      if abs(b["points"][0].reduced_volume - 0.6) < 1e-9)
    assert at06(d) == at06(rest)
    assert [round(f["reduced_volume"], 7) for f in d["folds"]] == \
        [round(f["reduced_volume"], 7) for f in rest["folds"]]


def test_a_saved_diagram_reads_back_and_restarts(rest, tmp_path):
    """save_json then load_json: the same branches, points and folds; a point read back is
    a solution again (Newton from it at its own Vhat takes at most one step)."""
    path = str(tmp_path / "d.json")
    diagram.save_json(rest, path, MPI.COMM_SELF)
    back = diagram.load_json(path)
    assert back["parameter"] == rest["parameter"] and back["values"] == rest["values"]
    assert back["folds"] == rest["folds"]
    assert [b["class"] for b in back["branches"]] == [b["class"] for b in rest["branches"]]
    for a, b in zip(rest["branches"], back["branches"]):
        assert len(a["points"]) == len(b["points"]) and a["ended"] == b["ended"]
        for p, q in zip(a["points"], b["points"]):
            assert (p.reduced_volume, p.p0, p.p_ext, p.klass) == \
                (q.reduced_volume, q.p0, q.p_ext, q.klass)
    q = back["branches"][0]["points"][-1]
    again = solve(Scene(cells=32, degree=4, reduced_volume=q.reduced_volume), q)
    assert again.converged and again.newton_iterations <= 1
    assert abs(again.p0 - q.p0) < 1e-8 * max(1.0, abs(q.p0))


def test_a_branch_off_the_grid_is_the_branch_continued(rest):
    """diagram.on_branch at a Vhat between grid points (0.64) is the point that natural
    continuation in small steps (drivers.branch, step 0.0025) reaches from the branch's grid
    point, on each branch where that continuation gets there, and none where it does not;
    past the stomatocyte's fold (where its branch has no solution) it gives none."""
    sc = Scene(cells=32, degree=4)
    solver = drivers.problem_for(sc, "reduced_volume", [0.6, 0.69], MPI.COMM_SELF)
    checked = 0
    for b in rest["branches"]:
        start = [p for p in b["points"] if abs(p.reduced_volume - 0.63) < 1e-9]
        if not start:
            continue
        got = diagram.on_branch(solver, b["points"], 0.64)
        ref = drivers.branch(sc.with_(reduced_volume=0.63), "reduced_volume", 0.63, 0.64, 0.0025,
                         guess=start[0], comm=MPI.COMM_SELF)
        if not ref.completed:  # (a solution the search found at 0.63 alone, not resolved
            assert got is None  # at P4/32 enough to continue: on_branch invents none)
            continue
        checked += 1
        assert got is not None and deflation.same_solution(got, ref.points[-1], rtol=1e-7)
    assert checked >= 4
    cup = rest["branches"][rest["folds"][0]["branch"]]
    assert diagram.on_branch(solver, cup["points"], 0.665) is None


def test_on_branch_follows_the_sand_watch_to_its_pinch_where_bare_newton_fails():
    """Fig. 7's sand watch at w = 4 (the prolate spheroid at 0.85 continued, P4/96), from
    its point at 0.65: at 0.615, just above where the neck pinches off (0.6143,
    tests/studies/test_discover.py), Newton from 0.65 fails; on_branch's continuation reaches
    the point that natural continuation in steps of 0.005 reaches, an embedded surface
    whose neck is nearly closed. At 0.61, below the pinch, the branch has no solution and
    on_branch gives none."""
    sc = Scene(w=4.0, cells=96, degree=4)
    ok, pts = drivers.points_at(sc, [0.70, 0.65], 0.85, "prolate", comm=MPI.COMM_SELF)
    assert ok and pts[1].klass == "sand watch"
    assert not solve(sc.with_(reduced_volume=0.615), pts[1], comm=MPI.COMM_SELF).converged
    solver = drivers.problem_for(sc, "reduced_volume", [0.6, 0.7], MPI.COMM_SELF)
    got = diagram.on_branch(solver, pts, 0.615)
    ref = drivers.branch(sc.with_(reduced_volume=0.65), "reduced_volume", 0.65, 0.615, 0.005,
                     guess=pts[1], comm=MPI.COMM_SELF)
    assert ref.completed and got is not None
    assert deflation.same_solution(got, ref.points[-1], rtol=1e-7)
    assert not got.crosses_axis and 0 < min(n["r"] for n in got.necks) < 0.02
    assert diagram.on_branch(solver, pts, 0.61) is None


def test_load_json_refuses_what_is_not_a_diagram(tmp_path):
    """A solve's JSON, a missing file and a broken one: one clear InputError each."""
    from fenics_membrane.core.scene import InputError
    solve_file = tmp_path / "s.json"
    solve_file.write_text('{"schema": 2, "kind": "solve", "converged": true}')
    broken = tmp_path / "b.json"
    broken.write_text('{"schema": 2, "kind": "diagram", "branches": [{}]}')
    for path, what in ((solve_file, "not a diagram"), (tmp_path / "none.json", "cannot read"),
                       (broken, "not a diagram")):
        with pytest.raises(InputError, match=what):
            diagram.load_json(str(path))


@pytest.mark.parametrize("passes", [None, ()])
def test_generic_diagram_holds_every_embedded_solution_discover_finds(passes):
    """diagram(generic=True) runs discover's search at its first value: every embedded
    solution discover finds there (from the same starts: the named guesses, at P4/16, for
    time; with all its passes, or none) is the first point of one of the diagram's
    branches, and the diagram holds nothing else there."""
    sc = Scene(cells=16, degree=4, reduced_volume=0.6)
    starts = discover.default_guesses(sc)
    found = [r for r in discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=passes)
             if deflation.valid(r, sc) and not r.crosses_axis]
    d = diagram.diagram(sc, "reduced_volume", [0.6, 0.61], starts=starts, comm=MPI.COMM_SELF,
                        generic=True, passes=passes)
    first = [b["points"][0] for b in d["branches"] if abs(b["points"][0].reduced_volume - 0.6) < 1e-9]
    assert len(found) >= 3
    assert all(any(deflation.same_solution(r, p) for p in first) for r in found)
    assert all(any(deflation.same_solution(p, r) for r in found) for p in first)

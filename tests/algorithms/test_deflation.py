"""The deflated search (fenics_membrane/algorithms/deflation.py): its plain solve from a
start is the solver's own SNES first, as `solve` runs it, then the damped Newton; at a
known root the deflated residual is infinite; a diagram from the sphere holds it once."""

import pytest

from fenics_membrane import Scene, solve
from fenics_membrane.algorithms import deflation
from fenics_membrane.geometry import guesses
from fenics_membrane.core.solver import ShapeSolver


def test_the_plain_solve_is_the_problems_own_newton_then_the_damped_one():
    """discover's plain solve from a start is first the solver's SNES (as `solve` runs
    it), then the deflation module's damped Newton: at (w, Vhat) = (64, 0.6) only SNES
    reaches the oblate from the oblate spheroid (the damped Newton stalls at |F| = 581)."""
    sc = Scene(reduced_volume=0.6, w=64.0)
    ref = solve(sc, "oblate")
    assert ref.converged and ref.klass == "oblate"

    def found_with(plain_snes):
        solver, out = ShapeSolver(sc), []
        deflation.search(solver, deflation.Deflation(solver, plain_snes=plain_snes),
                         [("oblate spheroid", guesses.make("oblate", sc))], 0, 1,
                         lambda res, X, label: out.append(res) or True, plain=True)
        return out

    assert found_with(False) == []
    hit = found_with(True)
    assert len(hit) == 1 and abs(hit[0].p0 - ref.p0) < 1e-8 * abs(ref.p0)


def test_the_deflated_residual_at_a_known_root_is_infinite():
    """At a known root the deflation operator M is infinite and no step leaves it (the
    distance is 0 there: no division by it)."""
    import math

    sc = Scene(reduced_volume=0.8, cells=8, degree=2)
    solver = ShapeSolver(sc)
    assert solve(sc, solver=solver).converged
    engine = deflation.Deflation(solver)
    X = solver.state()
    engine.add(X)
    F = X.duplicate()
    solver.residual(X, F)
    assert engine.merit(X, F) == math.inf
    assert engine.factor(X, F) == 0.0


def test_a_diagram_from_the_sphere_holds_it_once():
    """From Vhat = 1 (the sphere, whose multipliers are not unique: Newton and deflation
    would find ever new ones) the diagram holds the sphere as one branch, and the branches
    that leave it are found at the next value."""
    from fenics_membrane.studies.diagram import diagram

    d = diagram(Scene(cells=16, degree=4), "reduced_volume", [1.0, 0.9])
    spheres = [b for b in d["branches"] if b["class"] == "sphere"]
    assert len(spheres) == 1 and len(spheres[0]["points"]) == 1
    assert spheres[0]["points"][0].reduced_volume == pytest.approx(1.0, abs=1e-9)
    others = [b for b in d["branches"] if b["class"] != "sphere"]
    assert {b["class"] for b in others} >= {"oblate", "prolate"}
    assert all(p.reduced_volume == pytest.approx(0.9) for b in others for p in b["points"])


@pytest.mark.mpi
def test_a_diagram_from_the_sphere_on_two_ranks_equals_serial():
    """The same branches from Vhat = 1 on 2 ranks as on one, whether the small problem is
    solved on rank 0 alone (below the crossover) or on the shared mesh."""
    from mpi4py import MPI
    from petsc4py import PETSc

    from conftest import assert_collective
    from fenics_membrane.studies.diagram import diagram

    def classes(comm):
        d = diagram(Scene(cells=16, degree=4), "reduced_volume", [1.0, 0.9], comm=comm)
        return sorted((b["class"], round(b["points"][-1].p0, 6)) for b in d["branches"])

    serial = classes(MPI.COMM_SELF)
    opts = PETSc.Options()
    for below in (100000, 0):  # rank 0 alone, the shared mesh
        opts["membrane_serial_below"] = below
        try:
            both = classes(MPI.COMM_WORLD)
        finally:
            opts["membrane_serial_below"] = 0
        assert_collective(both == serial, msg=f"{both} != {serial}")

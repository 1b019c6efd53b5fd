"""The plain solve of a deflated search from a start (fenics_membrane/algorithms/deflation.py):
the solver's own SNES first, as `solve` runs it, then the damped Newton."""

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

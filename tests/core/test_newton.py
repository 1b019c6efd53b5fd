"""Newton's convergence test (fenics_membrane/core/newton.py): a residual under the round-off
floor ends Newton only with a small last step; a NaN residual is a divergence."""

from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, ShapeSolver
from fenics_membrane.core import newton


def test_round_off_floor_needs_a_small_step():
    """A residual under the round-off floor ends Newton only with a small last step."""
    s = ShapeSolver(Scene(reduced_volume=0.75, cells=8), MPI.COMM_SELF)
    s._floor, C = 1e-6, PETSc.SNES.ConvergedReason
    newton.converged(s, s.snes, 0, (0.0, 0.0, 1.0))
    assert newton.converged(s, s.snes, 1, (10.0, 1e-3, 1e-7)) == C.ITERATING
    assert newton.converged(s, s.snes, 2, (10.0, 1e-10, 1e-7)) == C.CONVERGED_FNORM_ABS
    assert newton.converged(s, s.snes, 2, (10.0, 1.0, float("nan"))) == C.DIVERGED_FNORM_NAN

"""The bordered Newton step (fenics_membrane/core/bordering.py) against the LU of the whole
matrix, serially and on 2 ranks.

The Newton step of the bordered system is solved by factoring the field block alone;
-membrane_bordering full factors the bordered matrix as one AIJ matrix. Both must give
the same solution; the step's safeguards (a pivoting LU after a zero pivot, the full
LU for a singular field block) are checked on small matrices against numpy. On two
ranks at 1e5 P2 cells (the field block factored redundantly on every rank) the bordered
solve converges to the serial p0; at that size MUMPS's parallel analysis of the whole
bordered matrix dies with signal 11 on two ranks. Both solves start from one coarse
solution.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import numpy as np
import pytest
from conftest import assert_collective
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, ShapeSolver, solve
from fenics_membrane.core import bordering
from fenics_membrane.core.solver import NR


def _solve_with(mode, scene, guess):
    opts = PETSc.Options()
    opts["membrane_bordering"] = mode
    try:
        return solve(scene, guess, comm=MPI.COMM_SELF)
    finally:
        opts.delValue("membrane_bordering")


@pytest.mark.parametrize("scene", [
    Scene(reduced_volume=0.75),
    Scene(reduced_volume=0.75, angular_momentum=46.0, w=3.0, cells=40),
    Scene(reduced_volume=0.75, p_ext=-9.45, w=4.0, cells=40),
    Scene(reduced_volume=0.67, w=1.0, c_kappa=0.0, cells=40, degree=3),
])
def test_keller_matches_full_lu(scene):
    keller, full = _solve_with("keller", scene, "oblate"), _solve_with("full", scene, "oblate")
    assert keller.converged and full.converged
    for key in ("p0", "p_ext", "length", "w"):
        a, b = getattr(keller, key), getattr(full, key)
        assert abs(a - b) <= 1e-12 * max(1.0, abs(b)), (key, a, b)


def test_full_path_stores_no_border_zeros():
    """The full matrix holds the field block and, of the border columns, only entries
    that are nonzero (their pattern is structural; the dense real rows are genuine)."""
    from fenics_membrane.studies.drivers import initial_guess
    scene = Scene(reduced_volume=0.75, cells=32)
    s = ShapeSolver(scene, MPI.COMM_SELF)
    s.set_guess(initial_guess(scene, "oblate"))
    s._jacobian(None, s.state(), s.J, s.J)
    ai, aj, av = s.J.getValuesCSR()
    field_rows = np.repeat(np.arange(len(ai) - 1), np.diff(ai)) < s.n_fields
    border = field_rows & (aj >= s.n_fields)
    assert np.count_nonzero(border) > 0 and np.all(av[border] != 0.0)
    # the p0 and p_ext columns touch only the kappa rows: far fewer than NR per row
    assert np.count_nonzero(border) < 0.5 * NR * s.n_fields


def _small_bordered(A_dense, seed=3, nr=2):
    rng = np.random.default_rng(seed)
    n = len(A_dense)
    A = PETSc.Mat().createAIJ((n, n), comm=MPI.COMM_SELF)
    A.setUp()
    for i in range(n):
        for j in range(n):
            if A_dense[i, j] != 0 or i == j:
                A.setValue(i, j, A_dense[i, j])
    A.assemble()
    bd = bordering.Border(MPI.COMM_SELF, n, nr, True)
    bd.B[:], bd.C[:], bd.D[:] = (rng.standard_normal((nr, n)), rng.standard_normal((nr, n)),
                                 rng.standard_normal((nr, nr)))
    M = np.block([[A_dense, bd.B.T], [bd.C, bd.D]])
    return A, bd, M


def _keller(A, bd, M, prefix):
    packages = bordering.field_packages()
    calls = []

    def dense_fallback(F, X):
        calls.append(1)
        X.setArray(np.linalg.solve(M, F.getArray()))

    shell = bordering.BorderedShell(A, bd)
    pc = bordering.KellerPC(
        A, bd, lambda level: bordering.field_ksp(A, MPI.COMM_SELF, f"{prefix}{level}_",
                                                 packages[level]),
        len(packages), shell.mult, dense_fallback)
    return pc, calls


def _apply(pc, M, seed=5):
    F = PETSc.Vec().createSeq(len(M))
    F.setArray(np.random.default_rng(seed).standard_normal(len(M)))
    X = F.duplicate()
    pc.apply(None, F, X)
    return X.getArray().copy(), np.linalg.solve(M, F.getArray())


def test_zero_pivot_moves_to_the_pivoting_lu():
    """A field block with a zero diagonal: PETSc's unpivoted LU fails, the pivoting one
    (the next level) solves, and the step is the dense solution."""
    A_dense = np.array([[0, 2, 0, 0], [1, 0, 0.5, 0], [0, 0, 0, 3], [0, 0.2, 1, 0]], float)
    A, bd, M = _small_bordered(A_dense)
    pc, calls = _keller(A, bd, M, "tzp")
    x, exact = _apply(pc, M)
    assert pc.level == 1 and not calls
    assert np.allclose(x, exact, rtol=0, atol=1e-13 * np.abs(exact).max())


def test_singular_field_block_falls_back_to_the_full_lu():
    """A singular field block in a nonsingular bordered matrix: neither field LU can
    pass the backward-error check, and the full solve answers."""
    A_dense = np.diag([1.0, 2.0, 3.0, 0.0])
    A, bd, M = _small_bordered(A_dense)
    assert np.linalg.cond(M) < 1e6
    pc, calls = _keller(A, bd, M, "tsg")
    x, exact = _apply(pc, M)
    assert calls == [1]
    assert np.allclose(x, exact, rtol=0, atol=1e-12 * np.abs(exact).max())


@pytest.mark.mpi
def test_two_ranks_at_1e5_cells_match_serial():
    coarse = solve(Scene(reduced_volume=0.75, cells=64), "oblate", comm=MPI.COMM_SELF)
    fine = Scene(reduced_volume=0.75, cells=100_000)
    out = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        s = ShapeSolver(fine, comm)  # the solver alone: result_of's profile is slow here
        s.set_guess(coarse.guess())
        converged, reason, its, _ = s.solve()
        out.append((converged, reason, its, s.reals))
    (ok_par, why, its, par), (ok_ser, _, _, ser) = out
    close = all(abs(par[k] - ser[k]) <= 1e-10 * max(1.0, abs(ser[k])) for k in ("p0", "p_ext", "L"))
    assert_collective(ok_par and ok_ser and close, msg=f"{why} {its}: {par} vs {ser}")

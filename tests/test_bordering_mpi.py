"""Two ranks at 1e5 P2 cells: the bordered solve (field block factored redundantly on
every rank, fenics_membrane/bordering.py) converges to the serial p0.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests

Before Keller's bordering, this size died on two ranks with signal 11 in MUMPS's
parallel analysis (issue 13). Both solves start from one coarse solution.
"""

import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver, solve

pytestmark = pytest.mark.mpi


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

"""A BC solve (the fifth real mu on the last rank) on two ranks matches the serial one,
with Keller's bordering and with the LU of the whole bordered matrix.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import pytest
from conftest import assert_collective
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, ShapeSolver, solve

pytestmark = pytest.mark.mpi


@pytest.mark.parametrize("bordering, alpha", [("keller", None), ("full", 40.0)])
def test_bc_and_ade_on_two_ranks_match_serial(bordering, alpha):
    scene = Scene(reduced_volume=0.75, reduced_area_difference=1.04, alpha=alpha, cells=24,
                  degree=3)
    opts = PETSc.Options()
    opts["membrane_bordering"] = bordering
    try:
        out = [solve(scene, "oblate", comm=comm, solver=ShapeSolver(scene, comm))
               for comm in (MPI.COMM_WORLD, MPI.COMM_SELF)]
    finally:
        opts.delValue("membrane_bordering")
    par, ser = out
    keys = ("p0", "p_ext", "length", "area_difference_multiplier", "reduced_area_difference",
            "energy")
    close = all(abs(getattr(par, k) - getattr(ser, k)) <= 1e-10 * max(1.0, abs(getattr(ser, k)))
                for k in keys)
    assert_collective(par.converged and ser.converged and close and par.ranks == MPI.COMM_WORLD.size,
                      msg=f"{par.summary()} vs {ser.summary()}")

"""Stability on 2 MPI ranks equals serial: mpirun -n 2 ... -m pytest -q -m mpi tests.

Each rank solves the scene on COMM_WORLD (the mesh split over the ranks, the border rows
on the last rank) and alone on COMM_SELF; indices must be equal and eigenvalues agree
to 1e-8 relative. Every assert is collective.
"""

import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.solver import ShapeSolver
from fenics_membrane.stability import stability

pytestmark = pytest.mark.mpi


def _stability(scene, guess, comm):
    s = ShapeSolver(scene, comm)
    res = solve(scene, guess=guess, solver=s, comm=comm)
    out, inertia = stability(s, modes=2, n_eigs=3)
    return res.converged, out, inertia


@pytest.mark.parametrize("scene, guess", [
    (Scene(reduced_volume=0.75, w=2.0, cells=16, degree=4), "prolate"),
    (Scene(reduced_volume=0.75, cells=16, degree=4), "oblate"),
])
def test_stability_parity(scene, guess):
    ok_w, par, in_par = _stability(scene, guess, MPI.COMM_WORLD)
    ok_s, ser, in_ser = _stability(scene, guess, MPI.COMM_SELF)
    same = ok_w and ok_s
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            a, b = par[fixed][m], ser[fixed][m]
            same &= a["index"] == b["index"] and a["neutral"] == b["neutral"]
            same &= all(abs(x - y) <= 1e-8 * max(1.0, abs(y))
                        for x, y in zip(a["eigenvalues"], b["eigenvalues"]))
            same &= len(a["eigenvalues"]) == len(b["eigenvalues"]) == 3
    same &= all(abs(in_par[k] - in_ser[k]) <= 1e-10 * in_ser[k] for k in ("I_zz", "I_xx"))
    assert_collective(same, msg=f"parallel {par} != serial {ser}")

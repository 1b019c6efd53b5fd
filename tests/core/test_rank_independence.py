"""The answer does not depend on the number of ranks: a solve, a branch, a sweep and an
arclength branch on 2 ranks equal serial. Run with mpirun -n 2.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests

Each rank solves the scene on COMM_WORLD (the mesh split over the ranks, the reals
owned by the last rank) and alone on COMM_SELF; the two must agree to 1e-10.
Every assert is collective, so a failure on one rank cannot hang the other.
"""

import numpy as np
import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, branch, solve


pytestmark = pytest.mark.mpi

KEYS = ("p0", "p_ext", "length", "bending_energy", "volume", "area", "moment_of_inertia")


def _agree(a, b, tol=1e-10):
    scalars = all(abs(getattr(a, k) - getattr(b, k)) <= tol * max(1.0, abs(getattr(b, k)))
                  for k in KEYS)
    profile = all(np.allclose(a.profile[k], b.profile[k], rtol=0, atol=tol)
                  for k in ("s", "r", "z", "psi", "kappa"))
    return scalars and profile and a.converged and b.converged


def test_runs_on_two_ranks():
    assert MPI.COMM_WORLD.size == 2, "run the mpi tests with mpirun -n 2"


@pytest.mark.parametrize("scene, guess", [
    (Scene(reduced_volume=0.75), "oblate"),
    (Scene(reduced_volume=0.6, cells=33, degree=3), "prolate"),
    (Scene(reduced_volume=0.75, w=4.0, cells=40), "oblate"),
    (Scene(reduced_volume=0.75, angular_momentum=46.0, w=3.0, cells=40), "oblate"),
    (Scene(reduced_volume=0.75, p_ext=-9.45, w=4.0, cells=40), "oblate"),
    (Scene(reduced_volume=0.67, w=1.0, c_kappa=0.0, cells=40), "oblate"),
])
def test_solve_matches_serial(scene, guess):
    par = solve(scene, guess, comm=MPI.COMM_WORLD)
    ser = solve(scene, guess, comm=MPI.COMM_SELF)
    assert_collective(par.ranks == MPI.COMM_WORLD.size and ser.ranks == 1)
    assert_collective(_agree(par, ser), msg=f"{par.summary()} vs {ser.summary()}")


def test_branch_matches_serial():
    args = (Scene(cells=64), "reduced_volume", 0.95, 0.75, 0.1)
    par = branch(*args, guess="oblate", comm=MPI.COMM_WORLD)
    ser = branch(*args, guess="oblate", comm=MPI.COMM_SELF)
    ok = par.completed and ser.completed and len(par.points) == len(ser.points) == 3
    assert_collective(ok and all(_agree(a, b) for a, b in zip(par.points, ser.points)))


def test_sweep_spread_over_ranks_matches_serial():
    """Each rank solves its share of w on its own communicator; the result is the same."""
    from fenics_membrane.studies.sweep import sweep
    sc = Scene(cells=48, degree=3)
    par = sweep(sc, [0.0, 2.0, 4.0], [0.9, 0.8], "oblate", comm=MPI.COMM_WORLD)
    ser = sweep(sc, [0.0, 2.0, 4.0], [0.9, 0.8], "oblate", comm=MPI.COMM_SELF)
    ok = all(a is not None and b is not None and _agree(a, b)
             for ra, rb in zip(par["points"], ser["points"]) for a, b in zip(ra, rb))
    assert_collective(ok and len(par["points"]) == 3)


def test_arclength_in_any_parameter_is_the_same_on_two_ranks():
    """The continuation module's own corrector (two Jacobian solves per step, the problem's
    inner product) on the mesh split over two ranks = alone on one: a branch in c_kappa at
    a given J, where derivative() has a form part and no border part."""
    from fenics_membrane.studies import drivers
    sc = Scene(reduced_volume=0.75, angular_momentum=20.0, w=2.0, cells=24, degree=3)
    ends = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        br = drivers.arclength(sc, "c-kappa", 1.0, 0.5, 0.2, comm=comm, max_points=10)
        ends.append(br)
    a, b = ends
    assert_collective(a.completed and b.completed and len(a.points) == len(b.points),
                      msg="branches differ")
    assert_collective(all(_agree(p, q, 1e-9) for p, q in zip(a.points, b.points)),
                      msg="2 ranks differ from 1")

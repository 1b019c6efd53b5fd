"""Adversarial review, on 2 MPI ranks: mpirun -n 2 ... -m pytest -q -m mpi tests.

The serial defects of tests/test_review.py where ranks could differ or wait for each
other. Every assert is collective.
"""

import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.stability import attach

pytestmark = pytest.mark.mpi


def test_stability_at_c_kappa_4_on_two_ranks():
    """attach at c_kappa = 4, w = 2 on COMM_WORLD equals 4 x the c_kappa = 1, w = 1
    result computed alone on each rank; the sphere is skipped on every rank alike."""
    world = attach(solve(Scene(reduced_volume=0.75, c_kappa=4.0, w=2.0, cells=16),
                         comm=MPI.COMM_WORLD), modes=2, comm=MPI.COMM_WORLD).stability
    alone = attach(solve(Scene(reduced_volume=0.75, c_kappa=1.0, w=1.0, cells=16),
                         comm=MPI.COMM_SELF), modes=2, comm=MPI.COMM_SELF).stability
    ok = world is not None and alone is not None
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            a, b = alone[fixed][m], world[fixed][m]
            ok = ok and a["index"] == b["index"] and all(
                abs(y - 4 * x) < 1e-6 * abs(4 * x) for x, y in zip(a["eigenvalues"], b["eigenvalues"]))
    assert_collective(ok, msg=f"{world} against 4 x {alone}")
    sphere = attach(solve(Scene(reduced_volume=1.0, cells=16), comm=MPI.COMM_WORLD), modes=1,
                    comm=MPI.COMM_WORLD)
    assert_collective(sphere.converged and sphere.stability is None
                      and not any("did not converge" in n for n in sphere.notes), msg=sphere.notes)

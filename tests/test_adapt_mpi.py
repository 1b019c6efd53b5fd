"""Adaptive meshes on two ranks (mpirun -n 2 ... -m pytest -m mpi): the same meshes and
answer as alone on one rank (fenics_membrane/adapt.py decides from gathered profiles)."""

import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.adapt import adapt

pytestmark = pytest.mark.mpi


def test_adapt_on_two_ranks_equals_one():
    scene = Scene(reduced_volume=0.75, w=2.0, cells=8, degree=4)
    both = adapt(scene, "oblate", tol=1e-10, comm=MPI.COMM_WORLD)
    alone = adapt(scene, "oblate", tol=1e-10, comm=MPI.COMM_SELF)
    steps = lambda r: [s["cells"] for s in r.error_estimate["adapt"]["steps"]]  # noqa: E731
    assert_collective(both.converged and alone.converged and both.ranks == 2)
    assert_collective(steps(both) == steps(alone) and both.cells == alone.cells)
    assert_collective(abs(both.p0 - alone.p0) < 1e-10 * abs(alone.p0)
                      and abs(both.p_ext - alone.p_ext) < 1e-10 * abs(alone.p_ext))

"""H12: discover's passes on 2 ranks (deflation._spread), against the serial search.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi \\
        tests/test_h12_passes_mpi.py
"""

import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, deflation

pytestmark = pytest.mark.mpi
comm = MPI.COMM_WORLD


@pytest.fixture(scope="module")
def scene():
    """Vhat = 0.6, w = 0, P4/16, named starts: 7 solutions from the starts, and the fold
    pass adds two sand watches (serially, after them)."""
    sc = Scene(reduced_volume=0.6, cells=16, degree=4)
    starts = deflation.default_guesses(sc)
    alone = deflation.discover(sc, starts, comm=MPI.COMM_SELF, passes=())
    return sc, starts, alone


def same(a, b):
    return len(a) == len(b) and all(deflation.same_solution(x, y) for x, y in zip(a, b))


def test_starts_only_on_two_ranks_is_the_serial_search(scene):
    sc, starts, alone = scene
    spread = deflation.discover(sc, starts, comm=comm, passes=())
    assert_collective(len(alone) == 7 and same(spread, alone), comm,
                      f"{[r.p0 for r in spread]} against {[r.p0 for r in alone]}")
    assert_collective(all("from the start '" in r.notes[0] for r in spread), comm)
    # the same on every rank
    assert_collective(comm.allgather([r.p0 for r in spread])[0] == [r.p0 for r in spread], comm)


def test_on_two_ranks_the_passes_only_add_after_the_starts(scene):
    """As serially (tests/test_discover.py): the first solutions are the starts' alone, in
    order, the passes' after them; so max_solutions cuts the passes' first."""
    sc, starts, alone = scene
    spread = deflation.discover(sc, starts, comm=comm, passes=("fold",))
    ok = len(spread) > len(alone) and same(spread[:len(alone)], alone)
    assert_collective(ok, comm, f"{[r.p0 for r in spread]} against {[r.p0 for r in alone]}")


def test_on_two_ranks_max_solutions_keeps_the_starts_solutions_first(scene):
    """Serially, max_solutions = 7 here is the 7 from the starts (the fold pass never runs);
    on 2 ranks each rank finds fewer, runs the fold pass, and the merged list is cut."""
    sc, starts, alone = scene
    serial = deflation.discover(sc, starts, comm=MPI.COMM_SELF, max_solutions=7)
    spread = deflation.discover(sc, starts, comm=comm, max_solutions=7)
    assert_collective(same(serial, alone) and same(spread, serial), comm,
                      f"{[r.p0 for r in spread]} against {[r.p0 for r in serial]}")

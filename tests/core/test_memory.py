"""Memory stays bounded over many solves and searches: every Newton solve collects PETSc's
garbage (compat.collect_garbage), since petsc4py 3.18 (Debian 12) destroys a dropped PETSc
object only at PETSc.garbage_cleanup. Without it every copied state stays: discover grows by
60 MB a start (19 GB at w = 0, Vhat = 0.6, where the machine swaps)."""

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.studies import discover
from fenics_membrane.algorithms import deflation
from fenics_membrane.geometry import guesses
from fenics_membrane.core.solver import ShapeSolver


def _rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def _growth(step, rounds=20):
    step()  # first use: caches, factorisations
    before = _rss_mb()
    for _ in range(rounds):
        step()
    return _rss_mb() - before


def test_copies_of_the_state_are_freed_by_the_next_solve():
    solver = ShapeSolver(Scene(reduced_volume=0.8), MPI.COMM_SELF)
    solver.set_guess(guesses.make("oblate", solver.scene))
    assert solver.solve()[0]

    def step():  # 400 dropped copies (14 KB each at 256 P2 cells), then a solve
        for _ in range(400):
            solver.state()
        assert solver.solve()[0]

    grown = _growth(step)  # 20 rounds: 110 MB if the copies stayed
    assert grown < 10, f"{grown:.0f} MB"


def test_deflated_searches_run_in_bounded_memory():
    sc = Scene(reduced_volume=0.6)
    solver = ShapeSolver(sc, MPI.COMM_SELF)
    starts = discover.default_guesses(sc)[:6]

    def step():  # fresh deflation from six starts: hundreds of dropped vectors
        deflation.search(solver, deflation.Deflation(solver), starts, 2, 40,
                         lambda res, X, label: True, plain=True)

    grown = _growth(step, rounds=5)
    assert grown < 20, f"{grown:.0f} MB"

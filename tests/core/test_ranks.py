"""Which ranks solve (fenics_membrane/core/ranks.py): below the crossover a solver on two ranks
holds the whole problem on every rank (MPI_COMM_SELF, ranks.work_comm); its Newton solve runs
on rank 0, the other rank waits and takes rank 0's answer. The crossover counts the unknowns
a solver holds (solver.unknowns).

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi \\
        tests/core/test_ranks.py

conftest turns the crossover off for the rest of the MPI suite (which tests the
distributed solve); here it is the default, or set by -membrane_serial_below.
"""

import numpy as np
import pytest
from conftest import assert_collective
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, ShapeSolver, branch, solve
from fenics_membrane.core.ranks import SERIAL_BELOW
from fenics_membrane.core.solver import unknowns


OPTION = "membrane_serial_below"

FIELDS = ("s", "r", "z", "psi", "kappa")


@pytest.fixture
def crossover():
    """The options database without conftest's setting; set(n) gives the crossover n."""
    opts = PETSc.Options()
    before = opts.getString(OPTION) if opts.hasName(OPTION) else None
    opts.delValue(OPTION)
    yield lambda n: opts.setValue(OPTION, n)
    opts.delValue(OPTION)
    if before is not None:
        opts.setValue(OPTION, before)
        opts.getString(OPTION)  # read, so that PETSc does not list it as unused at the end


def _identical(a, b):
    """The same numbers to the last bit: p0, p_ext, L, the energy and the profile."""
    return (a.converged and b.converged and (a.p0, a.p_ext, a.length, a.bending_energy)
            == (b.p0, b.p_ext, b.length, b.bending_energy)
            and all(np.array_equal(a.profile[k], b.profile[k]) for k in FIELDS))


def _same_on_every_rank(mine):
    return all(t == mine for t in MPI.COMM_WORLD.allgather(mine))


@pytest.mark.parametrize("extra", [{}, dict(cells=32, degree=4),
                                   dict(cells=16, reduced_area_difference=1.1),
                                   dict(cells=16, reduced_area_difference=1.1, alpha=2.0)])
def test_unknowns_is_the_solvers_size(extra):
    """solver.unknowns (which decides, before any solver exists, whether a solve on several
    ranks runs on rank 0 alone) counts what a solver holds: three P_k fields and the reals."""
    from fenics_membrane.core.solver import unknowns
    sc = Scene(reduced_volume=0.75, **extra)
    assert unknowns(sc) == ShapeSolver(sc, MPI.COMM_SELF).n_global


@pytest.mark.mpi
@pytest.mark.parametrize("scene, guess", [
    (Scene(reduced_volume=0.75), "oblate"),  # the CLI's default mesh, P2/256
    (Scene(reduced_volume=0.6, cells=32, degree=4), "prolate"),
    (Scene(reduced_volume=0.75, w=4.0, reduced_area_difference=1.05, alpha=1.4, cells=64),
     "oblate"),
])
def test_small_solve_is_one_ranks_solve(crossover, scene, guess):
    """At the default crossover a small scene on two ranks is solved as on one, to the bit,
    and both ranks hold the same answer."""
    assert unknowns(scene) < SERIAL_BELOW
    par = solve(scene, guess, comm=MPI.COMM_WORLD)
    ser = solve(scene, guess, comm=MPI.COMM_SELF)
    assert_collective(par.serial and par.ranks == 2 and not ser.serial and ser.ranks == 1)
    assert_collective(_identical(par, ser), msg=f"{par.summary()} vs {ser.summary()}")
    assert_collective(_same_on_every_rank(
        (par.p0, par.p_ext, par.newton_iterations, par.reason, par.converged)))


@pytest.mark.mpi
def test_the_crossover_is_the_number_of_unknowns(crossover):
    """-membrane_serial_below n: serial exactly when the unknowns are fewer than n;
    the distributed solve gives the same answer to round-off."""
    sc = Scene(reduced_volume=0.75, cells=64)
    n = unknowns(sc)
    got = []
    for below in (n, n + 1, 0):
        crossover(below)
        s = ShapeSolver(sc, MPI.COMM_WORLD)
        got.append((s.serial, s.n_global))
    assert_collective(got == [(False, n), (True, n), (False, n)], msg=str(got))
    crossover(n)
    par = solve(sc, "oblate", comm=MPI.COMM_WORLD)
    crossover(n + 1)
    red = solve(sc, "oblate", comm=MPI.COMM_WORLD)
    ok = not par.serial and red.serial and abs(par.p0 - red.p0) <= 1e-10 * abs(red.p0)
    assert_collective(ok and all(np.allclose(par.profile[k], red.profile[k], rtol=0, atol=1e-10)
                                 for k in FIELDS))


@pytest.mark.mpi
def test_serial_branch_with_stability_is_one_ranks(crossover):
    """A branch (natural continuation) and its stability indices on two ranks, below the
    crossover, are one rank's to the bit."""
    from fenics_membrane.studies import spectra
    out = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        br = branch(Scene(cells=48, degree=3), "reduced_volume", 0.9, 0.7, 0.1, guess="oblate",
                    comm=comm)
        spectra.attach(br, modes=2, comm=comm)
        out.append(br)
    par, ser = out
    ok = par.completed and ser.completed and len(par.points) == len(ser.points) == 3
    ok = ok and all(_identical(a, b) and a.stability == b.stability
                    for a, b in zip(par.points, ser.points))
    assert_collective(ok and all(p.serial for p in par.points))


@pytest.mark.mpi
def test_a_failing_serial_solve_raises_on_every_rank(crossover):
    """An error in rank 0's solve reaches the waiting rank too (it would wait for ever), and
    a new solver then solves."""
    from fenics_membrane.studies.drivers import initial_guess
    sc = Scene(reduced_volume=0.75, cells=32)
    s = ShapeSolver(sc, MPI.COMM_WORLD)
    s.set_guess(initial_guess(sc, "oblate"))
    if MPI.COMM_WORLD.rank == 0:
        s.snes.setFunction(lambda *args: 1 / 0, s.Fvec)
    try:
        s.solve()
        raised = False
    except (PETSc.Error, RuntimeError, ZeroDivisionError):
        raised = True
    assert_collective(raised, msg="a rank did not raise")
    # a new solver is sound (the failed one is not reused: PETSc 3.22 leaves its state
    # vector locked on rank 0)
    s = ShapeSolver(sc, MPI.COMM_WORLD)
    s.set_guess(initial_guess(sc, "oblate"))
    ok = s.solve()[0]
    assert_collective(ok and _same_on_every_rank((s.reals["p0"], s.reals["p_ext"])))

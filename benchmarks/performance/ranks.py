"""Two ranks against one at small meshes, measured side by side in one run.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 benchmarks/performance/ranks.py
        [--repeats 40] [--cells 256,384,512,768,1024,4096]      # about 2 minutes

This machine's host is noisy: a solve at the default mesh takes 11 ms or 19 ms for minutes
at a time, whatever runs here, so separate runs of one and two ranks (cost.py --ranks-only)
compare different states of the host. Here one process pair does all three, one after the
other in each repeat (their order rotating), each a new solver from the oblate spheroid as
the CLI does, so the host's state is the same for the three of a repeat:

  one rank     rank 0 solves alone (a solver on MPI_COMM_SELF) while rank 1 sleeps;
  serial       a solver on both ranks below the crossover: the problem whole on each rank,
               its Newton solve on rank 0, rank 1 waits and takes the answer
               (-membrane_serial_below 1000000000);
  distributed  the mesh shared by the two ranks (-membrane_serial_below 0);

and the default picks one of the last two by the size (fenics_membrane.core.ranks.SERIAL_BELOW).
Prints the median wall time of each (the solve; the set-up, a new solver and its guess,
apart), the median over the repeats of each repeat's ratio to one rank, and how often
two ranks were not slower.
"""

import argparse
import pathlib
import statistics
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent.parent))

from mpi4py import MPI  # noqa: E402
from petsc4py import PETSc  # noqa: E402

from fenics_membrane import Scene, ShapeSolver  # noqa: E402
from fenics_membrane.studies.drivers import initial_guess  # noqa: E402
from fenics_membrane.core.ranks import IDLE_SECONDS, SERIAL_BELOW  # noqa: E402
from fenics_membrane.core.solver import unknowns  # noqa: E402

MODES = ("one rank", "serial", "distributed")
CROSSOVER = {"serial": 10**9, "distributed": 0}
OPTION = "membrane_serial_below"


def idle(comm):
    """Wait for the other rank without spinning (a busy MPI wait would take a core)."""
    req = comm.Ibarrier()
    while not req.Test():
        time.sleep(IDLE_SECONDS)


def timed(sc, mode, comm):
    """(set-up, solve) wall seconds of one new solver in `mode`."""
    opts = PETSc.Options()
    if mode in CROSSOVER:
        opts.setValue(OPTION, CROSSOVER[mode])
    comm.Barrier()
    setup = solve = 0.0
    alone = mode == "one rank"
    if not alone or comm.rank == 0:
        t = time.perf_counter()
        s = ShapeSolver(sc, MPI.COMM_SELF if alone else comm)
        s.set_guess(initial_guess(sc, "oblate"))
        setup = time.perf_counter() - t
    comm.Barrier()  # the solves start together
    if not alone or comm.rank == 0:
        t = time.perf_counter()
        ok = s.solve()[0]
        solve = time.perf_counter() - t
        if not ok:
            raise RuntimeError(f"{mode}, {sc.cells} cells: not converged")
    if alone:
        idle(comm)
    opts.delValue(OPTION)
    # the set-up: the slower rank's; the solve: rank 0's (the other rank of a serial solve
    # takes the answer up to solver.IDLE_SECONDS later, while rank 0 goes on)
    return comm.allreduce(setup, op=MPI.MAX), comm.bcast(solve, root=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--cells", default="256,384,512,768,1024,4096")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    if comm.size != 2:
        sys.exit("run with mpirun -n 2")
    say = print if comm.rank == 0 else (lambda *a, **k: None)
    say(f"{'cells':>6} {'unknowns':>8} " + " ".join(f"{m:>12}" for m in MODES)
        + f" {'serial/1':>8} {'dist/1':>7} {'default':>12} {'<= 1':>5} {'set-up 1':>9} "
        f"{'set-up 2':>9}")
    for n in (int(c) for c in args.cells.split(",")):
        sc = Scene(reduced_volume=0.75, cells=n)
        for mode in MODES:  # the forms compiled, the caches warm
            timed(sc, mode, comm)
        rows = []
        for i in range(args.repeats):
            order = MODES[i % 3:] + MODES[:i % 3]
            rows.append({m: timed(sc, m, comm) for m in order})
        med = {m: statistics.median(r[m][1] for r in rows) for m in MODES}
        ratio = {m: statistics.median(r[m][1] / r["one rank"][1] for r in rows) for m in MODES}
        setup = {m: statistics.median(r[m][0] for r in rows) for m in MODES}
        default = "serial" if unknowns(sc) < SERIAL_BELOW else "distributed"
        level = sum(r[default][1] <= r["one rank"][1] for r in rows) / len(rows)
        say(f"{n:>6} {unknowns(sc):>8} " + " ".join(f"{med[m] * 1e3:9.2f} ms" for m in MODES)
            + f" {ratio['serial']:8.3f} {ratio['distributed']:7.3f} {default:>12} {level:5.0%} "
            f"{setup['one rank'] * 1e3:6.1f} ms {setup[default] * 1e3:6.1f} ms", flush=True)
    say(f"(median over {args.repeats} repeats; serial/1, dist/1: the median of each repeat's "
        "ratio to one rank; default: what two ranks do at that size; <= 1: the share of "
        "repeats where the default was not slower than one rank; set-up 2: the default's)")


if __name__ == "__main__":
    main()

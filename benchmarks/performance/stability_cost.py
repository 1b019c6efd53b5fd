"""The cost of stability: m = 0..4 at fixed w and fixed J, against the solve, at the default
mesh (P2, 256 cells).

    /usr/bin/python3 benchmarks/performance/stability_cost.py [--cells 256] [--degree 2] [--modes 4]

For each scene: the CPU time (time.process_time) of the Newton solve from a nearby
solution, of building the Stability object (forms compiled beforehand, so JIT is not
counted) and of fenics_membrane.algorithms.stability.stability (assembly, one MUMPS LDL^T per mode
and per energy for the index, the inertia counts that place SLEPc's shift, and SLEPc's
shift-and-invert for the lowest 4 eigenvalues), then the indices it found.
"""

import argparse
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))

from mpi4py import MPI  # noqa: E402

from fenics_membrane import Scene, ShapeSolver, branch, solve  # noqa: E402
from fenics_membrane.algorithms.stability import Stability, stability  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--cells", type=int, default=256)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--modes", type=int, default=4)
args = parser.parse_args()
comm = MPI.COMM_WORLD


def fig5_start():
    """Fig. 5's dumbbell at Vhat = 0.48, w = 4 by the demo's route (P4, 32 cells)."""
    coarse = Scene(cells=32, degree=4)
    rest = branch(coarse, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate", comm=comm)
    return branch(coarse.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1],
                  comm=comm).points[-1]


mesh = dict(cells=args.cells, degree=args.degree)
scenes = [("oblate, w = 0, Vhat = 0.75", Scene(reduced_volume=0.75, **mesh), "oblate"),
          ("prolate, w = 0, Vhat = 0.75", Scene(reduced_volume=0.75, **mesh), "prolate"),
          ("oblate, w = 4, Vhat = 0.75", Scene(reduced_volume=0.75, w=4.0, **mesh), "oblate"),
          ("Fig. 5 dumbbell, w = 4, Vhat = 0.48", Scene(reduced_volume=0.48, w=4.0, **mesh),
           fig5_start())]
if comm.rank == 0:
    print(f"P{args.degree}, {args.cells} cells, modes m = 0..{args.modes}, {comm.size} rank(s); "
          f"CPU seconds (rank 0)")
    print(f"{'scene':38s} {'solve':>7s} {'its':>4s} {'build':>7s} {'stability':>10s} {'ratio':>6s}"
          f"  index fixed w | fixed J (m = 0..{args.modes})")
for name, scene, guess in scenes:
    s = ShapeSolver(scene, comm)
    warm = solve(scene, guess=guess, solver=s, comm=comm)  # compiles, and a nearby solution
    Stability(s)  # compiles the second-variation forms
    s.set_parameters(scene.with_(reduced_volume=scene.reduced_volume + 1e-3))
    solve(s.scene, guess=warm, solver=s, comm=comm)
    s.set_parameters(scene)  # the timed solve: from the solution at Vhat + 1e-3
    t0 = time.process_time()
    conv, reason, its, _ = s.solve()
    t_solve = time.process_time() - t0
    t0 = time.process_time()
    st = Stability(s)
    t_build = time.process_time() - t0
    t0 = time.process_time()
    out, inertia = stability(s, args.modes, 4, st=st)
    t_stab = time.process_time() - t0
    idx = {f: ",".join(str(out["fixed_" + f][str(m)]["index"]) for m in out["modes"])
           for f in "wJ"}
    if comm.rank == 0:
        print(f"{name:38s} {t_solve:7.3f} {its:4d} {t_build:7.3f} {t_stab:10.3f} "
              f"{t_stab / t_solve:6.1f}  {idx['w']} | {idx['J']}"
              + ("" if conv else f"  (solve: {reason})"))

"""Start-up of a warm command-line solve, and where its time goes.

    /usr/bin/python3 benchmarks/performance/startup.py [--repeats 7]

Runs `/usr/bin/python3 -m fenics_membrane solve --reduced-volume 0.75` (forms already
in the cache) and prints its wall time (min and median of the repeats), then the same
steps timed inside one process: MPI_Init, the imports of ufl/ffcx, dolfinx, petsc4py
and the project, the ShapeSolver's mesh, forms (JIT cache look-ups), layout and SNES,
the solve and the result. Run it on a quiet machine: the target is 0.6 s.
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
CLI = [sys.executable, "-m", "fenics_membrane", "solve", "--reduced-volume", "0.75"]

STEPS = r"""
import time, sys
t = [("start", time.perf_counter())]
def mark(name): t.append((name, time.perf_counter()))
sys.path.insert(0, {root!r})
import numpy; mark("numpy")
import fenics_membrane.core.startup as startup; mark("fenics_membrane.core.startup")
startup.init_mpi(); mark("MPI_Init (mpi4py.MPI)")
startup.import_fenics(); mark("ufl, ffcx")
import petsc4py.PETSc; mark("petsc4py.PETSc")
import dolfinx, dolfinx.fem.petsc; mark("dolfinx")
from fenics_membrane import cli; from fenics_membrane.studies import drivers; mark("cli, drivers, solver")
from fenics_membrane.core.solver import ShapeSolver
from fenics_membrane import Scene
from mpi4py import MPI
sc = Scene(reduced_volume=0.75)
s = ShapeSolver.__new__(ShapeSolver)
orig = {{k: getattr(ShapeSolver, k) for k in ("_build_forms", "_build_layout", "_build_snes")}}
for k, f in orig.items():
    setattr(ShapeSolver, k, (lambda f, k: lambda self, *a: (f(self, *a), mark("ShapeSolver." + k)))(f, k))
ShapeSolver.__init__(s, sc, MPI.COMM_WORLD); mark("ShapeSolver (rest)")
res = drivers.solve(sc, "oblate", solver=s); mark("solve and result")
print(res.summary()); mark("summary")
for (a, ta), (b, tb) in zip(t, t[1:]):
    print(f"STEP {{b}} {{tb - ta:.4f}}")
print(f"STEP total {{t[-1][1] - t[0][1]:.4f}}")
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    env = dict(os.environ)
    env.pop("OMPI_MCA_btl", None)
    subprocess.run(CLI, cwd=ROOT, capture_output=True, env=env)  # warm the form cache
    walls = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        p = subprocess.run(CLI, cwd=ROOT, capture_output=True, text=True, env=env)
        walls.append(time.perf_counter() - t0)
    print(p.stdout.strip())
    print(f"warm CLI solve, wall seconds: min {min(walls):.3f}, median "
          f"{statistics.median(walls):.3f} over {args.repeats} runs (target < 0.6 s, quiet machine)")
    steps = {}
    for _ in range(3):
        out = subprocess.run([sys.executable, "-c", STEPS.format(root=str(ROOT))], cwd=ROOT,
                             capture_output=True, text=True, env=env).stdout
        for line in out.splitlines():
            if line.startswith("STEP "):
                name, sec = line[5:].rsplit(" ", 1)
                steps.setdefault(name, []).append(float(sec))
    print("breakdown inside one process (min of 3 runs, seconds; interpreter start-up not included):")
    for name, secs in steps.items():
        print(f"  {name:40s} {min(secs):.4f}")


if __name__ == "__main__":
    main()

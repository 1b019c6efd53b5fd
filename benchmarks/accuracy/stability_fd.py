"""The second variation (fenics_membrane/algorithms/stability.py) against finite differences of the
3D surface's Lagrangian (tests/test_stability_fd.py), on more shapes and meshes.

    /usr/bin/python3 benchmarks/accuracy/stability_fd.py [--cells 32,64,128] [--modes 3] [--no-dumbbell]

For each shape (Vhat = 0.75: oblate and prolate at w = 0 and w = 2; Fig. 5's dumbbell,
w = 4, Vhat = 0.48, by the demo's route), each mesh (P4) and m = 0..M, at fixed w and
(rotating) fixed J: the module's Stability.quadratic_form, the independent value by the
complex-plane central difference (taylor) and by the real second difference Richardson-
extrapolated (richardson), and the relative differences. A difference that falls with the
mesh is the module's discretisation error; the two independent values agree to their own
accuracy (taylor about 1e-11, richardson 1e-8: round-off).

Measured (2026-12-14, m = 0..3, worst over fixed w and J): the difference falls about as h^6,
    Vhat = 0.75 shapes: 1.3e-6 (32 cells), 3e-8 (64), 3e-10 (128);
    Fig. 5's dumbbell:  2e-5 (32 cells), 3e-7 (64), 1.5e-8 (128),
and m = 4, 5 the same (--modes 5). 45 s of CPU, the dumbbell's branch included.
"""

import argparse
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))

from mpi4py import MPI  # noqa: E402

from fenics_membrane import Scene, branch  # noqa: E402
from fenics_membrane.references.second_variation_fd import (COEFFICIENTS, Case, lagrangian,  # noqa: E402
                                                            richardson)

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--cells", default="32,64,128")
parser.add_argument("--modes", type=int, default=3)
parser.add_argument("--no-dumbbell", action="store_true")
args = parser.parse_args()
cells = [int(c) for c in args.cells.split(",")]
comm = MPI.COMM_SELF

shapes = [("oblate w=0", "oblate", 0.0, 0.75, (60, 160)),
          ("prolate w=0", "prolate", 0.0, 0.75, (60, 160)),
          ("oblate w=2", "oblate", 2.0, 0.75, (60, 160)),
          ("prolate w=2", "prolate", 2.0, 0.75, (60, 160))]
if not args.no_dumbbell:
    coarse = Scene(cells=32, degree=4)
    rest = branch(coarse, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate", comm=comm)
    spun = branch(coarse.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1],
                  comm=comm)
    assert rest.completed and spun.completed
    shapes.append(("dumbbell w=4", spun.points[-1], 4.0, 0.48, (110, 240)))

print(f"{'shape':12s} {'cells':>5s} {'m':>2s} {'fixed':>5s} {'module':>18s} {'taylor':>18s} "
      f"{'rel diff':>9s} {'richardson':>18s} {'rel diff':>9s}")
for name, guess, w, vhat, fit in shapes:
    for n in cells:
        t0 = time.process_time()
        case = Case(guess, w, cells=n, vhat=vhat, fit=fit)
        for m in range(args.modes + 1):
            coef = COEFFICIENTS[m % 4]
            for fixed in ("w", "J") if w else ("w",):
                q, fd = case.second_variation(m, coef, fixed)
                u = case.set_u(m, coef)
                fr = richardson(lambda e, case=case, u=u, m=m, fixed=fixed: lagrangian(
                    case.P, u, m, e, case.reals, fixed, I0=case.I0), 2)
                print(f"{name:12s} {n:5d} {m:2d} {fixed:>5s} {q:18.12g} {fd:18.12g} "
                      f"{abs(q - fd) / abs(fd):9.1e} {fr:18.12g} {abs(q - fr) / abs(fr):9.1e}")
        print(f"{name:12s} {n:5d}: kappa of the fit against the solver's {case.kappa_misfit:.1e}, "
              f"CPU {time.process_time() - t0:.1f} s")
        sys.stdout.flush()

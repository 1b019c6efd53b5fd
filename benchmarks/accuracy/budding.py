"""The neck condition of the SC model's budding limit shapes, at several c0.

For each c0: the pear at Vhat = 0.85 (the sphere plus P2, P3, P4 modes at c0 = 3, then
carried to c0 by solves in steps of c0), pseudo-arclength in Vhat up through the fold and
down the budding branch until the mesh stops resolving the neck (the first point that is
not converged ends it), as demos/demo_budding.py does at c0 = 3. Printed per c0: the fold,
the narrowest neck reached, the residual 1/R1 + 1/R2 - c0 there (R_i = 2 / kappa at the
poles), its order in the neck radius over necks below 0.05, and the residual and p0 +
c0^2/2 extrapolated to a closed neck (a quadratic in the neck radius). The other form,
1/R1 + 1/R2 = c0/2, would leave c0/2 in the residual's column.

    PYTHONPATH=. /usr/bin/python3 benchmarks/accuracy/budding.py --cells 256 --c0 2.9 3 3.5 4
"""

import argparse
import time

import numpy as np
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.drivers import arclength

COMM = MPI.COMM_SELF


class Unresolved(Exception):
    """The first point that did not converge (the closure check fails at a narrow neck)."""


def budding(c0, cells, degree):
    scene = Scene(reduced_volume=0.85, c0=c0, cells=cells, degree=degree)
    coarse = Scene(reduced_volume=0.85, c0=3.0, cells=128, degree=4)
    pear = solve(coarse, guesses.sphere_harmonics({2: 0.3, 3: 0.3, 4: 0.1}, coarse.area), comm=COMM)
    for c in np.linspace(3.0, c0, 11)[1:]:
        pear = solve(coarse.with_(c0=float(c)), pear, comm=COMM)
    pear = solve(scene, pear, comm=COMM)
    points = []

    def keep(i, n, res):
        if not res.converged:
            raise Unresolved
        points.append(res)

    try:
        arclength(scene, "reduced_volume", 0.85, 0.99, 0.005, guess=pear, bounds=(0.6, 0.97),
                  max_points=400, progress=keep, comm=COMM)
    except Unresolved:
        pass
    top = int(np.argmax([p.reduced_volume for p in points]))
    return points[top:]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=256)
    parser.add_argument("--degree", type=int, default=4)
    parser.add_argument("--c0", type=float, nargs="+", default=[2.9, 3.0, 3.5, 4.0])
    args = parser.parse_args()
    print(f"P{args.degree}, {args.cells} cells")
    print(f"{'c0':>5} {'fold Vhat':>9} {'neck':>8} {'residual':>9} {'order':>6} "
          f"{'closed':>8} {'p0+c0^2/2 closed':>17} {'cpu s':>6}")
    for c0 in args.c0:
        t = time.process_time()
        pts = budding(c0, args.cells, args.degree)
        neck = np.array([min(n["r"] for n in p.necks) for p in pts])
        res = np.array([(p.profile["kappa"][0] + p.profile["kappa"][-1]) / 2 - c0 for p in pts])
        gap = np.array([p.p0 + c0**2 / 2 for p in pts])
        small = neck < 0.05
        order = np.polyfit(np.log(neck[small]), np.log(res[small]), 1)[0]
        closed = np.polyfit(neck[small], res[small], 2)[-1]
        gap0 = np.polyfit(neck[small], gap[small], 2)[-1]
        print(f"{c0:5.2f} {pts[0].reduced_volume:9.4f} {neck[-1]:8.4f} {res[-1]:9.4f} "
              f"{order:6.3f} {closed:8.4f} {gap0:17.4f} {time.process_time() - t:6.0f}", flush=True)


if __name__ == "__main__":
    main()

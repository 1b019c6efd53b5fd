"""Where the up-down symmetric prolate branch at w = 0 loses stability to pear shapes
(fenics_membrane/studies/bifurcation.py), against the spontaneous curvature c0 (units 1/R, R =
sqrt(A / 4 pi); energy c_kappa/2 int (kappa - c0)^2 dA, kappa = 2/R on a sphere; the
neck condition of this convention is 1/R1 + 1/R2 = c0, docs/models.md).

    /usr/bin/python3 benchmarks/accuracy/pear.py [--cells 32 64] [--c0 0 1 1.5 2 2.2 2.5 3 3.5 4]

For each c0 and mesh (P4): the prolate branch by arclength from Vhat = 0.99 toward 0.5
(ds 0.005, at most 0.01) up to its first fold; along it the lowest m = 0 eigenvalues at
fixed w with their parity under z -> -z (bifurcation.parity_spectrum: an odd eigenvector
is a pear direction, an even one a fold's); the m = 0 index changes before the fold
(bifurcation.branch_points: the pitchfork located to 1e-8 in Vhat); at a pitchfork the
switched pair (bifurcation.switch: its side, asymmetry, mirror images) and the pear branch
followed by arclength to its fold. Last, the BC and ADE models (c0 = 0) through the
c0 = 2.5 pitchfork shape, whose pitchfork must be the same (odd modes leave A, V and M
unchanged, so the three models' odd spectra agree there). CPU seconds per row.
"""

import argparse
import math
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))

from mpi4py import MPI  # noqa: E402

from fenics_membrane import Scene, branch, solve  # noqa: E402
from fenics_membrane.studies import bifurcation as bif  # noqa: E402
from fenics_membrane.core.solver import ShapeSolver  # noqa: E402
from fenics_membrane.algorithms.stability import Stability  # noqa: E402
from fenics_membrane.studies.transitions import prolate_to_fold  # noqa: E402

C = MPI.COMM_SELF
parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--cells", type=int, nargs="+", default=[32, 64])
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--c0", type=float, nargs="+", default=[0, 1, 1.5, 2, 2.2, 2.5, 3, 3.5, 4])
args = parser.parse_args()


def spectra(scene, points):
    """(Vhat, lowest odd, lowest even m = 0 eigenvalue, all parities clean) per point."""
    solver, st, out = ShapeSolver(scene, C), None, []
    for p in points:
        res = solve(scene.with_(reduced_volume=p.reduced_volume), p, comm=C, solver=solver)
        assert res.converged, (p.reduced_volume, res.reason)
        st = st or Stability(solver)
        st.update()
        sp = bif.parity_spectrum(st, 4)
        odd = [x for x, q in sp if q == "odd"]
        even = [x for x, q in sp if q == "even"]
        out.append((p.reduced_volume, min(odd) if odd else math.nan,
                    min(even) if even else math.nan, all(q != "none" for _, q in sp)))
    return out


table = {}
print(f"{'c0 R':>5s} {'mesh':>6s} {'fold':>10s} {'min odd eig':>12s} {'at Vhat':>8s} "
      f"{'parities':>8s} {'pitchfork Vhat':>15s} {'pear side':>9s} {'asym':>6s} {'pear fold':>10s} "
      f"{'CPU s':>6s}")
for c0 in args.c0:
    for cells in args.cells:
        t0 = time.process_time()
        scene = Scene(c0=c0, cells=cells, degree=args.degree)
        br, fold = prolate_to_fold(scene, C)
        sp = spectra(scene, br.points)
        v, odd = min(((x[0], x[1]) for x in sp), key=lambda x: x[1])
        clean = all(x[3] for x in sp)
        events = [e for e in bif.branch_points(br, scene=scene, comm=C)
                  if e["kind"] == "pitchfork"]
        vstar = side = asym = pear_fold = None
        if events:
            e = events[0]
            vstar = e["value"]
            side, pair = bif.switch(scene, e, comm=C)
            asym = bif.asymmetry(pair[0])
            stop = 0.995 if side > 0 else 0.5
            pear = bif.follow(scene, side, pair[:1], stop, ds=0.005, comm=C, max_points=80,
                              max_ds=0.01)[0]
            pear_fold = pear.folds[0]["reduced_volume"] if pear.folds else None
        table[c0, cells] = vstar
        fmt = lambda x, f: "-" if x is None else format(x, f)  # noqa: E731
        print(f"{c0:5.2f} P{args.degree}/{cells:<3d} {fmt(fold, '.6f'):>10s} {odd:12.4f} {v:8.4f} "
              f"{'clean' if clean else 'MIXED':>8s} {fmt(vstar, '.9f'):>15s} "
              f"{fmt(side, '+d'):>9s} {fmt(asym, '.3f'):>6s} {fmt(pear_fold, '.6f'):>10s} "
              f"{time.process_time() - t0:6.1f}", flush=True)
    found = [table[c0, n] for n in args.cells if table[c0, n] is not None]
    if len(found) >= 2:
        print(f"      c0 R = {c0}: pitchfork Vhat differs by {abs(found[-1] - found[-2]):.1e} "
              f"between the two finest meshes")

# BC and ADE at c0 = 0 through the SC pitchfork shape at c0 = 2.5 (mu = c_kappa c0 there)
t0 = time.process_time()
cells = args.cells[-1]
sc = Scene(c0=2.5, cells=cells, degree=args.degree)
ref = branch(sc, "reduced_volume", 0.98, 0.71, 0.01, guess="prolate", comm=C)
(e,) = [x for x in bif.branch_points(ref, scene=sc, comm=C) if x["kind"] == "pitchfork"]
vstar = e["value"]
shape = solve(sc.with_(reduced_volume=vstar), e["solution"], comm=C)
da = shape.reduced_area_difference
k = 2.0 * math.pi / (4 * sc.area)  # alpha pi c_kappa / (4 A) at alpha = 2
for model, extra in (("BC", dict(reduced_area_difference=da)),
                     ("ADE", dict(reduced_area_difference=da + 2.5 / k / (8 * math.pi * sc.radius),
                                  alpha=2.0))):
    scene = Scene(cells=cells, degree=args.degree, **extra)
    g = shape.guess()
    g["mu"], g["p0"] = 2.5, g["p0"] - 2.5**2 / 2  # the SC shape as a BC / ADE solution
    start = solve(scene.with_(reduced_volume=vstar - 0.01), g, comm=C)
    br = branch(scene, "reduced_volume", None, None, None, guess=start, comm=C,
                values=[vstar - 0.01, vstar - 0.005, vstar + 0.005, vstar + 0.01])
    (x,) = bif.branch_points(br, scene=scene, comm=C)
    side, pair = bif.switch(scene, x, comm=C)
    print(f"{model} (Delta a0 = {extra['reduced_area_difference']:.6f}"
          f"{', alpha = 2' if model == 'ADE' else ''}), P{args.degree}/{cells}: {x['kind']} "
          f"({x['symmetry']}, index {x['index_before']} -> {x['index_after']}) at Vhat = "
          f"{x['value']:.9f}, SC c0 = 2.5: {vstar:.9f} (difference {x['value'] - vstar:.1e}); "
          f"pear side {side:+d}, asymmetry {bif.asymmetry(pair[0]):.3f}")
print(f"BC/ADE: {time.process_time() - t0:.1f} s")

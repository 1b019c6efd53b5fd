"""The branch points of fenics_membrane/studies/bifurcation.py on two meshes, and what switching
from them finds (numbers for docs/stability.md; about a minute on 2 cores).

    /usr/bin/python3 benchmarks/accuracy/branch_points.py [--cells 32 64] [--degree 4]

- w = 4, Fig. 5's dumbbell branch: the pitchfork, and p0, p_ext and F of the asymmetric
  pair at Vhat = 0.60 beside the symmetric dumbbell's (a dense null-vector step gave 11.80);
- w = 0, the oblate branch: the pitchfork near 0.5104, the branch switched from it (the
  stomatocytes) followed by arclength up to its fold.
Every number is printed with the mesh it comes from; CPU seconds per scene.
"""

import argparse
import time

from mpi4py import MPI

from fenics_membrane import Scene, branch, solve
from fenics_membrane.studies import bifurcation as bif

C = MPI.COMM_SELF
parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--cells", type=int, nargs="+", default=[32, 64])
parser.add_argument("--degree", type=int, default=4)
args = parser.parse_args()

for cells in args.cells:
    t0 = time.process_time()
    scene = Scene(cells=cells, degree=args.degree)
    rest = branch(scene, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate", comm=C)
    spun = branch(scene.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1], comm=C)
    w4 = scene.with_(reduced_volume=0.48, w=4.0)
    sym = branch(w4, "reduced_volume", None, None, None, guess=spun.points[-1], comm=C,
                 values=[0.48, 0.53, 0.58, 0.60, 0.61, 0.62, 0.63])
    (bp,) = [e for e in bif.branch_points(sym, scene=w4, comm=C) if e["kind"] == "pitchfork"]
    side, pair = bif.switch(w4, bp, comm=C)
    halves = bif.follow(w4, side, pair, 0.60, ds=0.005, comm=C)
    a, b = (h.points[-1] for h in halves)
    s = [p for p in sym.points if abs(p.reduced_volume - 0.60) < 1e-9][0]
    print(f"P{args.degree}/{cells} w = 4, Fig. 5: pitchfork at Vhat = {bp['value']:.10f}; at 0.60 the "
          f"asymmetric pair: p0 = {a.p0:.10f} ({b.p0:.10f}), p_ext = {a.p_ext:.10f}, F = "
          f"{a.effective_energy:.8f}, asymmetry {bif.asymmetry(a):.5f}; symmetric: p0 = "
          f"{s.p0:.10f}, F = {s.effective_energy:.8f} ({time.process_time() - t0:.1f} s)")

    t0 = time.process_time()
    ob = branch(scene, "reduced_volume", None, None, None, guess="oblate", comm=C,
                values=[0.95, 0.75, 0.6, 0.55, 0.53, 0.51, 0.49])
    (bp,) = bif.branch_points(ob, scene=scene, comm=C)
    side, pair = bif.switch(scene, bp, comm=C)
    sto = bif.follow(scene, side, pair[:1], 0.8, ds=0.01, comm=C, max_points=20,
                     max_ds=0.01)[0]
    fold = bif.branch_points(sto, scene=scene, comm=C)
    at59 = solve(scene.with_(reduced_volume=0.59), guess=min(
        sto.points[:sto.folds[0]["index"]], key=lambda p: abs(p.reduced_volume - 0.59)), comm=C)
    print(f"P{args.degree}/{cells} w = 0, oblate: {bp['kind']} at Vhat = {bp['value']:.10f} "
          f"({bp['symmetry']}); the switched branch ({pair[0].klass}) p0 = {at59.p0:.8f} at "
          f"0.59, " + "; ".join(f"{e['kind']} at {e['value']:.10f} (index {e['index_before']} -> "
                               f"{e['index_after']})" for e in fold)
          + f" ({time.process_time() - t0:.1f} s)")

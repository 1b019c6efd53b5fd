"""How many of the paper's w = 4 branches the diagram finds without a start file.

    PYTHONPATH=. /usr/bin/python3 benchmarks/diagram_w4.py [--cells 96] [--step 0.05]

Runs `diagram` at w = 4 from Vhat 0.95 down to 0.35 (deflated continuation from the named
guesses, fenics_membrane/diagram.py), then for every row of the paper's w = 4 tables
(Figs. 5-9) solves at the row's Vhat from each branch's nearest point and counts the rows
whose p0 matches the printed three digits. Prints the CPU time of each part.
"""

import argparse
import time

from mpi4py import MPI

from fenics_membrane import Scene, api, diagram, paper_tables

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--cells", type=int, default=96)
ap.add_argument("--degree", type=int, default=4)
ap.add_argument("--step", type=float, default=0.05)
ap.add_argument("--search-every", type=int, default=2)
args = ap.parse_args()

C = MPI.COMM_SELF
scene = Scene(w=4.0, cells=args.cells, degree=args.degree)
t0 = time.process_time()
d = diagram.diagram(scene, "reduced_volume", api.grid(0.95, 0.35, args.step), comm=C,
                    search_every=args.search_every)
t1 = time.process_time()
print(f"diagram: {len(d['branches'])} branches, {len(d['folds'])} folds, "
      f"{sum(len(b['points']) for b in d['branches'])} points, {t1 - t0:.0f} s CPU")
for i, b in enumerate(d["branches"]):
    pts = b["points"]
    print(f"  {i:2d} {b['class']:12s} Vhat {pts[0].reduced_volume:.3f}..{pts[-1].reduced_volume:.3f}"
          f"  p0 {pts[0].p0:10.4f}..{pts[-1].p0:10.4f}")

for name in ("fig5_dumbbell_I", "fig6_dumbbell_II", "fig7_sand_watch", "fig8_oblique_I",
             "fig9_oblique_II"):
    t = paper_tables()[name]
    hits = []
    for v, p0 in zip(t["Vhat"], t["p0"]):
        got = None
        for b in d["branches"]:
            near = min(b["points"], key=lambda p: abs(p.reduced_volume - v))
            if abs(near.reduced_volume - v) > 1.5 * args.step or v >= 1:
                continue
            res = api.solve(scene.with_(reduced_volume=v), guess=near, comm=C)
            if res.converged and f"{res.p0:.3g}" == f"{p0:.3g}":
                got = res.p0
                break
        hits.append((v, p0, got))
    n = sum(g is not None for _, _, g in hits)
    print(f"{name}: {n} of {len(hits)} rows found: "
          + ", ".join(f"{v:g}: {p0:g}" + (f" = {g:.5g}" if g is not None else " (missing)")
                      for v, p0, g in hits))
print(f"matching: {time.process_time() - t1:.0f} s CPU")

# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Rotating shapes at w = 4: many solutions at one reduced volume (Figs. 7 and 8)
#
# The paper found its w = 4 branches by trying initial guesses. Here deflation does
# the search: at Vhat = 0.85, Newton is run from spheroids, from the sphere perturbed
# by Legendre modes P2, P3, P4 and from generic families (bead chains, waves and
# ripples of the tangent angle: fenics_membrane/geometry/guesses.py), and after each solution
# that solution is deflated (Farrell, Birkisson and Funke 2015), so that Newton from
# the same start finds another one; then Newton runs again from the unstable eigenmodes of
# each solution, from the resting shapes spun up to w = 4, and from across folds in Vhat.
# discover's rotation pass (a search at w = 8, for the bead chains whose necks rotation
# opens at Vhat = 0.48) is left out: at 0.85 it finds nothing new and takes nearly half
# of the time. Two of the solutions, continued in Vhat, are the paper's sand
# watch (Fig. 7) and first oblique branch (Fig. 8); their tables are printed beside
# the paper's. Each shape carries its diagnostics: the sand watch's neck closes near
# Vhat = 0.614.

import argparse
import pathlib

from fenics_membrane import Scene, paper_tables, points_at
from fenics_membrane.io import plotting
from fenics_membrane.studies.discover import discover

parser = argparse.ArgumentParser(description="w = 4: deflation at Vhat = 0.85, Figs. 7 and 8")
parser.add_argument("--cells", type=int, default=128)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
tables = paper_tables()

# The search: every solution deflation finds at Vhat = 0.85, with its energies.

scene = Scene(reduced_volume=0.85, w=4.0, cells=args.cells, degree=args.degree)
found = discover(scene, passes=("eigenmodes", "rest", "fold"))
print(f"{len(found)} distinct solutions at w = 4, Vhat = 0.85:")
for r in found:
    print(f"  p0 = {r.p0:10.5f}  p_ext = {r.p_ext:10.4f}  H = {r.bending_energy:8.4f}  "
          f"F = {r.effective_energy:8.4f}  ({r.notes[0]})")

# Each solution continued through a table's reduced volumes; the one that matches the
# table at 0.85 is that figure's branch. Four entries (Fig. 7 at 0.62 and 0.85, Fig. 8 at
# 0.35 and 0.45) differ in the last digit: the paper's midpoint sums underestimate the
# volume, so its Vhat sit 1e-4 to 5e-4 below the true ones, where our branch meets the
# printed pair (tests/test_discover.py).

plt = plotting.pyplot()
fig, axes = plt.subplots(1, 2, figsize=(11, 5))
for ax, name in zip(axes, ("fig7_sand_watch", "fig8_oblique_I")):
    t = tables[name]
    at85 = t["p0"][t["Vhat"].index(0.85)]
    r = min(found, key=lambda r: abs(r.p0 - at85))
    completed, points = points_at(scene, t["Vhat"], 0.85, r)
    print(f"\n{t['source']} (P{args.degree}, {args.cells} cells)")
    print(f"{'Vhat':>6} {'p0':>11} {'paper':>7} {'p_ext':>11} {'paper':>7} {'neck r':>7}")
    for v, p, p0, pe in zip(t["Vhat"], points, t["p0"], t["p_ext"]):
        if p is None:
            print(f"{v:6.3f}  (not reached)")
            continue
        neck = min((n["r"] for n in p.necks), default=float("nan"))
        print(f"{v:6.3f} {p.p0:11.5f} {p0:7.4g} {p.p_ext:11.4f} {pe:7.4g} {neck:7.3f}")
    plotting.plot_profiles([p for p in points if p], ax=ax, layout="row")
    ax.set_title(t["source"].split(";")[0], fontsize="medium")

# The figure: each branch's profiles in a row.

out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for fname in plotting.save(fig, str(out / "w4_branches")):
    print(f"wrote {fname}")

# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Fig. 5 of the paper: the first dumbbell branch of a rotating vesicle (w = 4)
#
# This demo shows how a branch of rotating shapes is reached from a shape at rest:
# the prolate vesicle at Vhat = 0.48 (w = 0) is spun up to w = 4 by continuation in
# w, and the rotating branch is then followed in Vhat from 0.40 to 0.60. It prints
# p0 and p_ext beside the table of the paper's Fig. 5 and draws the profiles.
#
# Rotation enters the shape equation through the centrifugal term
# -rho w^2 r (r psi_s / 2 + 3/2 sin psi) (forms.centrifugal). Each result carries
# shape diagnostics: the necks of the dumbbell are measured (interior minima of r)
# and a closing neck would be reported.

import argparse
import pathlib

import numpy as np

from fenics_membrane import Scene, branch, paper_tables, points_at
from fenics_membrane.io import plotting

parser = argparse.ArgumentParser(description="Fig. 5: the first dumbbell branch at w = 4")
parser.add_argument("--cells", type=int, default=256)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()

table = paper_tables()["fig5_dumbbell_I"]

# The prolate branch at rest, from Vhat = 0.95 down to 0.48, then spun up.

scene = Scene(cells=args.cells, degree=args.degree)
rest = branch(scene, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate")
spun = branch(scene.with_(reduced_volume=0.48), "w", 0, table["w"], 0.5, guess=rest.points[-1])
if not (rest.completed and spun.completed):
    raise SystemExit("could not reach the rotating prolate shape at Vhat = 0.48")

# The rotating branch through the table's reduced volumes, both ways from 0.48.

vhat = np.array(table["Vhat"])
completed, points = points_at(scene.with_(w=table["w"]), vhat, start=0.48, guess=spun.points[-1])
if not completed:
    raise SystemExit("the w = 4 branch did not reach all of the table's Vhat")

print(f"Fig. 5, w = {table['w']}, c_kappa = 1 (P{args.degree}, {args.cells} cells)")
print(f"{'Vhat':>6} {'p0':>13} {'paper':>7} {'p_ext':>14} {'paper':>7} {'neck r':>8} {'its':>4}")
for p, v, p0, pe in zip(points, table["Vhat"], table["p0"], table["p_ext"]):
    neck = min((n["r"] for n in p.necks), default=float("nan"))
    print(f"{v:6.3f} {p.p0:13.8f} {p0:7.4g} {p.p_ext:14.8f} {pe:7.4g} {neck:8.4f} "
          f"{p.newton_iterations:4d}")
    for note in p.notes:
        print(f"  note: {note}")

# The profiles in one panel, with equal axes.

plt = plotting.pyplot()
ax = plotting.plot_profiles(points)
ax.set_title(f"first dumbbell branch, w = {table['w']}")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(ax.figure, str(out / "fig5_profiles")):
    print(f"wrote {name}")

# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Fig. 4 of the paper: a rotating disc-shaped vesicle
#
# This demo follows the oblate-biconcave ("disc") shape at reduced volume
# Vhat = 0.51 as its angular velocity w grows from 0 to 128 (c_kappa = 1, rho = 1,
# A = 4 pi), and prints p0 and p_ext beside the paper's Fig. 4 table. It shows
# natural-parameter continuation in w, and how rotation enters the shape equation:
# the centrifugal term
#
# $$ -\rho w^2 r \left( \frac{r \psi_s}{2} + \frac{3}{2}\sin\psi \right) $$
#
# joins the bending, tension and pressure terms (forms.centrifugal). At large w
# the bending term becomes a singular perturbation, the surface tension p0 becomes
# strongly negative, and the shape flattens into a disc with thin boundary layers.

import argparse
import pathlib

import numpy as np

from fenics_membrane import Scene, branch, paper_tables
from fenics_membrane.io import plotting

parser = argparse.ArgumentParser(description="Fig. 4: the disc branch continued in w")
parser.add_argument("--cells", type=int, default=64)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()

table = paper_tables()["fig4_disc_w_sweep"]

# First the shape at rest: the oblate branch from Vhat = 0.95 down to 0.51.

scene = Scene(cells=args.cells, degree=args.degree)
rest = branch(scene, "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
if not rest.completed:
    raise SystemExit("the oblate branch did not reach Vhat = 0.51")

# Then the same shape spun up, w = 0, 4, ..., 128, each solve started from the last.
# The branch compiles the centrifugal term once, although it starts at w = 0.

spin = branch(scene.with_(reduced_volume=0.51), "w", 0, 128, 4, guess=rest.points[-1],
              values=sorted(set(np.arange(0, 129, 4.0)) | set(table["w"])))
if not spin.completed:
    raise SystemExit(f"the w branch stopped at w = {spin.points[-1].w}")
at = {p.w: p for p in spin.points}

print(f"Fig. 4, Vhat = 0.51, c_kappa = 1 (P{args.degree}, {args.cells} cells)")
print(f"{'w':>5} {'p0':>16} {'paper':>8} {'p_ext':>14} {'paper':>7} {'its':>4}")
for w, p0, pe in zip(table["w"], table["p0"], table["p_ext"]):
    p = at[w]
    print(f"{w:5g} {p.p0:16.8f} {p0:8g} {p.p_ext:14.8f} {pe:7g} {p.newton_iterations:4d}")

# The profiles at a few w, with equal axes.

plt = plotting.pyplot()
ax = plotting.plot_profiles([at[w] for w in (0, 8, 32, 128)], label="w")
ax.set_title("Vhat = 0.51, disc branch under rotation")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(ax.figure, str(out / "fig4_profiles")):
    print(f"wrote {name}")

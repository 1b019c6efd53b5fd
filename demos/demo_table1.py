# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Table 1 of the paper: oblate and prolate vesicles at rest
#
# This demo reproduces the elastic rows of Table 1 of Olshanskii's *Equilibrium
# states of fluid membranes* (w = 0, c_kappa = 1, A = 4 pi): the surface tension
# p0 and the osmotic pressure p_ext along the oblate and the prolate branch. It
# shows how a branch is followed by natural-parameter continuation in the reduced
# volume Vhat = 3V / (4 pi R^3), starting near the sphere.
#
# ## The equations
#
# The profile curve (r(s), z(s)), s in [0, L], is described by its tilt angle psi,
# with r_s = cos psi, z_s = sin psi and the mean curvature kappa = psi_s + sin(psi)/r.
# At rest the shape equation is
#
# $$ c_\kappa \left( \frac{1}{r}(r\kappa_s)_s + \frac{\kappa^3}{2} - 2K\kappa \right)
#    + p_0 \kappa + p_{ext} = 0, \qquad K = \psi_s \frac{\sin\psi}{r}, $$
#
# with p0 and p_ext the multipliers of the area A and the volume V. In t = s/L on
# [0, 1], the solver's weak form is the mixed system (psi, kappa, r) in P_k, every
# equation multiplied by r, plus the three reals L, p0, p_ext with the constraints
# int psi_s ds = pi, 2 pi int r ds = A and pi int r^2 sin(psi) ds = V
# (forms/__init__.py has one function per term). PETSc SNES solves the bordered
# system by Newton's method with a direct LU.
#
# ## Implementation

import argparse
import pathlib

import numpy as np

from fenics_membrane import Scene, paper_tables, points_at
from fenics_membrane.io import plotting

# The discretisation can be coarsened for a quick run (the tests do so).

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--cells", type=int, default=256)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()

# The paper's tables, corrected for its printing errors, ship with the package.

tables = paper_tables()

# A branch starts at Vhat = 0.95 from a spheroid of that reduced volume and walks
# down to the table's values (they are equispaced; the printed 0.498 is 0.49833...).
# Each point starts Newton from the previous one, and a failed step is halved.

scene = Scene(cells=args.cells, degree=args.degree)
rows = {}
for shape in ("oblate", "prolate"):
    t = tables[f"table1_elastic_{shape}"]
    vhat = np.linspace(t["Vhat"][0], t["Vhat"][-1], len(t["Vhat"]))
    completed, points = points_at(scene, vhat, start=0.95, guess=shape)
    if not completed:
        raise SystemExit(f"the {shape} branch did not reach all of {t['Vhat']}")
    rows[shape] = (t, points)

# The table, ours beside the paper's. Each solve reports its own diagnostics.

print(f"Table 1, w = 0, c_kappa = 1 (P{args.degree}, {args.cells} cells)")
print(f"{'branch':8} {'Vhat':>6} {'p0':>13} {'paper':>7} {'p_ext':>14} {'paper':>7} "
      f"{'its':>4} {'seconds':>8}")
for shape, (t, points) in rows.items():
    for p, p0, pe, v in zip(points, t["p0"], t["p_ext"], t["Vhat"]):
        print(f"{shape:8} {v:6.3f} {p.p0:13.8f} {p0:7.4g} {p.p_ext:14.8f} {pe:7.4g} "
              f"{p.newton_iterations:4d} {p.solve_seconds:8.4f}")

# The profiles, as in the paper's figures: z against r, mirrored about the axis,
# with equal axes so that the shapes are not distorted.

plt = plotting.pyplot()
fig, axes = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1.6, 1]})
for ax, (shape, (_, points)) in zip(axes, rows.items()):
    plotting.plot_profiles(points, ax=ax)
    ax.set_title(f"{shape}, w = 0")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(fig, str(out / "table1_profiles")):
    print(f"wrote {name}")

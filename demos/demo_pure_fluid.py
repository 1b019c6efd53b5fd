# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Table 1 of the paper: the pure fluid (c_kappa = 0) in rotation
#
# Without bending rigidity the membrane is a rotating drop held by its surface
# tension p0 and the pressure p_ext alone. This demo reproduces the pure-fluid rows
# of Table 1 (w = 1, rho = 1, A = 4 pi), oblate and prolate, and shows that a scene
# builds only the terms it needs: at c_kappa = 0 there is no bending form.
#
# With c_kappa = 0 the shape equation is algebraic in the curvature,
#
# $$ p_0 \kappa + p_{ext} + \rho w^2 r \left(\frac{r\psi_s}{2} + \frac{3}{2}\sin\psi\right) = 0, $$
#
# and as a first-order equation for psi its coefficient p0 + rho w^2 r^2 / 2 vanishes
# on a circle inside the oblate profile (p0 < 0 there). The mixed form keeps kappa
# as an unknown, so that circle is not a singular point of the discrete system.
# The prolate shapes at small Vhat have steep layers at the poles (psi_s(0) = 7.2 at
# Vhat = 0.4); a mesh graded toward the poles resolves them.

import argparse

import numpy as np

from fenics_membrane import Scene, ShapeSolver, paper_tables, points_at

parser = argparse.ArgumentParser(description="Table 1, pure fluid rows")
parser.add_argument("--cells", type=int, default=128)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--grading", type=float, default=0.8)
args = parser.parse_args()

# The paper's tables, corrected for its printing errors, ship with the package.

tables = paper_tables()

# Each branch starts at Vhat = 0.95 from a spheroid and is continued through the
# table's reduced volumes. The scene's terms leave the bending form out.

scene = Scene(w=1.0, c_kappa=0.0, cells=args.cells, degree=args.degree, grading=args.grading)
print(f"Table 1, w = 1, c_kappa = 0 (P{args.degree}, {args.cells} cells, grading "
      f"{args.grading}); terms: {', '.join(ShapeSolver.terms_of(scene))}")
print(f"{'branch':8} {'Vhat':>6} {'p0':>14} {'paper':>7} {'p_ext':>14} {'paper':>7} "
      f"{'its':>4}")
for shape in ("oblate", "prolate"):
    t = tables[f"table1_fluid_{shape}"]
    vhat = np.linspace(t["Vhat"][0], t["Vhat"][-1], len(t["Vhat"]))
    completed, points = points_at(scene, vhat, start=0.95, guess=shape)
    if not completed:
        raise SystemExit(f"the {shape} branch did not reach all of {t['Vhat']}")
    for p, v, p0, pe in zip(points, t["Vhat"], t["p0"], t["p_ext"]):
        print(f"{shape:8} {v:6.3f} {p.p0:14.9f} {p0:7.4g} {p.p_ext:14.9f} {pe:7.4g} "
              f"{p.newton_iterations:4d}")

# The paper prints some entries truncated rather than rounded (prolate, Vhat = 0.99:
# p_ext = -5.5758 appears as -5.57).

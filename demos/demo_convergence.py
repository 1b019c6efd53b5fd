# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Mesh convergence of the multipliers
#
# The mixed P_k discretisation gives the tension p0 and the pressure p_ext with
# superconvergence: their error falls as h^(2k), so high degree on few cells is the
# cheap way to many digits. This demo measures it for the oblate vesicle at
# Vhat = 0.75 (w = 0, c_kappa = 1), prints the errors and observed orders for
# P1 to P4, and plots error against the number of unknowns.
#
# The reference is P5 on 128 cells; it agrees with P4 on 128 cells to about 1e-13.

import argparse
import math
import pathlib

from fenics_membrane import Scene, solve
from fenics_membrane.io import plotting

parser = argparse.ArgumentParser(description="observed orders of p0 and p_ext")
parser.add_argument("--vhat", type=float, default=0.75)
parser.add_argument("--max-cells", type=int, default=256)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()

# A start on the default mesh, then the reference, started from it.

base = solve(Scene(reduced_volume=args.vhat), "oblate")
ref = solve(Scene(reduced_volume=args.vhat, cells=128, degree=5), base)
print(f"reference P5/128: p0 = {ref.p0:.15f}, p_ext = {ref.p_ext:.15f} ({ref.reason})")

# Each degree on a sequence of meshes, each solve started from the base solution.

cells_of = {1: [16, 32, 64, 128, 256], 2: [8, 16, 32, 64, 128], 3: [4, 8, 16, 32, 64],
            4: [4, 8, 16, 32]}
rows = {}
print(f"{'k':>2} {'cells':>6} {'dofs':>6} {'err p0':>10} {'order':>6} {'err p_ext':>10} "
      f"{'order':>6} {'its':>4}")
for k, cells in cells_of.items():
    rows[k] = []
    for n in [c for c in cells if c <= args.max_cells]:
        res = solve(Scene(reduced_volume=args.vhat, cells=n, degree=k), base)
        e0, e1 = abs(res.p0 - ref.p0), abs(res.p_ext - ref.p_ext)
        o0 = math.log2(rows[k][-1][2] / e0) if rows[k] and e0 > 0 else float("nan")
        o1 = math.log2(rows[k][-1][3] / e1) if rows[k] and e1 > 0 else float("nan")
        rows[k].append((n, 3 * (n * k + 1) + 4, e0, e1))
        print(f"{k:2d} {n:6d} {rows[k][-1][1]:6d} {e0:10.2e} {o0:6.2f} {e1:10.2e} {o1:6.2f} "
              f"{res.newton_iterations:4d}")

# Error against the number of unknowns, log-log, one line per degree.

plt = plotting.pyplot()
fig, ax = plt.subplots(figsize=(5.5, 4.2))
for k, r in rows.items():
    ax.loglog([x[1] for x in r], [max(x[2], 1e-16) for x in r], "o-", label=f"P{k}")
ax.set_xlabel("unknowns")
ax.set_ylabel(r"error of $p_0$")
ax.set_title(rf"oblate, $\hat V$ = {args.vhat:g}: error falls as $h^{{2k}}$")
ax.grid(alpha=0.3, which="both")
ax.legend()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(fig, str(out / "convergence")):
    print(f"wrote {name}")

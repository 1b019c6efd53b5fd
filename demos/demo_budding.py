# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Budding in the spontaneous-curvature model: the neck condition of the limit shapes
#
# With a spontaneous curvature c0 the energy is $\frac{c_\kappa}{2}\int (\kappa - c_0)^2\,dA$,
# $\kappa$ the sum of the principal curvatures (2/R on a sphere). A pear-shaped vesicle
# buds: its neck narrows until the shape is two spheres of radii $R_1$, $R_2$ joined by
# an infinitesimal neck. Fixed area and volume fix the two radii; the limit shape is an
# equilibrium only when they also satisfy the neck condition (Seifert, Berndl and
# Lipowsky 1991; Fourcade et al. 1994), which in this project's convention is
#
# $$ \frac{1}{R_1} + \frac{1}{R_2} = c_0 . $$
#
# The form $1/R_1 + 1/R_2 = c_0/2$ is also quoted; this demo decides between the two by
# computation. It follows a
# budding branch at fixed c0 = 3 in the reduced volume until the neck closes, measures
# the radii of the two lobes from the curvature at their poles,
# $R_i = 2/\kappa(\text{pole}_i)$, and prints the residual
# $1/R_1 + 1/R_2 - c_0$ against the neck radius: it goes to zero with the neck, while
# the other form's residual stays near c0/2.
#
# Two more checks of the same limit. Two spheres of total area $4\pi$ cannot satisfy
# $1/R_1 + 1/R_2 = c_0/2 = 1.5$ at all: $1/R_1 + 1/R_2 \ge 2\sqrt 2$ for them. And the
# two spheres that satisfy $1/R_1 + 1/R_2 = 3$ have a reduced volume $\hat V^* = 0.7458$;
# the branch's own $\hat V$, extrapolated to a closed neck, comes near it (0.752 on
# P4/512, 0.757 on P4/128: the extrapolation from necks of 0.005 to 0.05 is rough).

import argparse
import math
import pathlib

import numpy as np
from scipy.optimize import brentq

from fenics_membrane import Scene, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.io import plotting
from fenics_membrane.studies.drivers import arclength

parser = argparse.ArgumentParser(description="SC budding: the neck condition of the limit shapes")
parser.add_argument("--cells", type=int, default=512)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
C0 = 3.0
scene = Scene(reduced_volume=0.85, c0=C0, cells=args.cells, degree=args.degree)

# A pear at Vhat = 0.85: the sphere plus P2, P3 and P4 modes, solved on a coarse mesh
# first, then on the requested one.

start = guesses.sphere_harmonics({2: 0.3, 3: 0.3, 4: 0.1}, scene.area)
coarse = solve(scene.with_(cells=128, degree=4), start)
pear = solve(scene, coarse)
if not pear.converged:
    raise SystemExit(f"no pear at Vhat = 0.85, c0 = {C0}: {pear.reason}")

# Pseudo-arclength continuation in Vhat: upward the neck narrows and the branch turns at a
# fold near Vhat = 0.890; past it, the neck keeps closing as Vhat decreases, toward the
# limit shape. The continuation is stopped at the first point the mesh cannot resolve
# (its closure check fails: a spurious discrete solution, not converged); the points past
# the fold are the budding branch.


class Unresolved(Exception):
    """Raised by the progress callback at the first point that did not converge."""


points = []


def keep(i, n, res):
    if not res.converged:
        raise Unresolved
    points.append(res)


try:
    arclength(scene, "reduced_volume", 0.85, 0.99, 0.005, guess=pear, bounds=(0.72, 0.95),
              max_points=400, progress=keep)
except Unresolved:
    pass
top = int(np.argmax([p.reduced_volume for p in points]))
budding = points[top:]
neck = np.array([min(n["r"] for n in p.necks) for p in budding])
kappa_poles = np.array([(p.profile["kappa"][0], p.profile["kappa"][-1]) for p in budding])
R1, R2 = np.sort(2 / kappa_poles, axis=1).T[::-1]  # R1 the larger lobe, R2 the bud
residual = 1 / R1 + 1 / R2 - C0
rival = 1 / R1 + 1 / R2 - C0 / 2

# The table: the neck radius, the two radii, both residuals, and the observed order
# log(residual ratio) / log(neck ratio) between rows, at necks about halving.

print(f"SC budding branch, c0 = {C0}, c_kappa = 1, A = 4 pi (P{args.degree}, {args.cells} cells), "
      f"fold near Vhat = {budding[0].reduced_volume:.4f}")
print(f"{'Vhat':>9} {'neck r':>9} {'R1':>8} {'R2':>8} {'1/R1+1/R2-c0':>13} "
      f"{'1/R1+1/R2-c0/2':>15} {'order':>6} {'p0+c0^2/2':>10}")
rows, target = [], neck[0]
for i, a in enumerate(neck):
    if a <= target or i == len(neck) - 1:
        rows.append(i)
        target = a / 2
for j, i in enumerate(rows):
    order = (math.log(residual[i] / residual[rows[j - 1]]) / math.log(neck[i] / neck[rows[j - 1]])
             if j else float("nan"))
    print(f"{budding[i].reduced_volume:9.6f} {neck[i]:9.6f} {R1[i]:8.5f} {R2[i]:8.5f} "
          f"{residual[i]:13.6f} {rival[i]:15.6f} {order:6.2f} {budding[i].p0 + C0**2 / 2:10.5f}")

# The rate: a least-squares fit of log(residual) against log(neck) over the narrow necks
# (below 0.05), and the residual extrapolated to a closed neck by a quadratic in the neck
# radius fitted there; the same for p0 + c0^2/2 (two spheres that share p0 and p_ext have
# p0 = c0^2/2 - c0 (1/R1 + 1/R2) by the sphere's balance (docs/models.md), so the neck condition
# is p0 = -c0^2/2, a check that does not measure the radii; the c0/2 form would be p0 = 0).

small = neck < 0.05
order = np.polyfit(np.log(neck[small]), np.log(residual[small]), 1)[0]


def closed(values):
    """values extrapolated to a closed neck: a quadratic in the neck radius, necks < 0.05."""
    return np.polyfit(neck[small], np.asarray(values)[small], 2)[-1]


p0 = np.array([p.p0 for p in budding])
print(f"residual 1/R1 + 1/R2 - c0 ~ neck^{order:.2f} for necks below 0.05; extrapolated to a "
      f"closed neck: {closed(residual):.4f} (the c0/2 form: {closed(rival):.4f}); "
      f"p0 + c0^2/2 there: {closed(p0 + C0**2 / 2):.4f}")

# The two spheres of total area 4 pi that satisfy the neck condition, R1^2 + R2^2 = 1 and
# 1/R1 + 1/R2 = c0, and their reduced volume, beside the branch's Vhat extrapolated to a
# closed neck.

r2 = brentq(lambda x: 1 / math.sqrt(1 - x * x) + 1 / x - C0, 1e-3, 1 / math.sqrt(2))
r1 = math.sqrt(1 - r2 * r2)
vhat = np.array([p.reduced_volume for p in budding])
print(f"limit shape: R1 = {r1:.5f}, R2 = {r2:.5f}, Vhat* = {r1**3 + r2**3:.5f}; the branch "
      f"extrapolated to a closed neck: Vhat = {closed(vhat):.5f}, R1 = {closed(R1):.5f}, "
      f"R2 = {closed(R2):.5f}")

# The profiles along the branch (equal axes), the pear before the fold first and the limit
# shape (two touching spheres of radii R1*, R2*) last; and the two residuals against the
# neck radius.

plt = plotting.pyplot()
fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.8), gridspec_kw={"width_ratios": [1.4, 1]})
shown = [(points[0], f"pear, neck {min(n['r'] for n in points[0].necks):.3f}")]
shown += [(budding[i], f"neck {neck[i]:.4f}") for i in sorted(set(rows[1::2] + rows[-1:]))]
for k, (p, name) in enumerate(shown):
    r, z = (np.asarray(p.profile[c]) for c in ("r", "z"))
    line, = ax.plot(r + 2.1 * k, z - z[0], lw=1.3, label=name)
    ax.plot(-r + 2.1 * k, z - z[0], lw=1.3, color=line.get_color())
t = np.linspace(0, 2 * math.pi, 200)
x0 = 2.1 * len(shown)
ax.plot(x0 + r2 * np.sin(t), r2 - r2 * np.cos(t), "k--", lw=1, label="limit shape")
ax.plot(x0 + r1 * np.sin(t), 2 * r2 + r1 - r1 * np.cos(t), "k--", lw=1)
ax.set_aspect("equal")
ax.set_xlabel("r (each shape about its own axis)")
ax.set_ylabel("z")
ax.set_title(rf"budding at $c_0 = {C0:g}$, $c_\kappa = 1$, $A = 4\pi$")
ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3)
bx.loglog(neck, residual, "o-", ms=3, label=r"$1/R_1 + 1/R_2 - c_0$")
bx.loglog(neck, rival, "s--", ms=3, label=r"$1/R_1 + 1/R_2 - c_0/2$")
bx.loglog(neck, residual[-1] * neck / neck[-1], ":", color="0.5", label="slope 1")
bx.set_xlabel("neck radius")
bx.set_ylabel("residual of the neck condition")
bx.grid(alpha=0.3, which="both")
bx.legend(fontsize=8)
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(fig, str(out / "budding")):
    print(f"wrote {name}")

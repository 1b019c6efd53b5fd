# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # The shape families at rest: oblate, biconcave, prolate, dumbbell, stomatocyte
#
# At rest (w = 0, c_kappa = 1, A = 4 pi) the reduced volume Vhat = 3V / (4 pi R^3)
# selects the shape, and several branches coexist at one Vhat. This demo reaches
# the three families of Table 1 and of Seifert, Berndl and Lipowsky (1991) the way
# the command line does:
#
# - the oblate branch, by natural continuation in Vhat from an oblate spheroid at
#   0.95: convex oblate shapes first, biconcave discs once the poles turn concave
#   (near Vhat = 0.9);
# - the prolate branch, the same from a prolate spheroid (`--guess prolate`):
#   prolate ellipsoids, then dumbbells;
# - a stomatocyte, solved at Vhat = 0.59 from the sphere perturbed by the Legendre
#   modes P2 and P3 (`--guess-harmonics 2:-0.2,3:0.2`), an up-down asymmetric start
#   that invaginates.
#
# It draws their profiles (r, z), each about its own axis of revolution, side by side
# at one scale with equal axes, and prints p0, p_ext, the bending energy H and the
# class each result names (Result.klass: a biconcave disc is an oblate shape, a
# dumbbell a prolate one).

import argparse
import pathlib

import numpy as np

from fenics_membrane import Scene, branch, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.io import plotting
from fenics_membrane.io.output import staged

parser = argparse.ArgumentParser(description="the shape families at rest, side by side")
parser.add_argument("--cells", type=int, default=48)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="docs", help="folder for shape_families.png")
args = parser.parse_args()

scene = Scene(cells=args.cells, degree=args.degree)

# The oblate and the prolate branch, from 0.95 down to 0.59 in steps of 0.04; each
# point is solved from the one before.

picks = []
for guess in ("oblate", "prolate"):
    br = branch(scene, "reduced_volume", 0.95, 0.59, 0.04, guess=guess)
    if not br.completed:
        raise SystemExit(f"the {guess} branch stopped at Vhat = {br.points[-1].reduced_volume}")
    at = {round(p.reduced_volume, 2): p for p in br.points}
    picks += [at[0.91], at[0.59]]
names = ["oblate", "biconcave disc", "prolate", "dumbbell", "stomatocyte"]

# The stomatocyte at 0.59, from the sphere plus -0.2 P2 + 0.2 P3 (rescaled to the area).

stoma = solve(scene.with_(reduced_volume=0.59),
              guesses.sphere_harmonics({2: -0.2, 3: 0.2}, scene.area))
if not stoma.converged:
    raise SystemExit(f"the stomatocyte did not converge ({stoma.reason})")
picks.append(stoma)

print(f"shapes at rest, P{args.degree} on {args.cells} cells")
print(f"{'shape':>15} {'class':>12} {'Vhat':>6} {'p0':>12} {'p_ext':>12} {'H':>10}")
for name, p in zip(names, picks):
    print(f"{name:>15} {p.klass:>12} {p.reduced_volume:6.2f} {p.p0:12.6f} {p.p_ext:12.6f} "
          f"{p.bending_energy:10.4f}")

# The profiles side by side: every panel has the same scale (shared axes) and equal
# axes, so the shapes are compared undistorted. Each profile is mirrored about its
# axis (dotted) and centred in height.

plt = plotting.pyplot()
fig, axes = plt.subplots(1, len(picks), figsize=(2.1 * len(picks) + 0.6, 3.4),
                         sharex=True, sharey=True)
for ax, name, p in zip(axes, names, picks):
    r, z = np.asarray(p.profile["r"]), np.asarray(p.profile["z"])
    z = z - 0.5 * (z.max() + z.min())
    ax.plot(r, z, color="C0", lw=1.4)
    ax.plot(-r, z, color="C0", lw=1.4)
    ax.axvline(0.0, color="0.6", lw=0.6, ls=":")
    ax.set_aspect("equal")
    ax.set_title(f"{name}\n$\\hat V$ = {p.reduced_volume:.2f}, $p_0$ = {p.p0:.3g}",
                 fontsize="medium")
    ax.set_xlabel("$r$")
axes[0].set_ylabel("$z$")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig.tight_layout()
target = out / "shape_families.png"
staged([str(target)], lambda tmp: fig.savefig(tmp[0], dpi=130))  # written whole, or not at all
print(f"wrote {target}")

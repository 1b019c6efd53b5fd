# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Which shape has the lowest energy? Crossings of the w = 0 branches
#
# At rest the equilibria are the stationary points of the Helfrich energy
# H = c_kappa/2 int kappa^2 dA at fixed area and volume. Several branches coexist at
# one reduced volume, and the one of lowest energy changes along Vhat. Seifert,
# Berndl and Lipowsky (1991) found the oblate and prolate energies to cross at
# Vhat = 0.652 and the oblate and stomatocyte energies at 0.592. This demo finds
# both crossings: the oblate and prolate branches by natural continuation from
# Vhat = 0.95, and the stomatocyte branch from an up-down asymmetric start (the
# sphere plus -0.2 P2 + 0.2 P3) by pseudo-arclength continuation, which follows
# it through its fold at Vhat = 0.6609 onto its lower-energy part.

import argparse
import pathlib

from fenics_membrane import Scene, branch, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.io import plotting
from fenics_membrane.studies.drivers import arclength
from fenics_membrane.studies.energy import crossings

parser = argparse.ArgumentParser(description="energy crossings of the w = 0 branches")
parser.add_argument("--cells", type=int, default=48)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
scene = Scene(cells=args.cells, degree=args.degree)

# The two symmetric branches.

oblate = branch(scene, "reduced_volume", 0.95, 0.55, 0.01, guess="oblate")
prolate = branch(scene, "reduced_volume", 0.95, 0.55, 0.01, guess="prolate")

# The stomatocyte at Vhat = 0.59, and its branch through the fold.

start = solve(scene.with_(reduced_volume=0.59), guesses.sphere_harmonics({2: -0.2, 3: 0.2}, scene.area))
stoma = arclength(scene.with_(reduced_volume=0.59), "reduced_volume", 0.59, 0.8, 0.01,
                  guess=start, bounds=(0.55, 0.8), max_points=80)
for fold in stoma.folds:
    print(fold["note"])

# Where the energies of two branches are equal (energy.crossings interpolates their
# difference by cubics), beside Seifert et al.'s values.

print(f"oblate / prolate energies cross at Vhat = {crossings(oblate, prolate)[0]:.4f} "
      "(Seifert et al.: 0.652)")
for piece in stoma.pieces():
    for v in crossings(oblate, piece):
        print(f"oblate / stomatocyte energies cross at Vhat = {v:.4f} (Seifert et al.: 0.592)")

# The energies against Vhat, the stomatocyte's two parts joined at the fold.

plt = plotting.pyplot()
fig, ax = plt.subplots(figsize=(6, 4.2))
for name, br in (("oblate", oblate), ("prolate", prolate), ("stomatocyte", stoma)):
    ax.plot(br.values("reduced_volume"), br.values("bending_energy"), "-", label=name)
ax.set_xlabel(plotting.LABELS["reduced_volume"])
ax.set_ylabel(plotting.LABELS["bending_energy"])
ax.set_xlim(0.55, 0.72)
ax.set_ylim(44, 56)
ax.grid(alpha=0.3)
ax.legend()
ax.set_title(r"$w = 0$, $c_\kappa = 1$")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(fig, str(out / "energy_crossings")):
    print(f"wrote {name}")

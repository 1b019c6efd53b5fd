# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Which equilibria are stable?
#
# The paper ends on "Determining which of the computed equilibrium states are stable is an
# important open question". This demo answers it for the paper's branches: for each point
# it computes the second variation of the Lagrangian for the Fourier modes
# cos(m theta), m = 0..4, at fixed angular velocity w and at fixed angular momentum J,
# and counts the unstable directions (fenics_membrane/algorithms/stability.py).
#
# A free membrane conserves J and dissipates energy, so it settles in a local minimum of
# $E_J = H + \frac12 J\cdot I^{-1} J$ at fixed area A, volume V and J
# (fenics_membrane/algorithms/stability.py); a membrane driven at a given rate minimises
# $F_w = H - \frac{w^2}{2} I_{zz}$ at fixed A and V. Both have the paper's equilibria
# as stationary points; their second variations differ by rank-one terms for m = 0, 1.
# With $\phi = u(s)\cos m\theta$ the normal displacement and the project's signs,
#
# $$ \delta^2 \mathcal L[\phi] = \delta^2\Big(H - p_0 A - p_{ext} V - \frac{w^2}{2} I_{zz}\Big)[\phi]
#    \quad (+\ \text{the rank-one terms at fixed } J), $$
#
# restricted to $\delta A = \delta V = 0$ (they bind for m = 0 only), with the neutral
# translations and, at w = 0, the tilt removed. The Morse index is the number of negative
# eigenvalues of the KKT matrix minus its constraint rows (Sylvester), from one MUMPS
# LDL^T factorisation per mode. Below, "index" lists it for m = 0..4; for m >= 1 it counts
# the cos family, and the sin family doubles it.

import argparse
import pathlib

from fenics_membrane import Scene, branch, solve
from fenics_membrane.studies import drivers
from fenics_membrane.io import results, plotting
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.discover import discover
from fenics_membrane.studies.spectra import attach, zero_crossing

parser = argparse.ArgumentParser(description="stability of the paper's branches, m = 0..4")
parser.add_argument("--cells", type=int, default=32)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--step", type=float, default=0.02)
parser.add_argument("--quick", action="store_true", help="the w = 0 branches only")
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
scene = Scene(cells=args.cells, degree=args.degree)
h = args.step

# ## The branches
#
# At rest (w = 0): the oblate-biconcave and prolate-dumbbell branches from Vhat = 0.95,
# and the stomatocytes (the sphere plus P2 and P3 modes at 0.59, followed by
# pseudo-arclength continuation through the fold).

branches = {}
branches["w = 0 oblate/biconcave"] = branch(scene, "reduced_volume", 0.95, 0.51, h,
                                            guess="oblate")
prolate = branch(scene, "reduced_volume", 0.95, 0.40, h / 2, guess="prolate")
branches["w = 0 prolate/dumbbell"] = prolate
at59 = scene.with_(reduced_volume=0.59)
stoma = solve(at59, guess=guesses.sphere_harmonics({2: -0.2, 3: 0.2}, scene.area))
branches["w = 0 stomatocyte"] = drivers.arclength(at59, "reduced_volume", 0.59, 0.8, 0.01,
                                              guess=stoma, bounds=(0.5, 0.8))

# At w = 4: Fig. 3 (the oblate-biconcave branch, down to just above its
# self-intersection), Fig. 5 (the first dumbbells: the prolate shape at 0.48 spun up to
# w = 4, then continued both ways), Figs. 7 and 8 (the sand watch and the first oblique
# branch, found by deflation at Vhat = 0.85 as in demos/demo_w4_discover.py).

if not args.quick:
    w4 = scene.with_(w=4.0)
    branches["w = 4 Fig. 3 oblate/biconcave"] = branch(w4, "reduced_volume", 0.95, 0.42, h,
                                                       guess="oblate")
    at48 = [p for p in prolate.points if abs(p.reduced_volume - 0.48) < 1e-9][0]
    spun = branch(scene.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=at48).points[-1]
    down = branch(w4.with_(reduced_volume=0.48), "reduced_volume", 0.48, 0.36, h, guess=spun)
    up = branch(w4.with_(reduced_volume=0.48), "reduced_volume", 0.48, 0.63, h / 2, guess=spun)
    fig5 = results.Branch("reduced_volume", up.completed and down.completed,
                      down.points[::-1] + up.points[1:])
    branches["w = 4 Fig. 5 dumbbell"] = fig5
    at85 = w4.with_(reduced_volume=0.85)
    found = discover(at85)
    for name, p0_at85, lo, hi in (("w = 4 Fig. 7 sand watch", 7.82, 0.62, 0.85),
                                  ("w = 4 Fig. 8 oblique", 11.8, 0.35, 0.95)):
        r = min(found, key=lambda r: abs(r.p0 - p0_at85))
        below = branch(at85, "reduced_volume", 0.85, lo, h, guess=r)
        above = branch(at85, "reduced_volume", 0.85, hi, h, guess=r) if hi > 0.85 else None
        pts = below.points[::-1] + (above.points[1:] if above else [])
        branches[name] = results.Branch("reduced_volume", True, pts)

# And Fig. 4's disc (the oblate shape at Vhat = 0.51) spun up from w = 0 to 4, a branch in w.

if not args.quick:
    disc = [p for p in branches["w = 0 oblate/biconcave"].points
            if abs(p.reduced_volume - 0.51) < 1e-9][0]
    branches["Fig. 4 disc, Vhat = 0.51, w = 0 to 4"] = branch(
        scene.with_(reduced_volume=0.51), "w", 0, 4, 0.25, guess=disc)

# ## Their stability
#
# attach() solves each point again on its mesh (one Newton step) and adds
# `.stability`, the JSON contract of `--stability`.

for name, br in branches.items():
    attach(br, modes=4)
    print(f"\n{name} (P{args.degree}, {args.cells} cells)")
    x = br.parameter
    name_x = "Vhat" if x == "reduced_volume" else x
    print(f"{name_x:>7} {'p0':>10} {'I_zz<I_xx':>9}  index fixed w   index fixed J   "
          f"lowest m=0..2 (fixed J)")
    for p in br.points:
        if not p.stability:
            continue
        s = p.stability
        idx = {f: " ".join(str(s["fixed_" + f][str(m)]["index"]) for m in s["modes"])
               for f in "wJ"}
        low = " ".join(f"{s['fixed_J'][str(m)]['eigenvalues'][0]:8.3g}" for m in (0, 1, 2))
        tumble = "yes" if p.inertia["I_zz"] < p.inertia["I_xx"] else "no"
        print(f"{getattr(p, x):7.4f} {p.p0:10.4f} {tumble:>9}  {idx['w']:14s}  "
              f"{idx['J']:14s}  {low}")
    for f in "wJ":
        ok = [getattr(p, x) for p in br.points
              if p.stability and p.stability["stable_fixed_" + f]]
        print(f"  fixed {f}: stable at " + (f"{len(ok)} points, {name_x} {min(ok):.3f} to "
                                            f"{max(ok):.3f}" if ok else "no point"))

# ## Where the index changes
#
# zero_crossing locates a sign change of a mode's lowest eigenvalue in Vhat (regula falsi,
# a solve per step): the oblates at rest, and the pitchfork of Fig. 5's branch.

if not args.quick:
    ob = {round(p.reduced_volume, 6): p for p in branches["w = 0 oblate/biconcave"].points}
    v2, _ = zero_crossing(scene, ob[0.75], 0.75, 0.73, m=2, tol=1e-6)
    v0, _ = zero_crossing(scene, ob[0.53], 0.53, 0.51, m=0, tol=1e-6)
    print(f"\nw = 0 oblate: the m = 2 eigenvalue changes sign at Vhat = {v2:.5f}, "
          f"the m = 0 one at {v0:.5f}")
    f5 = {round(p.reduced_volume, 6): p for p in branches["w = 4 Fig. 5 dumbbell"].points}
    vp, _ = zero_crossing(scene.with_(w=4.0), f5[0.61], 0.61, 0.625, m=0, tol=1e-6)
    print(f"w = 4 Fig. 5: the m = 0 eigenvalue changes sign at Vhat = {vp:.7f} (the pitchfork)")

# ## A branch diagram
#
# p0 against Vhat, solid where stable at fixed J, dashed where unstable.

plt = plotting.pyplot()
fig, ax = plt.subplots(figsize=(8, 5))
for name, br in branches.items():
    if br.parameter != "reduced_volume":
        continue
    plotting.plot_branch([p for p in br.points if p.stability], ys=("p0",), axes=[ax],
                         label=name)
ax.set_title("stable (solid) and unstable (dashed) at fixed angular momentum, m = 0..4")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for f in plotting.save(fig, str(out / "stability_branches")):
    print(f"wrote {f}")

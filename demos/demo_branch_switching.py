# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Branch switching: the up-down asymmetric dumbbells of Fig. 5's branch (w = 4)
#
# Along a branch of equilibria the m = 0 second variation at fixed w (the stability
# operator for axisymmetric perturbations, fenics_membrane/algorithms/stability.py) is the Jacobian of
# the equilibrium problem restricted to axisymmetric shapes. Where one of its eigenvalues
# crosses zero the number of negative eigenvalues (the m = 0 index) changes, and the
# branch either turns back (a fold) or meets another branch. When the shape is up-down
# symmetric and the null vector u(s) (a normal displacement) is odd under the reflection
# z -> -z, u(L - s) = -u(s), the new branch is a pair of mirror-image asymmetric shapes: a
# symmetry-breaking pitchfork.
#
# This demo follows Fig. 5's dumbbell branch at w = 4 through Vhat = 0.6184, where that
# happens (fenics_membrane/studies/bifurcation.py: branch_points), starts the new branch from the
# solution plus and minus eps times the null vector (switch), follows both halves by
# arclength continuation (follow), and prints them beside the symmetric branch. Near the
# pitchfork the asymmetry a of the new shapes obeys the normal form a^2 ~ (Vhat* - Vhat).

import argparse
import pathlib

import numpy as np

from fenics_membrane import Scene, branch, solve
from fenics_membrane.io import plotting
from fenics_membrane.studies import bifurcation as bif

parser = argparse.ArgumentParser(description="the pitchfork of Fig. 5's branch and its "
                                             "asymmetric pair")
parser.add_argument("--cells", type=int, default=32)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--to", type=float, default=0.55, help="follow the new branch down to this Vhat")
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()

# ## The symmetric branch and its branch point
#
# Fig. 5's route (demos/demo_fig5_dumbbell.py): the prolate shape at rest at Vhat = 0.48,
# spun up to w = 4, then continued in Vhat up to 0.63. branch_points computes the m = 0
# index of every point, finds where it changes, locates the zero of the crossing
# eigenvalue by regula falsi and classifies it.

scene = Scene(cells=args.cells, degree=args.degree)
rest = branch(scene, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate")
spun = branch(scene.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1])
w4 = scene.with_(reduced_volume=0.48, w=4.0)
sym = branch(w4, "reduced_volume", 0.48, 0.63, 0.01, guess=spun.points[-1])
if not (rest.completed and spun.completed and sym.completed):
    raise SystemExit("could not reach Fig. 5's branch up to Vhat = 0.63")
events = bif.branch_points(sym, scene=w4)
print(f"Fig. 5's branch, w = 4, P{args.degree} on {args.cells} cells: m = 0 index changes")
for e in events:
    print(f"  {e['kind']} at Vhat = {e['value']:.9f}: index {e['index_before']} -> "
          f"{e['index_after']}, null vector {e['symmetry']} under z -> -z")
pitchforks = [e for e in events if e["kind"] == "pitchfork"]
if not pitchforks:
    raise SystemExit("no pitchfork found on the branch")
bp = pitchforks[0]

# ## Switching, and both halves of the new branch
#
# switch() solves just past the point, on both sides, from the solution displaced by
# +eps and -eps times the null vector, and keeps the side where both converge to
# asymmetric shapes; follow() continues each half by arclength.

side, pair = bif.switch(w4, bp)
halves = bif.follow(w4, side, pair, args.to, ds=0.005)
if not all(h.completed for h in halves):
    raise SystemExit("the new branch did not reach --to")
plus, minus = halves

print(f"\nthe new branch lies at Vhat {'below' if side < 0 else 'above'} the pitchfork")
print(f"{'Vhat':>9} {'p0 (+)':>13} {'p0 (-)':>13} {'p_ext (+)':>13} {'asymmetry':>9} "
      f"{'a^2/(V*-V)':>10} {'F (+)':>11} {'class':>11}")
for p, q in zip(plus.points, minus.points):
    a = bif.asymmetry(p)
    print(f"{p.reduced_volume:9.6f} {p.p0:13.8f} {q.p0:13.8f} {p.p_ext:13.8f} {a:9.5f} "
          f"{a**2 / abs(bp['value'] - p.reduced_volume):10.5f} {p.effective_energy:11.6f} "
          f"{p.klass:>11}")

# ## At Vhat = 0.60
#
# An independent dense computation (an SVD of the Jacobian and a step along its null
# vector) gave p0 = 11.80 on the asymmetric branch at 0.60. The symmetric dumbbell of the
# same Vhat has a lower effective energy F = H - (w^2/2) I: the pitchfork is subcritical
# (the asymmetric pair exists on the side where the symmetric shape is m = 0 stable, and
# is m = 0 unstable itself).

nearest = min(plus.points, key=lambda p: abs(p.reduced_volume - 0.60))
a = solve(w4.with_(reduced_volume=0.60), guess=nearest)
s = [p for p in sym.points if abs(p.reduced_volume - 0.60) < 1e-9][0]
if a.converged and bif.asymmetry(a) > bif.ASYMMETRY_MIN:
    print(f"\nVhat = 0.60: asymmetric p0 = {a.p0:.8f} (dense null-vector step: 11.80), p_ext = "
          f"{a.p_ext:.8f}, F = {a.effective_energy:.6f}")
    print(f"             symmetric  p0 = {s.p0:.8f}, p_ext = {s.p_ext:.8f}, F = "
          f"{s.effective_energy:.6f}")

# ## Figure: the diagram and the shapes
#
# p0 against Vhat for the symmetric branch and the new one (both halves have the same
# p0), and the profiles at the last Vhat of the new branch: the two mirror images
# beside the symmetric shape of the nearest Vhat.

plt = plotting.pyplot()
fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
ax.plot(sym.values("reduced_volume"), sym.values("p0"), "k-", label="symmetric (Fig. 5)")
ax.plot(np.r_[bp["value"], plus.values("reduced_volume")], np.r_[bp["solution"].p0, plus.values("p0")],
        "C3-", label="asymmetric pair")
ax.plot([bp["value"]], [bp["solution"].p0], "ko", label=f"pitchfork, Vhat = {bp['value']:.5f}")
ax.set_xlabel("reduced volume Vhat")
ax.set_ylabel("p0")
ax.legend(fontsize="small")
end = plus.points[-1]
near = min(sym.points, key=lambda p: abs(p.reduced_volume - end.reduced_volume))
plotting.plot_profiles([near, end, minus.points[-1]], ax=bx, layout="row")
bx.set_title(f"symmetric, and the pair (+eps, -eps), Vhat = {end.reduced_volume:.3g}",
             fontsize="small")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
for name in plotting.save(fig, str(out / "branch_switching")):
    print(f"wrote {name}")
print(f"mirror images: max |r+(s) - r-(L - s)| = "
      f"{np.max(np.abs(np.array(end.profile['r']) - np.array(minus.points[-1].profile['r'])[::-1])):.1e}")

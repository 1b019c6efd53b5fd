# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Fig. 3 of the paper: the oblate-biconcave branch of a rotating vesicle (w = 4)
#
# This demo follows one branch from the sphere to where it stops being a surface.
# Newton starts at Vhat = 0.95 from an oblate spheroid, already rotating at w = 4, and
# natural continuation in Vhat carries the shape down: oblate ellipsoids first, then
# biconcave discs, later than at rest (the poles turn concave near Vhat = 0.8 here,
# near 0.9 for w = 0). Below Vhat of about 0.41 the two dimples meet on the axis and
# the profile passes through itself; every result carries that diagnostic
# (self_intersecting), and the table labels those rows. The paper's Fig. 3 has no
# table: this one prints p0, p_ext, the bending energy H and the dimple depth, and
# draws the profiles and the 3D shape at Vhat = 0.51 (the paper's top panel).

import argparse
import pathlib

from fenics_membrane import Result, Scene, branch
from fenics_membrane.io import plotting

parser = argparse.ArgumentParser(description="Fig. 3: the oblate-biconcave branch at w = 4")
parser.add_argument("--cells", type=int, default=256)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--out", default="results", help="folder for the figures")
args = parser.parse_args()

scene = Scene(w=4.0, cells=args.cells, degree=args.degree)
br = branch(scene, "reduced_volume", 0.95, 0.38, 0.01, guess="oblate")

# The dimple depth: how far the lower pole sits above the lowest point of the lower
# half of the profile. Zero on a convex shape, positive on a biconcave disc.


def dimple(res: Result) -> float:
    z = res.profile["z"]
    return z[0] - min(z[: len(z) // 2])


print(f"oblate-biconcave branch, w = 4, c_kappa = 1 (P{args.degree}, {args.cells} cells)")
print(f"{'Vhat':>6} {'p0':>11} {'p_ext':>11} {'H':>9} {'dimple':>8}  shape")
for p in br.points:
    kind = "self-intersecting" if p.self_intersecting else \
        ("biconcave" if dimple(p) > 1e-4 else "oblate")
    print(f"{p.reduced_volume:6.3f} {p.p0:11.5f} {p.p_ext:11.4f} {p.bending_energy:9.4f} "
          f"{dimple(p):8.4f}  {kind}")
first_dimple = next((p.reduced_volume for p in br.points if dimple(p) > 1e-4), None)
print(f"biconcave from Vhat = {first_dimple:.2f} down")
first_crossing = next((p.reduced_volume for p in br.points if p.self_intersecting), None)
if first_crossing is None:
    raise SystemExit("the branch did not reach self-intersection")
print(f"the profile first passes through itself at Vhat = {first_crossing:.2f} "
      f"(the paper: below about 0.41)")

# Profiles every 0.08 in Vhat, as long as they are surfaces, and the 3D shape at 0.51.

shown = [p for p in br.points[::8] if not p.self_intersecting]
at51 = min(br.points, key=lambda p: abs(p.reduced_volume - 0.51))
ax = plotting.plot_profiles(shown)
ax.set_title("oblate-biconcave branch, w = 4")
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)
written = plotting.save(ax.figure, str(out / "fig3_profiles"))
ax3 = plotting.plot_surface(at51)
ax3.set_title(f"Vhat = {at51.reduced_volume:.2f}, w = 4")
written += plotting.save(ax3.figure, str(out / "fig3_surface"))
for name in written:
    print(f"wrote {name}")

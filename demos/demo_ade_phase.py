# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # The area-difference-elasticity phase diagram, central region
#
# Miao, Seifert, Wortis and Döbereiner (Phys. Rev. E 49 (1994) 5389) draw the phase
# diagram of the ADE model in the plane of the reduced volume v and the reference
# reduced area difference Delta a0 at a fixed stiffness alpha: the energy is Helfrich's
# plus (alpha pi c_kappa / (8 A)) (M - M0)^2, M = int kappa dA, Delta a0 = M0 / (8 pi R0)
# (1 on the sphere). A larger Delta a0 favours the prolate shapes, a smaller one the
# oblate and then the stomatocytes. This demo computes the discontinuous transitions
# of its central region, where two branches' energies cross on the lowest branch
# (`transitions.transition_lines`, as demo_sc_phase.py does over c0);
# tests/test_transitions.py checks their slope against the Clapeyron relation. It also
# draws the pear line, the continuous transition where the prolate shapes lose their
# up-down symmetry (`transitions.pear_line_across`: at fixed v, the prolate followed in
# Delta a0 to its first up-down odd pitchfork), in a second panel: it lies far above the
# central region, at Delta a0 = 2.27 ... 4.23 for v = 0.70 ... 0.90.
#
# The ADE shape equation is the SC model's with the effective spontaneous curvature
# c0_eff R = (alpha pi / 2) (Delta a0 - Delta a) (the penalty's derivative k (M - M0) acts
# as -c_kappa c0 M does; tests/test_ade.py), so the pear line is the SC one mapped, point
# by point: Delta a0* = Delta a + 2 c0* R / (alpha pi) with the SC model's c0*(v), which
# rises from about 2.1 near v = 0.70 (where the line ends: below it the prolate followed
# in Delta a0 turns at a fold first) to 7 at v = 0.90.
#
#     PYTHONPATH=. python3 demos/demo_ade_phase.py [--alpha 1.4] [--area-differences ...]
#                                  [--pear-volumes 0.7,...] (--pear-volumes '' for none)
#     PYTHONPATH=. mpirun -n 2 python3 demos/demo_ade_phase.py      # the values spread

import argparse
import pathlib

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.io import plotting
from fenics_membrane.studies.transitions import pear_line_across, plot, transition_lines

parser = argparse.ArgumentParser(description="ADE phase diagram: transition lines in (v, Da0)")
parser.add_argument("--alpha", type=float, default=1.4, help="ADE stiffness (default 1.4)")
parser.add_argument("--area-differences",
                    default="0.75,0.8,0.85,0.9,0.96,0.98,1,1.02,1.04,1.06,1.08,1.1",
                    help="comma-separated Delta a0")
parser.add_argument("--pear-volumes", default="0.7,0.72,0.75,0.8,0.85,0.9",
                    help="comma-separated v for the pear line ('' for none)")
parser.add_argument("--cells", type=int, default=48)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
comm = MPI.COMM_WORLD
das = [float(d) for d in args.area_differences.split(",")]

# At each Delta a0: the oblate, prolate and stomatocyte families from v = 0.85 down to
# 0.55, and their crossings on the lowest branch. The stomatocytes come from the SC
# stomatocyte (the invaginated start, solved in SC: the ADE solution at its own Delta a,
# mu = 0), followed in Delta a0 by arclength to the target (transitions._from_sc), then
# in v. Newton straight from it stalls: at alpha = 1.4 the ADE family through it is an
# S in Delta a0 whose two folds lie 0.005-0.06 from it (at v = 0.55: 0.8845 and 0.9454
# around 0.9408), because there d mu / d Delta a of BC, -2.22 c_kappa / R, nearly cancels
# the penalty's +2.20 (the ADE Jacobian is singular at alpha = 1.415 at v = 0.59). Past
# the second fold the energy is convex in M again; that part crosses the oblate. From
# Delta a0 = 0.75 to 0.9 the stomatocyte line falls from v = 0.621 to 0.562 (slope about
# -0.39, as the Clapeyron relation gives: tests/test_transitions.py), so from Delta a0 =
# 0.96 on it lies below v = 0.55, outside the range drawn.

scene = Scene(cells=args.cells, degree=args.degree, alpha=args.alpha,
              reduced_area_difference=das[0])
res = transition_lines(scene, "reduced_area_difference", das, lo=0.55, hi=0.85, step=0.01,
                       via=("reduced_area_difference", None), comm=comm)
pear_vs = [float(v) for v in args.pear_volumes.split(",") if v.strip()]
pears = pear_line_across(scene, "reduced_area_difference", pear_vs, 2.0, 5.0, 0.2, comm=comm)

if comm.rank == 0:
    print(f"ADE, alpha = {args.alpha:g}")
    print(f"{'Da0':>6}  {'families found':32s} transitions (v: lower below / lower above)")
    for da in das:
        rows = [r for r in res["lines"] if r["reduced_area_difference"] == da]
        fams = ", ".join(f"{n} {k}" for n, k in res["families"][da].items())
        print(f"{da:6.3f}  {fams:32s} " + "; ".join(
            f"{r['reduced_volume']:.4f}: {r['pair'][0]} / {r['pair'][1]}" for r in rows))

    for r in pears:
        print(f"pear pitchfork at v = {r['reduced_volume']:.4f}: Delta a0 = "
              f"{r['reduced_area_difference']:.6f}, c0_eff R = {r['c0_effective']:.6f}")
    missing = [v for v in pear_vs if v not in [r["reduced_volume"] for r in pears]]
    if missing:
        print("no pear pitchfork in Delta a0 = 2 ... 5 at v = "
              + ", ".join(f"{v:g}" for v in missing))

    fig = plotting.pyplot().figure(figsize=(10, 4.5))
    ax = plot(res, ax=fig.add_subplot(1, 2, 1), labels=[(0.8, 1.06, "prolate"),
                                                         (0.66, 0.9, "oblate"),
                                                         (0.57, 0.8, "sto.")],
              title=rf"ADE at rest, $\alpha = {args.alpha:g}$: lowest-energy shape")
    ax.set_xlim(0.55, 0.85)
    if pears:
        ax2 = plot({"parameter": "reduced_area_difference", "values": [], "lines": []},
                   ax=fig.add_subplot(1, 2, 2), pears=pears,
                   labels=[(0.75, 3.6, "pears"), (0.85, 2.6, "prolate")],
                   title="the pear line (continuous)")
        ax2.set_xlim(0.68, 0.92)
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in plotting.save(fig, str(out / "ade_phase")):
        print(f"wrote {name}")

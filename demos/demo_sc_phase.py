# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # The spontaneous-curvature phase diagram near c0 = 0
#
# Seifert, Berndl and Lipowsky (Phys. Rev. A 44 (1991) 1182, Fig. 8) draw the phase
# diagram of the spontaneous-curvature model at rest in the (v, c0) plane: the
# lowest-energy shape is prolate at large v, oblate in a band below, and a stomatocyte
# at small v, and the bands tilt with c0 (a positive spontaneous curvature favours the
# prolate shapes). Their lines are where two branches' energies cross on the lower
# envelope, and at c0 = 0 they print v = 0.652 (oblate/prolate) and 0.592
# (oblate/stomatocyte). Here `transitions.transition_lines` follows the oblate, prolate
# and stomatocyte families in v at each c0 (c0 in units of 1/R0, R0 = sqrt(A / 4 pi), the
# same as theirs: the energy is c_kappa/2 int (kappa - c0)^2 dA with kappa the sum of the
# principal curvatures) and locates the crossings.
#
#     PYTHONPATH=. python3 demos/demo_sc_phase.py [--c0=-0.4,...,0.8] [--pear-c0 2.2,...,4]
#     PYTHONPATH=. mpirun -n 2 python3 demos/demo_sc_phase.py      # the c0 values spread

import argparse
import pathlib

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.io import plotting
from fenics_membrane.studies.transitions import pear_line, plot, transition_lines

parser = argparse.ArgumentParser(description="SC phase diagram: transition lines in (v, c0)")
parser.add_argument("--c0", default="-0.4,-0.3,-0.2,-0.1,0,0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8",
                    help="comma-separated c0 R0")
parser.add_argument("--pear-c0", default="2.2,2.5,3,3.5,4",
                    help="comma-separated c0 R0 for the pear line ('' for none)")
parser.add_argument("--cells", type=int, default=48)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
comm = MPI.COMM_WORLD
c0s = [float(c) for c in args.c0.split(",")]

# At each c0: the three families from v = 0.85 down to 0.55 (the stomatocytes by
# arclength through their fold, started where the invaginated guess converges, or
# continued in c0 from c0 = 0), and the crossings on the lowest branch.

res = transition_lines(Scene(cells=args.cells, degree=args.degree), "c0", c0s, lo=0.55,
                       hi=0.85, step=0.01, via=("c0", 0.0), comm=comm)

# The pear line: where the prolate branch, followed down from v = 0.99, meets its first
# up-down odd pitchfork (a continuous transition to the pears, located by the m = 0
# index, bifurcation.branch_points). At c0 = 0 there is none (its odd eigenvalue stays
# above 24, benchmarks/accuracy/pear.py); it starts between c0 R0 = 2.1 and 2.2.

pears = pear_line(Scene(cells=args.cells, degree=args.degree), "c0",
                  [float(c) for c in args.pear_c0.split(",") if c.strip()], comm=comm)

if comm.rank == 0:
    print(f"{'c0 R0':>6}  {'families found':32s} transitions (v: lower below / lower above)")
    for c0 in c0s:
        rows = [r for r in res["lines"] if r["c0"] == c0]
        fams = ", ".join(f"{n} {k}" for n, k in res["families"][c0].items())
        print(f"{c0:6.2f}  {fams:32s} " + "; ".join(
            f"{r['reduced_volume']:.4f}: {r['pair'][0]} / {r['pair'][1]}" for r in rows))
    for r in pears:
        print(f"{r['c0']:6.2f}  prolate / pear pitchfork at v = {r['reduced_volume']:.6f}")
    at0 = {r["pair"]: r["reduced_volume"] for r in res["lines"] if r["c0"] == 0}
    print("at c0 = 0: oblate/prolate", f"{at0.get(('oblate', 'prolate'), float('nan')):.4f}",
          "(Seifert et al. 0.652), stomatocyte/oblate",
          f"{at0.get(('stomatocyte', 'oblate'), float('nan')):.4f} (0.592)")

    # The figure, as theirs: v across, c0 up, the regions named.

    ax = plot(res, labels=[(0.78, 0.0, "prolate"), (0.69, -0.38, "oblate"),
                           (0.585, -0.22, "sto."), (0.75, 3.7, "pear")],
              title="SC model at rest: lowest-energy shape", pears=pears)
    ax.set_xlim(0.55, 0.85)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in plotting.save(ax.figure, str(out / "sc_phase")):
        print(f"wrote {name}")

# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # Which shape does a freely rotating vesicle take? The (J, Vhat) phase diagram
#
# A membrane that rotates freely keeps its angular momentum J = w I (I = rho int r^2 dA,
# the moment of inertia about the axis), not its angular velocity w. Its equilibria are
# the stationary points of
#
#     E_J = H + J^2 / (2 I),      H = c_kappa/2 int kappa^2 dA,
#
# at fixed area and volume, and a state is stable when E_J rises in every direction at
# fixed J (fenics_membrane/algorithms/stability.py: the second variation in each Fourier mode
# m = 0 .. M; m > 0 breaks the axial symmetry). At each (J, Vhat) of a grid, `phase`
# finds the axisymmetric equilibria (one deflated-continuation diagram over Vhat per J,
# from the largest Vhat down, then a carry pass that continues each grid point's state
# to the neighbouring J), and reports the stable one of least E_J, or, where none is
# stable, the least-energy one and its lowest unstable mode. At J = 0 this is the
# resting line of Seifert, Berndl and Lipowsky (1991): prolate above Vhat = 0.6511,
# oblate down to 0.5912, stomatocyte below.

import argparse
import pathlib

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.studies import phase
from fenics_membrane.io import plotting


def floats(text):
    return [float(x) for x in text.split(",")]


parser = argparse.ArgumentParser(description="the (J, Vhat) phase diagram of a rotating vesicle")
parser.add_argument("--angular-momenta", type=floats, default=floats("0,5,10"))
parser.add_argument("--reduced-volumes", type=floats, default=floats("0.8,0.7,0.6,0.5"))
parser.add_argument("--cells", type=int, default=48)
parser.add_argument("--degree", type=int, default=4)
parser.add_argument("--modes", type=int, default=2, help="Fourier modes m = 0 .. M")
parser.add_argument("--out", default="results", help="folder for the figure")
args = parser.parse_args()
scene = Scene(cells=args.cells, degree=args.degree, reduced_volume=max(args.reduced_volumes))

# The grid: each J is a diagram over the reduced volumes (the J values are spread over
# the MPI ranks under mpirun).

ph = phase.phase(scene, args.reduced_volumes, angular_momenta=args.angular_momenta,
                 modes=args.modes, comm=MPI.COMM_WORLD)

# One line per grid point: the state's class, whether it is stable at fixed J, its
# energy E_J, and where it is unstable, the mode m that breaks it ("carried": solutions
# that reached the point from a neighbouring J).

if MPI.COMM_WORLD.rank == 0:
    print(f"{'J':>5} {'Vhat':>6} {'state':>12} {'stable':>7} {'E_J':>10}  mode  carried")
    for p in ph["points"]:
        mode = "" if p["stable_fixed_J"] else f"m={p.get('unstable_mode')}"
        print(f"{p['angular_momentum']:5g} {p['reduced_volume']:6g} {p['class'] or '-':>12} "
              f"{str(p['stable_fixed_J']):>7} {p['energy']:10.4f}  {mode:4s}  {p['carried']}")

# The diagram drawn as Seifert et al. draw theirs: a cell per grid point coloured by
# its state, hatched where no computed axisymmetric state is stable.

fig = phase.plot(ph).figure
out = pathlib.Path(args.out)
if MPI.COMM_WORLD.rank == 0:
    out.mkdir(parents=True, exist_ok=True)
    for name in plotting.save(fig, str(out / "rotating_phase")):
        print(f"wrote {name}")

"""The command line's parser: the commands, their options and --help, the limits of the
inputs, and the options a command does not use (refused, with the reason)."""

import argparse

from ..core.scene import DISCOVER_PASSES, FOUR_PI, PARAMETERS, InputError

# --help: the description of the command line, and the epilog of every command
TITLE = "Equilibrium shapes of fluid membranes: fenics-membrane COMMAND [options] [-petsc_option ...]."
EPILOG = """PETSc: arguments with one dash (-snes_monitor, -snes_linesearch_type l2,
-pc_factor_mat_solver_type superlu_dist) go to PETSc's options database; invalid ones
are refused. A result is "converged" only if its own checks pass (the whole residual,
with the area, volume and turning constraints, at the solver's own tolerance, and the
closure residual), whatever SNES options were given.

Output (--json, --csv, figures, XDMF) is written to a temporary file beside the target
and renamed, never half-written; paths are checked before any computation. A result
that did not converge (a branch not completed) never replaces an existing file: it is
written beside it, NAME.not-converged.EXT.

exit status: 0 success; 1 not converged, branch not completed or nothing found (files
are still written); 2 bad input or an output that cannot be written (one line on
stderr); 130 interrupted by Ctrl-C, SIGTERM or SIGUSR1 (what was computed, a branch's
converged points, a diagram's branches, a phase diagram's rows, is saved first, marked
incomplete; under mpirun send mpirun SIGUSR1 to stop without its kill 1 s later).
"""

# Options a command does not use, refused with the reason (and not in its --help).
UNUSED = {
    "discover": {"p_ext": "discover works at a given volume",
                 "angular_momentum": "discover works at a given w",
                 "guess": "discover runs from its own starts",
                 "guess_amplitude": "discover runs from its own starts",
                 "guess_harmonics": "discover runs from its own starts",
                 "start": "discover runs from its own starts",
                 "check": "discover has no error check"},
    "diagram": {"guess": "diagram runs from its own starts",
                "guess_amplitude": "diagram runs from its own starts",
                "guess_harmonics": "diagram runs from its own starts",
                "start": "diagram runs from its own starts",
                "p_ext": "diagram works at a given volume",
                "angular_momentum": "diagram works at a given w"},
    "phase": {"reduced_volume": "phase takes --reduced-volumes",
              "p_ext": "phase works at given volumes",
              "angular_momentum": "phase takes --angular-momenta",
              "w": "phase takes --w-values",
              "guess": "phase runs from its own starts",
              "guess_amplitude": "phase runs from its own starts",
              "guess_harmonics": "phase runs from its own starts",
              "start": "phase runs from its own starts"},
    "sweep": {"reduced_volume": "sweep takes --reduced-volumes",
              "p_ext": "sweep works at given volumes",
              "angular_momentum": "sweep works at given w",
              "w": "sweep takes --w-values",
              "start": "sweep starts every w from --guess at Vhat = 0.95 (BC, ADE: at "
                       "the largest --reduced-volumes below 1)",
              "guess_harmonics": "sweep starts every w from --guess at Vhat = 0.95 (BC, ADE: "
                                 "at the largest --reduced-volumes below 1)"},
}
LIMITS = {"amplitude": 10.0, "harmonic": 64, "n_theta": 4096, "max_points": 100000,
          "max_solutions": 1000, "modes": 64}


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        raise InputError(message)


class _Hidden:
    """add_argument for the options a command does not use: accepted by the parser,
    hidden from --help, and refused by _refuse_unused with the reason."""

    def __init__(self, p, unused):
        self.p, self.unused = p, unused

    def add_argument(self, *flags, **kw):
        dest = kw.get("dest") or flags[0].lstrip("-").replace("-", "_")
        if dest in self.unused:
            kw = {"action": "store_true"} if kw.get("action") == "store_true" else \
                {"metavar": kw.get("metavar", "X")}
            return self.p.add_argument(*flags, dest=dest, default=None, help=argparse.SUPPRESS,
                                       **kw)
        return self.p.add_argument(*flags, **kw)


def _refuse_unused(args):
    for dest, why in UNUSED.get(args.command, {}).items():
        if getattr(args, dest, None) not in (None, False):
            raise InputError(f"{args.command} does not use --{dest.replace('_', '-')}: {why}")


def _physics(p, with_volume, unused=()):
    p = _Hidden(p, unused)
    p.add_argument("--reduced-volume", type=float, metavar="X",
                   help="reduced volume Vhat = 3V / (4 pi R^3) in (0, 1]"
                   + (" (with --p-ext: the starting shape's)" if with_volume
                      else " (fixed, for --parameter w)"))
    p.add_argument("--p-ext", type=float, metavar="P",
                   help="given osmotic pressure, in place of the volume")
    p.add_argument("--angular-momentum", type=float, metavar="J",
                   help="given angular momentum J = w I; w becomes an unknown (--w: its guess)")
    p.add_argument("--w", type=float, default=0.0, help="angular velocity (default 0)")
    p.add_argument("--rho", type=float, default=1.0, help="surface density (default 1)")
    p.add_argument("--c-kappa", type=float, default=1.0, help="bending rigidity (default 1)")
    p.add_argument("--c0", type=float, default=0.0,
                   help="spontaneous curvature: energy c_kappa/2 int (kappa - c0)^2 dA, kappa "
                        "= 2/R on a sphere (default 0)")
    p.add_argument("--area-difference", type=float,
                   metavar="DA", help="reduced area difference Delta a0 = M0 / (8 pi R), M = "
                   "int kappa dA (1 on the sphere): fixed in the bilayer-coupling model (BC), "
                   "or the reference value of ADE with --alpha (default: SC model)")
    p.add_argument("--alpha", type=float, metavar="A",
                   help="ADE stiffness: energy + alpha pi c_kappa / (8 A) (M - M0)^2 (needs "
                        "--area-difference)")
    p.add_argument("--area", type=float, default=FOUR_PI, help="area A (default 4 pi)")
    p.add_argument("--guess", choices=["oblate", "prolate", "sphere-s2"], default=None,
                   metavar="{oblate,prolate,sphere-s2}",
                   help="initial guess: spheroid of the requested Vhat (default oblate), or "
                        "sphere + amplitude S2")
    p.add_argument("--guess-amplitude", type=float, default=None,
                   help="amplitude of S2 for --guess sphere-s2 (> 0 prolate, < 0 oblate; "
                        "default 0.1)")
    p.add_argument("--guess-harmonics", metavar="L:A,...",
                   help="start from the sphere plus sum A P_L(cos theta), e.g. 2:-0.2,3:0.2 "
                        "(odd L break the up-down symmetry: 2:-0.2,3:0.2 gives a stomatocyte)")
    p.add_argument("--start", metavar="FILE",
                   help="start from a solve or branch JSON (its last converged point)")
    p.add_argument("--cells", type=int, default=256, help="cells of the 1D mesh (default 256)")
    p.add_argument("--degree", type=int, default=2, help="Lagrange degree k >= 1 (default 2)")
    p.add_argument("--grading", type=float, default=0.0, metavar="A",
                   help="mesh grading toward the poles in [0, 1): pole cells are 1 - A times "
                        "the uniform size (default 0)")
    p.add_argument("--json", metavar="FILE", help="write the result as JSON (atomically)")
    if with_volume:
        p.add_argument("--check", action="store_true",
                       help="estimate the discretisation error by solving again on 2x cells "
                            "(without it, solve estimates it on half the cells and warns "
                            "above 1e-6 relative)")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _stability_flags(p):
    p.add_argument("--stability", action="store_true",
                   help="the second variation's unstable directions per Fourier mode, at "
                        "fixed w and at fixed angular momentum (JSON: stability)")
    p.add_argument("--modes", type=int, default=None, metavar="M",
                   help="with --stability: the modes m = 0..M (default 4)")


def _adapt_flags(p):
    p.add_argument("--adapt", type=float, default=None, metavar="TOL",
                   help="adapt the mesh (from --cells, --degree) until the estimated relative "
                        "error of p0 and p_ext (degree + 1 on the same mesh) is below TOL "
                        "(fenics_membrane/studies/adapt.py)")
    p.add_argument("--max-cells", type=int, default=None, metavar="N",
                   help="with --adapt: the budget of cells (default 4096); beyond it the "
                        "result is NOT CONVERGED")



def parser():
    p = _Parser(prog="fenics-membrane", description=TITLE, epilog=EPILOG)
    from .. import __version__
    p.add_argument("--version", action="version", version=f"fenics-membrane {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    s = sub.add_parser("solve", help="solve for one equilibrium shape", epilog=EPILOG)
    _physics(s, with_volume=True)
    _stability_flags(s)
    _adapt_flags(s)
    b = sub.add_parser("branch", help="follow a branch: natural-parameter continuation, or "
                                      "pseudo-arclength through folds (--method arclength)",
                       epilog=EPILOG)
    _physics(b, with_volume=False)
    _stability_flags(b)
    b.add_argument("--parameter", choices=[n.replace("_", "-") for n in PARAMETERS],
                   default="reduced-volume",
                   help="the continuation parameter (default reduced-volume); any other is "
                        "continued at the fixed --reduced-volume (p-ext: the starting shape's; "
                        "p-ext and angular-momentum pose the scene at a given pressure or J)")
    b.add_argument("--from", dest="start_value", type=float, required=True, metavar="X",
                   help="the parameter's first value")
    b.add_argument("--to", dest="stop_value", type=float, required=True, metavar="X",
                   help="the parameter's last value")
    b.add_argument("--step", type=float, required=True,
                   help="positive step size (arclength: the first step, below |to - from|)")
    b.add_argument("--csv", metavar="FILE", help="write the branch as CSV, one row per point")
    b.add_argument("--method", choices=["natural", "arclength"], default="natural",
                   help="natural-parameter continuation (default), or pseudo-arclength, "
                        "which passes folds and locates them (--step is then the first "
                        "arclength step)")
    _adapt_flags(b)
    b.add_argument("--branch-points", action="store_true",
                   help="find where the m = 0 index at fixed w changes along the branch, "
                        "locate and classify it (fold, pitchfork, transcritical; JSON: "
                        "branch_points)")
    b.add_argument("--max-points", type=int, default=None,
                   help="at most this many points (arclength: 400 by default; natural: "
                        "100000, the grid is refused beyond)")
    g = sub.add_parser("diagram", help="every branch over a parameter: deflated continuation "
                                       "from named guesses, no start needed", epilog=EPILOG)
    _physics(g, with_volume=False, unused=UNUSED["diagram"])
    _stability_flags(g)
    g.add_argument("--parameter", choices=["reduced-volume", "w", "rho", "c-kappa", "c0"],
                   default="reduced-volume",
                   help="the parameter (default reduced-volume; the others at the fixed "
                        "--reduced-volume)")
    g.add_argument("--from", dest="start_value", type=float, required=True, metavar="X",
                   help="the parameter's first value")
    g.add_argument("--to", dest="stop_value", type=float, required=True, metavar="X",
                   help="the parameter's last value")
    g.add_argument("--step", type=float, required=True, help="positive step size")
    g.add_argument("--per-start", type=int, default=3,
                   help="deflated solves from each start before the next (default 3)")
    g.add_argument("--max-branches", type=int, default=24,
                   help="stop looking for new branches after this many (default 24)")
    g.add_argument("--search-every", type=int, default=0, metavar="K",
                   help="search from the named guesses again every K values (default 0: "
                        "only at the first; new branches come from the previous solutions)")
    g.add_argument("--generic", action="store_true",
                   help="at the first value, discover's whole search (its generic starts: "
                        "bead chains, waves, sand watches; slower) instead of the named guesses")
    g.add_argument("--passes", default=None, metavar="P,...",
                   help="with --generic, discover's passes there (as discover --passes; "
                        "default: all)")
    _adapt_flags(g)
    g.add_argument("--plot", metavar="STEM",
                   help="draw the diagram (effective energy against the parameter; solid "
                        "stable, dashed unstable with --stability) to STEM.png and STEM.pdf")
    h = sub.add_parser("phase", help="phase diagram: the lowest-energy stable axisymmetric "
                                     "state over (w, Vhat) or (J, Vhat)", epilog=EPILOG)
    _physics(h, with_volume=False, unused=UNUSED["phase"])
    axes = h.add_mutually_exclusive_group(required=True)
    axes.add_argument("--w-values", metavar="W,...", help="comma-separated w (F_w at fixed w)")
    axes.add_argument("--angular-momenta", metavar="J,...",
                      help="comma-separated J (E_J at fixed J: a freely rotating membrane)")
    h.add_argument("--reduced-volumes", required=True, metavar="V,...",
                   help="comma-separated Vhat (each w or J: a diagram from the largest down)")
    h.add_argument("--modes", type=int, default=4,
                   help="Fourier modes m = 0..M of the stability analysis (default 4)")
    h.add_argument("--per-start", type=int, default=None,
                   help="deflated solves from each start (default 3)")
    h.add_argument("--search-every", type=int, default=None, metavar="K",
                   help="search from the named guesses again every K values (default 2)")
    h.add_argument("--rounds", type=int, default=None,
                   help="searches from the unstable m = 0 eigenmodes at the largest Vhat "
                        "(default 3)")
    h.add_argument("--max-it", type=int, default=None,
                   help="iterations of each deflated Newton solve (default 20; diagram's 60 "
                        "finds a few more branches, at 2.5 times the cost)")
    h.add_argument("--full-stability", action="store_true",
                   help="stability of every solution at the grid points (default: in order "
                        "of energy, up to the first stable one; the same answer)")
    h.add_argument("--csv", metavar="FILE", help="write one row per grid point")
    h.add_argument("--plot", metavar="STEM", help="draw the phase diagram to STEM.png/.pdf")
    d = sub.add_parser("discover", help="distinct solutions at one scene, by deflation",
                       epilog=EPILOG)
    _physics(d, with_volume=True, unused=UNUSED["discover"])
    d.add_argument("--max-solutions", type=int, default=40,
                   help="stop after this many distinct solutions (default 40)")
    d.add_argument("--per-start", type=int, default=4,
                   help="deflated solves from each start before the next (default 4)")
    d.add_argument("--passes", default=",".join(DISCOVER_PASSES), metavar="P,...",
                   help=f"the passes after the search from the starts, of "
                        f"{', '.join(DISCOVER_PASSES)} (default: all; 'none': the starts "
                        f"only). The rotation pass (w > 0) costs the most, and finds what "
                        f"no start at the scene reaches")
    _adapt_flags(d)
    w = sub.add_parser("sweep", help="a grid of (w, Vhat), spread over the MPI ranks",
                       epilog=EPILOG)
    _physics(w, with_volume=False, unused=UNUSED["sweep"])
    w.add_argument("--w-values", required=True, metavar="W,...", help="comma-separated w")
    w.add_argument("--reduced-volumes", required=True, metavar="V,...",
                   help="comma-separated Vhat, reached by continuation from 0.95 (with "
                        "--area-difference: from the largest below 1)")
    w.add_argument("--csv", metavar="FILE", help="write one row per grid point")
    f = sub.add_parser("plot", help="figures (PNG and PDF) of a solve or branch JSON",
                       epilog=EPILOG)
    f.add_argument("file", help="a solve or branch JSON")
    f.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    f.add_argument("--x", choices=["reduced-volume", "w"], default=None,
                   help="the branch diagram's abscissa (default: the branch parameter)")
    e = sub.add_parser("export", help="ParaView files (XDMF, and VTX where available) and CSV, "
                       "or the closed surface as STL, PLY or Surface Evolver (--format)",
                       epilog=EPILOG)
    e.add_argument("file", help="a solve or branch JSON")
    e.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    e.add_argument("--point", type=int, default=-1,
                   help="which branch point to write in 3D (default: the last converged)")
    e.add_argument("--n-theta", type=int, default=64,
                   help=f"angles of the surface mesh, 3 to {LIMITS['n_theta']} (default 64; "
                        f"--format fe: 3 to 98)")
    e.add_argument("--format", choices=["stl", "ply", "fe"], default=None,
                   help="the closed triangulated surface alone, as STEM.stl, STEM.ply or a "
                        "Surface Evolver datafile STEM.fe (default: the ParaView files and, "
                        "of a branch, the CSV)")
    c = sub.add_parser("warm", help="compile the forms of every model and term set into "
                       "the form cache, so that later runs start warm", epilog=EPILOG)
    c.add_argument("--degrees", default="2,4", metavar="K,...",
                   help="comma-separated element degrees (default 2,4)")
    c.add_argument("--no-stability", action="store_true",
                   help="leave out the second variation's forms")
    for q in (f, e, c):
        q.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return p

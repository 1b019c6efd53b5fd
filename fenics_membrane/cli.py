"""Equilibrium shapes of fluid membranes: fenics-membrane COMMAND [options] [-petsc_option ...].

commands:
  solve     one equilibrium shape            branch    a branch, natural or pseudo-arclength
  discover  distinct solutions by deflation  sweep     a (w, Vhat) grid over the MPI ranks
  plot      figures of a saved result        export    ParaView files and CSV of a result
  diagram   every branch over a parameter, by deflated continuation (no start needed)
  phase     the lowest-energy stable state over (w, Vhat) or (J, Vhat), over the MPI ranks

PETSc: arguments with one dash (-snes_monitor, -snes_linesearch_type l2,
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
stderr); 130 interrupted by Ctrl-C or SIGTERM (a branch's converged points are saved
first).
"""

import argparse
import math
import os
import re
import signal
import sys

import numpy as np

from .scene import DISCOVER_PASSES, FOUR_PI, PARAMETERS, InputError, discover_passes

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
                        "(fenics_membrane/adapt.py)")
    p.add_argument("--max-cells", type=int, default=None, metavar="N",
                   help="with --adapt: the budget of cells (default 4096); beyond it the "
                        "result is NOT CONVERGED")


def _adapted(args, scene, guess, comm):
    """solve --adapt TOL: the result on the adapted mesh (fenics_membrane/adapt.py)."""
    from . import adapt
    return adapt.adapt(scene, guess, args.adapt, args.guess_amplitude, comm, _budget(args))


def _budget(args):
    """--adapt and --max-cells checked; the budget of cells."""
    from . import adapt
    if args.max_cells is not None and args.adapt is None:
        raise InputError("--max-cells is the budget of --adapt")
    if args.adapt is None:
        return None
    for flag in ("check", "stability"):
        if getattr(args, flag, False):
            raise InputError(f"--adapt estimates its own error and its meshes are not "
                             f"uniform: drop --{flag}")
    max_cells = adapt.MAX_CELLS if args.max_cells is None else args.max_cells
    if not (math.isfinite(args.adapt) and args.adapt > 0):
        raise InputError(f"--adapt must be a positive tolerance, got {args.adapt!r}")
    if not args.cells <= max_cells <= 1_000_000:
        raise InputError(f"--max-cells must lie in [--cells, 1000000], got {max_cells}")
    if args.degree >= 8:
        raise InputError("--adapt estimates with degree + 1: take --degree below 8")
    return max_cells


def _with_stability(args, obj, comm, quiet):
    """--stability: attach the second variation's indices and print one line per point."""
    if not getattr(args, "stability", False):
        return
    from . import stability
    stability.attach(obj, args.modes, comm, args.grading, after_point=lambda: _stop_here(comm))
    if not quiet:
        for res in getattr(obj, "points", [obj]):
            print(stability.summary(res))


def _with_branch_points(args, br, scene, comm, quiet):
    """--branch-points: br with its m = 0 index changes (fenics_membrane/bifurcation.py),
    one line each."""
    if not getattr(args, "branch_points", False):
        return br
    from . import bifurcation
    events = bifurcation.branch_points(br, scene=scene, comm=comm)
    if not quiet:
        for e in events:
            print(bifurcation.summary(e))
        if not events:
            print("no change of the m = 0 index along the branch")
    return bifurcation.record(br, events)


def parser():
    parts = __doc__.split("\n\n")  # title, commands (argparse lists them), the rest
    doc = [parts[0], "\n\n".join(parts[2:])]
    p = _Parser(prog="fenics-membrane", description=doc[0], epilog=doc[1])
    from . import __version__
    p.add_argument("--version", action="version", version=f"fenics-membrane {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    s = sub.add_parser("solve", help="solve for one equilibrium shape", epilog=doc[1])
    _physics(s, with_volume=True)
    _stability_flags(s)
    _adapt_flags(s)
    b = sub.add_parser("branch", help="follow a branch: natural-parameter continuation, or "
                                      "pseudo-arclength through folds (--method arclength)",
                       epilog=doc[1])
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
                                       "from named guesses, no start needed", epilog=doc[1])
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
                                     "state over (w, Vhat) or (J, Vhat)", epilog=doc[1])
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
                       epilog=doc[1])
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
                       epilog=doc[1])
    _physics(w, with_volume=False, unused=UNUSED["sweep"])
    w.add_argument("--w-values", required=True, metavar="W,...", help="comma-separated w")
    w.add_argument("--reduced-volumes", required=True, metavar="V,...",
                   help="comma-separated Vhat, reached by continuation from 0.95 (with "
                        "--area-difference: from the largest below 1)")
    w.add_argument("--csv", metavar="FILE", help="write one row per grid point")
    f = sub.add_parser("plot", help="figures (PNG and PDF) of a solve or branch JSON",
                       epilog=doc[1])
    f.add_argument("file", help="a solve or branch JSON")
    f.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    f.add_argument("--x", choices=["reduced-volume", "w"], default=None,
                   help="the branch diagram's abscissa (default: the branch parameter)")
    e = sub.add_parser("export", help="ParaView files (XDMF, and VTX where available) and CSV",
                       epilog=doc[1])
    e.add_argument("file", help="a solve or branch JSON")
    e.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    e.add_argument("--point", type=int, default=-1,
                   help="which branch point to write in 3D (default: the last converged)")
    e.add_argument("--n-theta", type=int, default=64,
                   help=f"angles of the surface mesh, 3 to {LIMITS['n_theta']} (default 64)")
    c = sub.add_parser("warm", help="compile the forms of every model and term set into "
                       "the form cache, so that later runs start warm", epilog=doc[1])
    c.add_argument("--degrees", default="2,4", metavar="K,...",
                   help="comma-separated element degrees (default 2,4)")
    c.add_argument("--no-stability", action="store_true",
                   help="leave out the second variation's forms")
    for q in (f, e, c):
        q.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return p


def _is_number(token):
    try:
        float(token)
        return True
    except ValueError:
        return False


def _is_petsc(token):
    """-name, not --name, and not a number such as -inf or -1e3 (an option's value)."""
    return token.startswith("-") and not token.startswith("--") and token[1:2].isalpha() \
        and not _is_number(token)


def _split_petsc(argv):
    """Split argv into ours (--long) and PETSc's (-single_dash, each with its value if any).

    A negative number after one of our flags (--w -inf, --guess-amplitude -0.2,
    --w-values -1,2) is that flag's value, joined as --flag=value so that argparse takes
    it so too.
    """
    ours, petsc, i = [], [], 0
    while i < len(argv):
        if _is_petsc(argv[i]):
            has_value = i + 1 < len(argv) and not argv[i + 1].startswith("--") \
                and not _is_petsc(argv[i + 1])
            petsc += argv[i:i + 1 + has_value]
            i += 1 + has_value
        elif argv[i].startswith("--") and "=" not in argv[i] and i + 1 < len(argv) \
                and argv[i + 1].startswith("-") and not argv[i + 1].startswith("--") \
                and not _is_petsc(argv[i + 1]):
            ours.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            ours.append(argv[i])
            i += 1
    return ours, petsc


def _notes(results, comm, limit=12):
    """Diagnoses (closing necks, self-intersection, Vhat = 1) go to stderr, one line each.

    Notes that differ only in their numbers are printed once, with how many points
    share them; at most `limit` lines, then a count of the rest (all are in the JSON).
    """
    if comm.rank != 0:
        return
    groups = {}
    for res in results:
        for note in res.notes:
            key = re.sub(r"[-+]?\d[\d.]*(e[-+]?\d+)?", "#", note)
            groups.setdefault(key, []).append((res, note))
    lines = []
    for items in groups.values():
        res, note = items[0]
        more = f" (and {len(items) - 1} similar)" if len(items) > 1 else ""
        lines.append(f"fenics-membrane: note: Vhat={res.reduced_volume:.6g} w={res.w:.6g}: "
                     f"{note}{more}")
    for line in lines[:limit]:
        print(line, file=sys.stderr)
    if len(lines) > limit:
        print(f"fenics-membrane: note: {len(lines) - limit} more kinds of notes (see the JSON)",
              file=sys.stderr)


def _say(comm, text):
    if comm.rank == 0:
        print(f"fenics-membrane: {text}", file=sys.stderr)


def _check_petsc(petsc):
    """Refuse PETSc options that PETSc rejects or that make no sense (InputError)."""
    from mpi4py import MPI
    from petsc4py import PETSc
    opts = PETSc.Options()

    def trial():
        snes = PETSc.SNES().create(MPI.COMM_SELF)
        try:
            snes.setFromOptions()
            snes.getKSP().setFromOptions()
            rtol, atol, stol, max_it = snes.getTolerances()
            if max_it < 0 or not all(math.isfinite(v) and v >= 0 for v in (rtol, atol, stol)):
                return "tolerances must be finite and >= 0, -snes_max_it >= 0"
            opts.getInt("membrane_serial_below", 0)  # ours (solver.work_comm): an integer
        except PETSc.Error as e:
            kind = {56: "not supported", 62: "invalid argument", 63: "out of range or not "
                    "a number", 86: "unknown type"}.get(e.ierr, "rejected")
            return f"{kind}: PETSc error {e.ierr}"
        finally:
            snes.destroy()
        return None

    if trial() is None:
        return
    # find the culprit: each option alone
    pairs, i = [], 0
    while i < len(petsc):
        has_value = i + 1 < len(petsc) and not _is_petsc(petsc[i + 1])
        pairs.append(petsc[i:i + 1 + has_value])
        i += 1 + has_value
    every = dict(opts.getAll())
    for k in every:
        opts.delValue(k)
    try:
        for pair in pairs:
            opts.insertString(" ".join(pair))
            why = trial()
            for k in dict(opts.getAll()):
                opts.delValue(k)
            if why:
                raise InputError(f"PETSc option {' '.join(pair)}: invalid ({why})")
        raise InputError(f"PETSc options {' '.join(petsc)}: invalid together")
    finally:
        for k, v in every.items():
            opts.setValue(k, v)


def _finite(args, dest, flag=None):
    v = getattr(args, dest, None)
    if v is not None and not math.isfinite(v):
        raise InputError(f"{flag or '--' + dest.replace('_', '-')} must be a finite number, "
                         f"got {v!r}")


def _validate(args, comm):
    """What can be checked before any solve, with the flag's own name in the message."""
    _refuse_unused(args)
    for dest in ("json", "csv", "out", "plot", "start", "file"):
        if getattr(args, dest, None) == "":  # an unset shell variable: not "no output"
            raise InputError(f"--{dest} wants a file name, got ''" if dest != "file"
                             else "FILE wants a file name, got ''")
    for dest in ("guess_amplitude", "step", "start_value", "stop_value"):
        flag = {"start_value": "--from", "stop_value": "--to"}.get(dest)
        _finite(args, dest, flag)
    a = getattr(args, "guess_amplitude", None)
    if a is not None and not abs(a) <= LIMITS["amplitude"]:
        raise InputError(f"--guess-amplitude must lie in [-{LIMITS['amplitude']:g}, "
                         f"{LIMITS['amplitude']:g}], got {a!r}")
    if args.command in ("solve", "branch", "sweep"):
        if a is not None and args.guess != "sphere-s2":
            raise InputError("--guess-amplitude is used only with --guess sphere-s2")
        starts = [f for f, dest in (("--guess", "guess"), ("--start", "start"),
                                    ("--guess-harmonics", "guess_harmonics"))
                  if getattr(args, dest, None)]
        if len(starts) > 1:
            raise InputError(f"{' and '.join(starts)} are two starts: give one")
        args.guess = args.guess or "oblate"
        args.guess_amplitude = 0.1 if a is None else a
    if args.command == "export" and args.point != -1 and api_kind(args.file) == "solve":
        raise InputError(f"--point is for a branch; {args.file} holds one solve")
    if args.command == "plot" and args.x is not None and api_kind(args.file) == "solve":
        raise InputError(f"--x is for a branch diagram; {args.file} holds one solve")
    if getattr(args, "cells", None) is not None and 1 <= args.cells < comm.size:
        raise InputError(f"--cells {args.cells} on {comm.size} ranks: every rank needs a cell "
                         f"(take --cells >= {comm.size})")
    mp = getattr(args, "max_points", None)
    if mp is not None and not 2 <= mp <= LIMITS["max_points"]:
        raise InputError(f"--max-points must lie in [2, {LIMITS['max_points']}], got {mp}")
    for dest in ("max_solutions", "per_start"):
        v = getattr(args, dest, None)
        if v is not None and not 1 <= v <= LIMITS["max_solutions"]:
            raise InputError(f"--{dest.replace('_', '-')} must lie in [1, "
                             f"{LIMITS['max_solutions']}], got {v}")
    if getattr(args, "passes", None) is not None:
        try:
            args.passes = discover_passes(args.passes)
        except ValueError as e:
            raise InputError(f"--passes: {e}") from None
    nt = getattr(args, "n_theta", None)
    if nt is not None and not 3 <= nt <= LIMITS["n_theta"]:
        raise InputError(f"--n-theta must lie in [3, {LIMITS['n_theta']}], got {nt}")


def api_kind(path):
    """'branch' or 'solve' for a result file (the error of load for a bad one)."""
    from . import api
    return "branch" if isinstance(api.load(path), api.Branch) else "solve"


def _harmonics(text, area):
    from . import guesses
    try:
        pairs = [(int(k), float(v)) for k, v in (item.split(":") for item in text.split(","))]
    except ValueError:
        raise InputError(f"--guess-harmonics wants L:A,... got {text!r}") from None
    amps = dict(pairs)
    if len(amps) < len(pairs):  # one amplitude would silently replace the other
        raise InputError(f"--guess-harmonics gives a degree L twice: {text!r}")
    if not amps or any(not 1 <= l <= LIMITS["harmonic"] for l in amps) or \
            not all(math.isfinite(a) and abs(a) <= LIMITS["amplitude"] for a in amps.values()):
        raise InputError(f"--guess-harmonics: degrees L in [1, {LIMITS['harmonic']}] and "
                         f"amplitudes in [-{LIMITS['amplitude']:g}, {LIMITS['amplitude']:g}], "
                         f"got {text!r}")
    return guesses.sphere_harmonics(amps, area)


def _warm(args, comm):
    from . import warm
    from .scene import MAX_DEGREE
    degrees = _floats(args.degrees, "--degrees")
    if not degrees or any(k != int(k) or not 1 <= k <= MAX_DEGREE for k in degrees):
        raise InputError(f"--degrees must be integers in [1, {MAX_DEGREE}], got {args.degrees}")
    say = (lambda k, name, sec: print(f"P{k} {name}: {sec:.2f} s")) \
        if comm.rank == 0 and not args.quiet else None
    # every rank compiles into the same cache; on several ranks rank 0 alone does it
    if comm.rank == 0:
        from mpi4py import MPI
        done = warm.warm([int(k) for k in degrees], not args.no_stability, MPI.COMM_SELF, say)
        if say:
            print(f"the forms of {len(done)} term sets compiled or found in the cache, "
                  f"{sum(d[2] for d in done):.1f} s")
    comm.Barrier()
    return 0


def _outputs(args):
    """The files a command will write, checked before any work."""
    if args.command in ("plot", "export"):
        stem = args.out or os.path.splitext(args.file)[0]
        branch = api_kind(args.file) == "branch"
        if args.command == "export":  # every file, so that none is written if one cannot be
            from . import compat
            ext = ("h5", "xdmf") + (("bp",) if compat.has_vtx() else ())
            return [f"{stem}_{part}.{e}" for part in ("surface", "profile") for e in ext] + \
                ([f"{stem}.csv"] if branch else [])
        return [f"{stem}_{part}.{e}" for part in ("profiles", "surface") +
                (("branch",) if branch else ()) for e in ("png", "pdf")]
    plots = [f"{args.plot}.png", f"{args.plot}.pdf"] if getattr(args, "plot", None) else []
    results = [p for p in (getattr(args, "json", None), getattr(args, "csv", None)) if p]
    # where a result that fails goes when its file exists (_save): checked up front too
    return results + plots + [_beside(p) for p in results if os.path.exists(p)]


def _save(write, obj, path, ok, comm, say=True):
    """write(obj, path, comm), or beside path when obj failed and path already exists
    (and say so, unless say is False). Returns the path written."""
    if not path:
        return None
    if not ok and comm.bcast(os.path.exists(path) if comm.rank == 0 else None, root=0):
        other = _beside(path)
        if say:
            _say(comm, f"note: {path} exists and this result did not converge (or the "
                       f"branch is not complete): written to {other} instead")
        path = other
    write(obj, path, comm)
    return path


def _beside(path):
    from .output import beside
    return beside(path)


def run(argv):
    """Parse, validate and run one command; the PETSc options it inserted are removed
    again at the end (so that run can be called repeatedly in one process)."""
    ours, petsc = _split_petsc(argv)
    args = parser().parse_args(ours)
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    _validate(args, comm)
    from petsc4py import PETSc
    opts = PETSc.Options()
    before = opts.getAll()  # restored at the end (a value given here replaces one set)
    # several ranks with PETSc options: a communicator of their own to agree on a failure
    agree = comm.Dup() if petsc and comm.size > 1 else None
    try:
        if petsc:
            opts.insertString(" ".join(petsc))
            _check_petsc(petsc)
        try:
            code = _run(args, comm)
            if petsc:  # a solve inside may have failed with them and been recovered from
                _drop_failed_solvers(comm)  # (deflation's damped Newton): its objects now
            return code
        except Exception as e:  # options PETSc takes, that this solver cannot run with
            if not petsc:
                raise
            why = _one_line(e) if isinstance(e, PETSc.Error) else None
            if agree is not None:
                why = _failed_alike(agree, why)
                if why is _APART:  # a rank did not fail: main ends them all
                    agree = None
                    raise
            if why is None:
                raise
        _drop_failed_solvers(comm)
        raise InputError(f"PETSc options {' '.join(petsc)}: the solve failed with them "
                         f"({why})")
    finally:
        for key, value in opts.getAll().items():
            if key not in before:
                opts.delValue(key)
            elif value != before[key]:
                opts.setValue(key, before[key])
        if agree is not None:
            agree.Free()


# how long the ranks wait for each other to agree that all failed (_failed_alike)
AGREE_SECONDS = 10.0
_APART = object()


def _failed_alike(agree, why):
    """After the solve raised on this rank (several ranks, PETSc options given): rank 0's
    why (its PETSc error on one line, or None for an error of another kind) on every rank
    if every rank raised too, else _APART. A failure inside PETSc is collective: on the
    serial path rank 0's error reaches the other ranks (solver.work_comm), on the shared
    mesh each rank fails in the same call. Agreement is a nonblocking barrier on a
    communicator of its own (no collective of the solve can match it) that every rank must
    reach within AGREE_SECONDS."""
    import time
    req = agree.Ibarrier()
    deadline = time.monotonic() + AGREE_SECONDS
    while not req.Test():
        if time.monotonic() > deadline:
            return _APART
        time.sleep(0.005)
    return agree.bcast(why, root=0)


def _run(args, comm):
    from . import api, output
    from .scene import Scene
    output.check_writable(_outputs(args), comm)
    if args.command in ("plot", "export"):
        return _post(args, api, comm)
    if args.command == "warm":
        return _warm(args, comm)
    if args.command == "sweep":
        return _sweep(args, api, comm)
    if args.command == "phase":
        return _phase(args, api, comm)
    if args.command == "discover" and args.reduced_volume is None:
        raise InputError("discover needs --reduced-volume")
    quiet = args.quiet or comm.rank != 0
    vhat, w = args.reduced_volume, args.w
    if args.command == "solve" and vhat is None:
        if args.p_ext is None:
            raise InputError("solve needs --reduced-volume (or --p-ext)")
        vhat = 0.9
    if args.p_ext is not None and vhat == 1:
        raise InputError("with --p-ext, --reduced-volume picks the starting shape: take it "
                         "below 1 (at 1 the sphere is the only shape)")
    if args.command in ("branch", "diagram") and args.parameter == "w" and vhat == 1:
        raise InputError("branch --parameter w at --reduced-volume 1: a rotating sphere is "
                         "no equilibrium (take Vhat < 1)")
    physics = {k: getattr(args, k) for k in ("rho", "c_kappa", "c0", "area", "p_ext",
                                             "angular_momentum", "alpha")}
    physics["reduced_area_difference"] = args.area_difference
    if args.command in ("branch", "diagram"):
        if args.parameter == "w" and args.angular_momentum is not None:
            raise InputError("branch --parameter w cannot take --angular-momentum (w is then an unknown)")
        if args.parameter == "reduced-volume" and args.p_ext is not None:
            raise InputError("branch --parameter reduced-volume cannot take --p-ext (it fixes the volume)")
        if args.parameter == "reduced-volume":
            if vhat is not None:
                raise InputError("branch --parameter reduced-volume takes --from, not --reduced-volume")
            vhat = args.start_value
        else:
            name = args.parameter.replace("-", "_")
            if vhat is None:
                raise InputError(f"branch --parameter {args.parameter} needs --reduced-volume"
                                 + (" (the starting shape's)" if name == "p_ext" else ""))
            given = w if name == "w" else physics[name]
            if given is not None and given != Scene.__dataclass_fields__[name].default:
                flag = "area-difference" if name == "reduced_area_difference" else args.parameter
                raise InputError(f"branch --parameter {args.parameter} takes --from, not "
                                 f"--{flag}")
            if name == "w":
                w = args.start_value
            else:
                physics[name] = args.start_value
    try:
        scene = Scene(reduced_volume=vhat, w=w, cells=args.cells, degree=args.degree,
                      grading=args.grading, **physics)
    except InputError as e:
        raise InputError(f"--from: {e}" if args.command == "branch" and
                         str(e).startswith(args.parameter) else str(e)) from None
    if args.command == "discover":
        return _discover(args, scene, comm, quiet)
    if args.command == "diagram":
        return _diagram(args, api, scene, comm, quiet)
    if getattr(args, "modes", None) is not None:
        if not args.stability:
            raise InputError("--modes needs --stability")
        if not 0 <= args.modes <= LIMITS["modes"]:
            raise InputError(f"--modes must be an integer in [0, {LIMITS['modes']}], "
                             f"got {args.modes}")
    elif getattr(args, "stability", False):
        args.modes = 4
    if getattr(args, "stability", False) and args.c_kappa == 0:
        raise InputError("--stability needs --c-kappa > 0: without bending the discrete second "
                         "variation has spurious modes (its index depends on the mesh)")
    if getattr(args, "branch_points", False) and (
            args.c_kappa == 0 or scene.p_ext is not None or scene.angular_momentum is not None):
        # SC (any c0), BC and ADE: the m = 0 second variation at fixed w has the model's
        # constraint dM = 0 (BC) or rank-one term k (dM)^2 (ADE): tests/test_ade_stability_fd.py
        raise InputError("--branch-points works at given Vhat and w with --c-kappa > 0 (it "
                         "uses the m = 0 second variation at fixed w)")
    guess = api.load_start(args.start) if args.start else args.guess
    if args.guess_harmonics:
        guess = _harmonics(args.guess_harmonics, scene.area)
    # 1e-9: a converged start's area holds to its own checks' tolerance, not to 1e-12
    if args.start and abs(guess.area / scene.area - 1) > 1e-9 and comm.rank == 0 and not quiet:
        print(f"fenics-membrane: note: --start {args.start} has area {guess.area:.6g}: "
              f"rescaled to {scene.area:.6g} (the scaling remark, README)", file=sys.stderr)
    if args.command in ("solve", "branch"):
        _budget(args)  # before any solve
    if args.command == "solve" and args.adapt is not None:
        res = _adapted(args, scene, guess, comm)
        if not quiet:
            print(res.summary())
        _notes([res], comm)
        _save(api.save_json, res, args.json, res.converged, comm)
        return 0 if res.converged else 1
    if args.command == "solve":
        res = api.solve(scene, guess, args.guess_amplitude, comm, check=args.check,
                        estimate=True)
        if not quiet:
            print(res.summary())
        _with_stability(args, res, comm, quiet)
        _notes([res], comm)
        _save(api.save_json, res, args.json, res.converged, comm)
        return 0 if res.converged else 1
    return _branch(args, api, scene, guess, comm, quiet)


def _branch(args, api, scene, guess, comm, quiet):
    name = args.parameter.replace("-", "_")
    if not args.step > 0:
        raise InputError(f"--step must be positive, got {args.step!r}")
    try:
        scene.with_(**{name: args.stop_value})
    except InputError as e:
        raise InputError(f"--to: {e}") from None
    span = abs(args.stop_value - args.start_value)
    max_points = args.max_points
    if args.method == "arclength":
        if not args.step < span:
            raise InputError(f"--step {args.step!r} must be below |--to - --from| = {span:.6g} "
                             f"(arclength takes its first step by natural continuation)")
        if args.step < 1e-9 * max(1.0, abs(args.start_value)):
            raise InputError(f"--step {args.step!r} is too small to move the parameter")
        max_points = max_points or 400
    else:
        max_points = max_points or api.MAX_POINTS
        if not span / args.step < max_points:
            raise InputError(f"--step {args.step!r} from --from {args.start_value!r} to --to "
                             f"{args.stop_value!r} makes more than {max_points} points "
                             f"(--max-points)")

    def progress(i, n, res):
        _stop_here(comm)
        if not quiet and sys.stderr.isatty():
            print(f"\r point {i + 1}/{n}  {args.parameter}={getattr(res, name):.6g}  "
                  f"its={res.newton_iterations}", end="", file=sys.stderr, flush=True)

    try:
        if args.method == "arclength":
            br = api.arclength(scene, args.parameter, args.start_value, args.stop_value,
                               args.step, guess, args.guess_amplitude, comm,
                               max_points=max_points, progress=progress)
        else:
            br = api.branch(scene, args.parameter, args.start_value, args.stop_value, args.step,
                            guess, args.guess_amplitude, comm, progress=progress,
                            max_points=max_points)
    except api.Interrupted as e:
        saved = " and ".join(p for p in _write_branch(args, api, e.partial, comm, False) if p)
        _say(comm, f"interrupted: {len(e.partial.points)} converged points"
                   + (f" saved to {saved}" if saved else " (nothing saved: no --json, --csv)"))
        return 130
    if args.adapt is not None:  # every point again on its own adapted mesh
        from . import adapt
        try:
            br = adapt.adapt_branch(br, scene, args.adapt, comm, _budget(args))
        except KeyboardInterrupt:  # the points are converged on their first mesh: save them
            br.completed = False
            saved = " and ".join(p for p in _write_branch(args, api, br, comm, False) if p)
            _say(comm, f"interrupted in the mesh adaptation: {len(br.points)} points (not "
                       f"adapted)" + (f" saved to {saved}" if saved else
                                      " (nothing saved: no --json, --csv)"))
            return 130
    try:  # from here on the points are computed: an interrupt saves them
        if not quiet:
            if sys.stderr.isatty():
                print(file=sys.stderr)
            for res in br.points:
                print(res.summary())
            for fold in br.folds:
                print(fold["note"])
            print(f"branch {'completed' if br.completed else 'NOT completed'}: "
                  f"{len(br.points)} points", flush=True)
        _with_stability(args, br, comm, quiet)
        br = _with_branch_points(args, br, scene, comm, quiet)
    except KeyboardInterrupt:  # the points are converged: save them, as above
        saved = " and ".join(p for p in (_save(api.save_json, br, args.json, False, comm, False),
                                         _save(api.save_csv, br, args.csv, False, comm, False))
                             if p)
        _say(comm, f"interrupted in the stability analysis: {len(br.points)} points"
                   + (f" saved to {saved} (stability null where not computed)" if saved
                      else " (nothing saved: no --json, --csv)"))
        return 130
    _notes(br.points, comm)
    _write_branch(args, api, br, comm)
    return 0 if br.completed else 1


def _write_branch(args, api, br, comm, say=True):
    return (_save(api.save_json, br, args.json, br.completed, comm, say),
            _save(api.save_csv, br, args.csv, br.completed, comm, say))


def _floats(text, name):
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{name} wants comma-separated numbers, got {text!r}") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise InputError(f"{name} wants finite numbers, got {text!r}")
    if len(vals) > 10000:
        raise InputError(f"{name}: at most 10000 values")
    return vals


def _sweep(args, api, comm):
    from .scene import Scene
    from . import sweep
    from .results import write_json
    ws = _floats(args.w_values, "--w-values")
    vs = _floats(args.reduced_volumes, "--reduced-volumes")
    scene = Scene(reduced_volume=max(vs), rho=args.rho, c_kappa=args.c_kappa, c0=args.c0,
                  area=args.area, cells=args.cells, degree=args.degree, grading=args.grading,
                  reduced_area_difference=args.area_difference, alpha=args.alpha)
    for v in vs:
        try:
            scene.with_(reduced_volume=v)
        except InputError as e:
            raise InputError(f"--reduced-volumes: {e}") from None
    for w in ws:
        try:
            scene.with_(w=w)
        except InputError as e:
            raise InputError(f"--w-values: {e}") from None
    res = sweep.sweep(scene, ws, vs, args.guess, comm=comm, amplitude=args.guess_amplitude)
    points = [p for row in res["points"] for p in row if p is not None]
    if comm.rank == 0 and not args.quiet:
        for w, row in zip(res["w"], res["points"]):
            print(f"w = {w:g}: " + "  ".join(
                f"{v:g}: {'-' if p is None else f'p0={p.p0:.8g}'}"
                + ("" if p is None or p.area_difference_multiplier is None
                   else f" mu={p.area_difference_multiplier:.8g}") for v, p in zip(vs, row)))
        print(f"{len(points)} of {len(ws) * len(vs)} grid points on {comm.size} rank(s)")
    ok = len(points) == len(ws) * len(vs)
    _save(lambda r, path, c: write_json(path, "sweep", lambda: sweep.as_dict(r), c), res,
          args.json, ok, comm)
    _save(api.save_csv, points, args.csv, ok, comm)
    return 0 if ok else 1


def _phase(args, api, comm):
    from . import phase
    from .scene import Scene
    vs = _floats(args.reduced_volumes, "--reduced-volumes")
    axis = "w" if args.w_values is not None else "angular_momentum"
    vals = _floats(args.w_values if axis == "w" else args.angular_momenta,
                   "--w-values" if axis == "w" else "--angular-momenta")
    if not 0 <= args.modes <= LIMITS["modes"]:
        raise InputError(f"--modes must be an integer in [0, {LIMITS['modes']}]")
    if args.per_start is not None and not 1 <= args.per_start <= LIMITS["max_solutions"]:
        raise InputError(f"--per-start must be an integer in [1, {LIMITS['max_solutions']}]")
    for flag, v in (("--search-every", args.search_every), ("--rounds", args.rounds)):
        if v is not None and v < 0:
            raise InputError(f"{flag} must be >= 0")
    if args.max_it is not None and not 1 <= args.max_it <= 200:
        raise InputError("--max-it must be an integer in [1, 200]")
    scene = Scene(reduced_volume=max(vs), rho=args.rho, c_kappa=args.c_kappa, c0=args.c0,
                  area=args.area, cells=args.cells, degree=args.degree, grading=args.grading,
                  reduced_area_difference=args.area_difference, alpha=args.alpha)
    for v in vs:
        if not v < 1:
            raise InputError(f"--reduced-volumes: {v!r}: take values below 1 (at 1 only the "
                             f"sphere, whose stability is not computed)")
        scene.with_(reduced_volume=v)
    for v in vals:
        scene.with_(**{axis: v})
    quiet = args.quiet or comm.rank != 0

    def progress(i, n, v):  # on every rank after each round of rows (phase.phase)
        _stop_here(comm)
        if i is not None and not quiet and sys.stderr.isatty():
            print(f"\r {axis} = {v:g} done (rank {comm.rank})", end="", file=sys.stderr,
                  flush=True)

    ph = phase.phase(scene, vs, **{("w_values" if axis == "w" else "angular_momenta"): vals},
                     comm=comm, modes=args.modes, per_start=args.per_start,
                     search_every=args.search_every, rounds=args.rounds, max_it=args.max_it,
                     lazy=not args.full_stability, progress=progress)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for p in ph["points"]:
            fixed = "stable_fixed_w" if axis == "w" else "stable_fixed_J"
            state = "stable" if p[fixed] else ("UNSTABLE" if p[fixed] is not None else "-")
            print(f"{axis}={p[axis]:g} Vhat={p['reduced_volume']:g}: {p['class']} ({state}; "
                  f"{p['solutions']} solutions, {p.get('checked')} checked, {p['stable_solutions']} of "
                  f"them stable)"
                  + (f"  {p['note']}" if p.get("note") else ""))
    ok = all(p["converged"] for p in ph["points"])
    _save(phase.save_json, ph, args.json, ok, comm)
    _save(phase.save_csv, ph, args.csv, ok, comm)
    if args.plot:
        from .output import on_root

        def figure():
            from . import plotting
            plotting.save(phase.plot(ph).figure, args.plot)
        on_root(figure, comm, "the phase diagram's figure")
    return 0 if ok else 1


def _diagram(args, api, scene, comm, quiet):
    from . import diagram
    name = args.parameter.replace("-", "_")
    for flag, v in (("--per-start", args.per_start), ("--max-branches", args.max_branches)):
        if not 1 <= v <= LIMITS["max_solutions"]:
            raise InputError(f"{flag} must be an integer in [1, {LIMITS['max_solutions']}]")
    if args.search_every < 0:
        raise InputError("--search-every must be >= 0")
    if args.passes is not None and not args.generic:
        raise InputError("--passes names discover's passes, run only with --generic")
    try:
        scene.with_(**{name: args.stop_value})
    except InputError as e:
        raise InputError(f"--to: {e}") from None
    values = api.grid(args.start_value, args.stop_value, args.step, LIMITS["max_points"])

    def progress(value, n, res):
        _stop_here(comm)
        if not quiet and sys.stderr.isatty():
            print(f"\r {args.parameter}={value:.6g}: {n} branches", end="", file=sys.stderr,
                  flush=True)

    budget = _budget(args)
    d = diagram.diagram(scene, args.parameter, values, comm=comm, per_start=args.per_start,
                        max_branches=args.max_branches, search_every=args.search_every,
                        progress=progress, generic=args.generic, passes=args.passes)
    if args.adapt is not None:  # every point again on its own adapted mesh
        from . import adapt
        for b in d["branches"]:
            b["points"] = adapt.adapt_branch(api.Branch(name, True, b["points"]), scene,
                                             args.adapt, comm, budget).points
    if getattr(args, "stability", False):
        for b in d["branches"]:
            _with_stability(args, api.Branch(name, True, b["points"]), comm, True)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for i, b in enumerate(d["branches"]):
            pts = b["points"]
            print(f"branch {i} ({b['class']}): {len(pts)} points, {args.parameter} "
                  f"{getattr(pts[0], name):.6g} .. {getattr(pts[-1], name):.6g}, p0 "
                  f"{pts[0].p0:.8g} .. {pts[-1].p0:.8g}"
                  + (f"; ends: {b['ended']}" if b["ended"] else ""))
        print(f"{len(d['branches'])} branches")
    ok = bool(d["branches"])
    _save(diagram.save_json, d, args.json, ok, comm)
    if args.plot and ok:
        from .output import on_root

        def figure():
            from . import plotting
            ax = diagram.plot(d)
            plotting.save(ax.figure, args.plot)
        on_root(figure, comm, "the diagram's figure")
    return 0 if ok else 1


def _discover(args, scene, comm, quiet):
    from . import api, deflation
    from .results import write_json

    def progress(i, name, res):
        if not quiet and sys.stderr.isatty():
            print(f"\r found {i} (from {name})", end="", file=sys.stderr, flush=True)

    budget = _budget(args)
    if scene.reduced_volume == 1:  # only the sphere (see api._sphere)
        found = [api.solve(scene, comm=comm)]
        found = [r for r in found if r.converged]
    else:
        try:
            found = deflation.discover(scene, max_solutions=args.max_solutions,
                                       per_start=args.per_start, comm=comm, progress=progress,
                                       passes=args.passes)
        except deflation.Interrupted as e:
            saved = _save(lambda f, path, c: write_json(
                path, "solutions", lambda: {"solutions": [r.as_dict() for r in f]}, c), e.found,
                args.json, False, comm, say=False)
            _say(comm, f"interrupted: {len(e.found)} solutions found"
                       + (f", saved to {saved}" if saved else ""))
            return 130
    if args.adapt is not None:  # each on its own adapted mesh; two that become one, once
        from . import adapt
        found, _ = adapt.adapt_results(found, scene, args.adapt, comm, budget)
        found = adapt.distinct(found, 10 * args.adapt)
    embedded = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    other = len(found) - len(embedded)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for res in found:
            kind = "" if res in embedded else \
                "  [not a membrane: " + ("crosses the axis" if res.crosses_axis else
                                         "intersects itself") + "]"
            print(res.summary() + kind)
        print(f"{len(embedded)} distinct embedded solutions"
              + (f"; {other} more that cross the axis or intersect themselves (solutions of "
                 f"the equations, not membranes)" if other else ""))
    _notes(found, comm)
    _save(lambda f, path, c: write_json(
        path, "solutions", lambda: {"solutions": [r.as_dict() for r in f],
                                    "embedded": len(embedded)}, c),
        found, args.json, bool(embedded), comm)
    return 0 if embedded else 1


def _post(args, api, comm):
    """plot and export: figures and files from a saved solve or branch."""
    from .output import on_root
    obj = api.load(args.file)
    stem = args.out or os.path.splitext(args.file)[0]
    points = obj.points if isinstance(obj, api.Branch) else [obj]
    converged = [p for p in points if p.converged]
    if not converged:
        raise InputError(f"{args.file} holds no converged solution")
    for p in converged:  # what the figures and files draw: a hand-edited file may lack it
        try:
            n = {np.asarray(p.profile[k], dtype=float).shape for k in ("s", "r", "z", "psi",
                                                                         "kappa")}
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{args.file}: a point's profile is incomplete or not numbers "
                             f"({type(e).__name__}: {e})") from None
        if len(n) != 1 or len(n.pop()) != 1:
            raise InputError(f"{args.file}: a point's profile needs s, r, z, psi, kappa of "
                             f"one length")
    written = []
    if args.command == "export":
        from . import paraview
        if isinstance(obj, api.Branch):
            if not -len(points) <= args.point < len(points):
                raise InputError(f"--point {args.point}: the branch has {len(points)} points")
            one = points[args.point] if args.point != -1 else converged[-1]
        else:
            one = obj
        if not one.converged:
            _say(comm, f"warning: the exported point did not converge ({one.reason}): its "
                       f"files show no solution")
        if isinstance(obj, api.Branch):
            api.save_csv(obj, f"{stem}.csv", comm)
            written.append(f"{stem}.csv")
        written += paraview.write_surface(one, f"{stem}_surface", args.n_theta, comm)
        written += paraview.write_profile(one, f"{stem}_profile", comm)
    else:
        def figures():
            from . import plotting
            out = []
            plt = plotting._pyplot()
            pick = converged if len(converged) <= 8 else \
                [converged[i] for i in np.linspace(0, len(converged) - 1, 8).round().astype(int)]
            x = {"reduced-volume": "reduced_volume", "w": "w", None: None}[args.x] or \
                (obj.parameter if isinstance(obj, api.Branch) else "reduced_volume")
            label = x if isinstance(obj, api.Branch) else "reduced_volume"
            try:
                ax = plotting.plot_profiles(pick, label=label)
                ax.set_title(_title(converged[-1], x))
                out += plotting.save(ax.figure, f"{stem}_profiles")
                ax = plotting.plot_surface(converged[-1])
                ax.set_title(_title(converged[-1], None))
                out += plotting.save(ax.figure, f"{stem}_surface")
                if isinstance(obj, api.Branch):
                    axes = plotting.plot_branch(converged, x=x)
                    axes[0].figure.suptitle(_title(converged[-1], x))
                    out += plotting.save(axes[0].figure, f"{stem}_branch")
            finally:
                plt.close("all")
            return out
        written = on_root(figures, comm, f"{stem}_*.png")
    if comm.rank == 0 and not args.quiet:
        for name in written:
            print(f"wrote {name}")
    return 0


def _drop_failed_solvers(comm):
    """Destroy now, quietly, the PETSc objects of a solve that failed inside PETSc: on PETSc
    3.22 (Debian 13) destroying them fails again (a Jacobi PC that never set up pops a read
    lock it never took) and prints PETSc's call stack, at exit or wherever Python's
    collector meets them, after the one line that says what went wrong. Collective on comm
    (on several ranks the shared mesh's solvers live on it; every rank failed alike)."""
    import gc
    import io

    from petsc4py import PETSc
    hook, stderr = sys.unraisablehook, sys.stderr
    # (petsc4py's destructor prints the error to sys.stderr, then reports it unraisable)
    sys.unraisablehook, sys.stderr = (lambda *args: None), io.StringIO()
    PETSc.Sys.pushErrorHandler("ignore")
    try:
        gc.collect()
        for c in (PETSc.COMM_SELF,) + ((comm,) if comm.size > 1 else ()):
            try:
                PETSc.garbage_cleanup(c)
            except PETSc.Error:
                pass
    finally:
        PETSc.Sys.popErrorHandler()
        sys.unraisablehook, sys.stderr = hook, stderr


def _one_line(e):
    """An exception's message on one line: a PETSc error's is its code and last line
    (the reason; the lines between are PETSc's call stack)."""
    lines = [re.sub(r"^\[\d+\]\s*", "", x).strip() for x in str(e).splitlines()]
    lines = [x for x in lines if x]
    if len(lines) <= 1:
        return lines[0] if lines else ""
    return f"{lines[0]}: {lines[-1]}"


def _title(res, varying):
    parts = [("reduced_volume", r"$\hat V$ = %.3g"), ("w", "w = %.3g"), ("c_kappa", r"$c_\kappa$ = %g")]
    return ", ".join(fmt % getattr(res, k) for k, fmt in parts if k != varying)


def console():
    """The command's entry point: main, then SLEPc and PETSc ended on every rank at once
    (compat.finalize_petsc: petsc4py's exit could hang one rank)."""
    from mpi4py import MPI

    from . import compat
    code = main()
    compat.finalize_petsc(MPI.COMM_WORLD)
    return code


def main(argv=None):
    """Run the CLI; errors are one line on stderr, printed once (by rank 0)."""
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    argv = sys.argv[1:] if argv is None else argv
    previous = _on_sigterm()
    try:
        return run(argv)
    except InputError as e:  # raised on every rank alike (validation, output.on_root)
        _say(comm, f"error: {e}")
        return 2
    except KeyboardInterrupt:
        _say(comm, "interrupted")
        return 130
    except Exception as e:  # a failure of ours: one line, unless debugging
        if os.environ.get("FENICS_MEMBRANE_DEBUG"):
            raise
        where = f" on rank {comm.rank}" if comm.size > 1 else ""
        if comm.rank == 0 or comm.size > 1:
            print(f"fenics-membrane: internal error{where}: {type(e).__name__}: "
                  f"{_one_line(e)} (set FENICS_MEMBRANE_DEBUG=1 for a traceback)",
                  file=sys.stderr)
        if comm.size > 1:  # the other ranks may wait in a collective: end them
            sys.stderr.flush()
            comm.Abort(1)
        return 1
    finally:
        for sig, handler in (previous or {}).items():
            signal.signal(sig, handler)


_PENDING = [False]  # a signal arrived on this rank (several ranks: not yet acted on)


def _interrupt(signum, frame):
    """Serial: Ctrl-C at once. On several ranks an exception in one rank while another
    waits in a collective would hang both, so the first signal only marks the rank, and
    the run stops at the next point of a branch, on every rank together (_stop_here);
    a second signal stops at once."""
    from mpi4py import MPI

    from . import interrupt
    if MPI.COMM_WORLD.size == 1 or _PENDING[0]:
        interrupt.pending = True
        raise KeyboardInterrupt
    _PENDING[0] = True
    _drop_terminal_stdout()


def _drop_terminal_stdout():
    """Under mpirun a rank's stdout is a pseudo-terminal that mpirun stops reading once it
    passes on Ctrl-C: the rank's next write (a -snes_monitor line) then blocks until the
    kill, short of the point where it would save (measured: Open MPI 4 with -snes_monitor,
    3 runs in 8 saved nothing, each stuck in write(1)). So from the first signal on, a
    terminal stdout goes to /dev/null; a file or a pipe is kept (stderr, where the run
    says it was interrupted, is a pipe under mpirun, and is read to the end)."""
    if not os.isatty(1):  # (no flush first: that write could block too)
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
    finally:
        os.close(null)


def _stop_here(comm):
    """A safe point (after a branch point): KeyboardInterrupt on every rank if any rank
    was signalled."""
    from mpi4py import MPI
    if comm.size > 1 and comm.allreduce(_PENDING[0], op=MPI.LOR):
        raise KeyboardInterrupt


def _on_sigterm():
    """SIGTERM (what mpirun sends its ranks on Ctrl-C, and kill's default) is handled as
    Ctrl-C, and SIGINT by the same handler (see _interrupt; it also marks the interrupt for
    the solver, interrupt.py): a branch saves its converged points. Returns the previous
    handlers."""
    from . import interrupt
    _PENDING[0] = interrupt.pending = False
    sigs = [signal.SIGTERM, signal.SIGINT]
    try:
        return {s: signal.signal(s, _interrupt) for s in sigs}
    except ValueError:  # not the main thread
        return None

"""Command line: `fenics-membrane solve ...` and `fenics-membrane branch ...`.

Arguments with one leading dash (-snes_monitor, -pc_factor_mat_solver_type mumps)
go to the PETSc options database. Exit status: 0 success, 1 not converged or
not completed (the JSON is still written), 2 bad input.
"""

import argparse
import math

import numpy as np
import os
import sys

from .scene import FOUR_PI, InputError


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise InputError(message)


def _physics(p, with_volume):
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
    p.add_argument("--area", type=float, default=FOUR_PI, help="area A (default 4 pi)")
    p.add_argument("--guess", choices=["oblate", "prolate", "sphere-s2"], default="oblate",
                   help="initial guess: spheroid of the requested Vhat, or sphere + amplitude S2")
    p.add_argument("--guess-amplitude", type=float, default=0.1,
                   help="amplitude of S2 for --guess sphere-s2 (> 0 prolate, < 0 oblate)")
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
    p.add_argument("--json", metavar="FILE", help="write the result as JSON")
    if with_volume:
        p.add_argument("--check", action="store_true",
                       help="estimate the discretisation error by solving again on 2x cells")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _stability_flags(p):
    p.add_argument("--stability", action="store_true",
                   help="the second variation's unstable directions per Fourier mode, at "
                        "fixed w and at fixed angular momentum (JSON: stability)")
    p.add_argument("--modes", type=int, default=4, metavar="M",
                   help="with --stability: the modes m = 0..M (default 4)")


def _with_stability(args, obj, comm, quiet):
    """--stability: attach the second variation's indices and print one line per point."""
    if not getattr(args, "stability", False):
        return
    from . import stability
    stability.attach(obj, args.modes, comm, args.grading)
    if not quiet:
        for res in getattr(obj, "points", [obj]):
            print(stability.summary(res))


def parser():
    p = _Parser(prog="fenics-membrane", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solve", help="solve for one equilibrium shape")
    _physics(s, with_volume=True)
    _stability_flags(s)
    b = sub.add_parser("branch", help="follow a branch by natural-parameter continuation")
    _physics(b, with_volume=False)
    _stability_flags(b)
    b.add_argument("--parameter", choices=["reduced-volume", "w"], default="reduced-volume")
    b.add_argument("--from", dest="start_value", type=float, required=True)
    b.add_argument("--to", dest="stop_value", type=float, required=True)
    b.add_argument("--step", type=float, required=True, help="positive step size")
    b.add_argument("--csv", metavar="FILE", help="write the branch as CSV, one row per point")
    b.add_argument("--method", choices=["natural", "arclength"], default="natural",
                   help="natural-parameter continuation (default), or pseudo-arclength, "
                        "which passes folds (--step is then the first arclength step)")
    b.add_argument("--max-points", type=int, default=400, help="arclength: at most this many")
    d = sub.add_parser("discover", help="distinct solutions at one scene, by deflation")
    _physics(d, with_volume=True)
    d.add_argument("--max-solutions", type=int, default=12)
    d.add_argument("--per-start", type=int, default=4,
                   help="deflated solves from each start before the next (default 4)")
    w = sub.add_parser("sweep", help="a grid of (w, Vhat), spread over the MPI ranks")
    _physics(w, with_volume=False)
    w.add_argument("--w-values", required=True, metavar="W,...", help="comma-separated w")
    w.add_argument("--reduced-volumes", required=True, metavar="V,...",
                   help="comma-separated Vhat, reached by continuation from 0.95")
    w.add_argument("--csv", metavar="FILE", help="write one row per grid point")
    f = sub.add_parser("plot", help="figures (PNG and PDF) of a solve or branch JSON")
    f.add_argument("file", help="a solve or branch JSON")
    f.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    f.add_argument("--x", choices=["reduced-volume", "w"], default=None,
                   help="the branch diagram's abscissa (default: the branch parameter)")
    e = sub.add_parser("export", help="ParaView files (XDMF, and VTX where available) and CSV")
    e.add_argument("file", help="a solve or branch JSON")
    e.add_argument("--out", metavar="STEM", help="file name stem (default: the JSON's)")
    e.add_argument("--point", type=int, default=-1,
                   help="which branch point to write in 3D (default: the last converged)")
    e.add_argument("--n-theta", type=int, default=64, help="angles of the surface mesh")
    for q in (f, e):
        q.add_argument("--quiet", action="store_true", help="print nothing but errors")
    return p


def _is_petsc(token):
    return token.startswith("-") and not token.startswith("--") and token[1:2].isalpha()


def _split_petsc(argv):
    """Split argv into ours (--long) and PETSc's (-single_dash, each with its value if any)."""
    ours, petsc, i = [], [], 0
    while i < len(argv):
        if _is_petsc(argv[i]):
            has_value = i + 1 < len(argv) and not argv[i + 1].startswith("--") \
                and not _is_petsc(argv[i + 1])
            petsc += argv[i:i + 1 + has_value]
            i += 1 + has_value
        else:
            ours.append(argv[i])
            i += 1
    return ours, petsc


def _notes(results, comm):
    """Diagnoses (closing necks, self-intersection, Vhat = 1) go to stderr, one line each."""
    if comm.rank == 0:
        for res in results:
            for note in res.notes:
                print(f"fenics-membrane: note: Vhat={res.reduced_volume:.6g} w={res.w:.6g}: {note}",
                      file=sys.stderr)


def run(argv):
    ours, petsc = _split_petsc(argv)
    args = parser().parse_args(ours)
    from petsc4py import PETSc
    if petsc:
        PETSc.Options().insertString(" ".join(petsc))

    from . import api
    from .scene import Scene
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    if args.command in ("plot", "export"):
        return _post(args, api, comm)
    if args.command == "sweep":
        return _sweep(args, api, comm)
    if args.command == "discover" and args.reduced_volume is None:
        raise InputError("discover needs --reduced-volume")
    quiet = args.quiet or comm.rank != 0
    vhat, w = args.reduced_volume, args.w
    if args.command == "solve" and vhat is None:
        if args.p_ext is None:
            raise InputError("solve needs --reduced-volume (or --p-ext)")
        vhat = 0.9
    if args.command == "branch":
        if args.parameter == "w" and args.angular_momentum is not None:
            raise InputError("branch --parameter w cannot take --angular-momentum (w is then an unknown)")
        if args.parameter == "reduced-volume" and args.p_ext is not None:
            raise InputError("branch --parameter reduced-volume cannot take --p-ext (it fixes the volume)")
        if args.parameter == "w":
            if vhat is None:
                raise InputError("branch --parameter w needs --reduced-volume")
            w = args.start_value
        else:
            if vhat is not None:
                raise InputError("branch --parameter reduced-volume takes --from, not --reduced-volume")
            vhat = args.start_value
    scene = Scene(reduced_volume=vhat, w=w, rho=args.rho, c_kappa=args.c_kappa,
                  area=args.area, cells=args.cells, degree=args.degree, grading=args.grading,
                  p_ext=args.p_ext,
                  angular_momentum=args.angular_momentum)
    guess = api.load_start(args.start) if args.start else args.guess
    if args.guess_harmonics and not args.start:
        from . import guesses
        try:
            amps = {int(k): float(v) for k, v in
                    (item.split(":") for item in args.guess_harmonics.split(","))}
        except ValueError:
            raise InputError(f"--guess-harmonics wants L:A,... got {args.guess_harmonics!r}")
        if any(l < 1 for l in amps) or not all(math.isfinite(a) for a in amps.values()):
            raise InputError("--guess-harmonics: degrees L >= 1 and finite amplitudes")
        guess = guesses.sphere_harmonics(amps, scene.area)
    if args.command == "discover":
        return _discover(args, scene, comm, quiet)
    if getattr(args, "stability", False) and args.modes < 0:
        raise InputError(f"--modes must be a non-negative integer, got {args.modes}")
    if args.command == "solve":
        res = api.solve(scene, guess, args.guess_amplitude, comm, check=args.check)
        if not quiet:
            print(res.summary())
        _with_stability(args, res, comm, quiet)
        _notes([res], comm)
        if args.json:
            api.save_json(res, args.json, comm)
        return 0 if res.converged else 1

    for name in ("stop_value", "step"):
        if not math.isfinite(getattr(args, name)):
            raise InputError(f"--{name.split('_')[0]} must be a finite number")
    if not args.step > 0:
        raise InputError(f"--step must be positive, got {args.step!r}")
    name = "w" if args.parameter == "w" else "reduced_volume"
    scene.with_(**{name: args.stop_value})  # validates the target

    def progress(i, n, res):
        if not quiet and sys.stderr.isatty():
            print(f"\r point {i + 1}/{n}  {args.parameter}={getattr(res, name):.6g}  "
                  f"its={res.newton_iterations}", end="", file=sys.stderr, flush=True)

    if args.method == "arclength":
        if scene.p_ext is not None or scene.angular_momentum is not None:
            raise InputError("--method arclength works at given Vhat and w")
        br = api.arclength(scene, args.parameter, args.start_value, args.stop_value, args.step,
                           guess, args.guess_amplitude, comm, max_points=args.max_points,
                           progress=progress)
    else:
        br = api.branch(scene, args.parameter, args.start_value, args.stop_value, args.step,
                        guess, args.guess_amplitude, comm, progress=progress)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for res in br.points:
            print(res.summary())
        for fold in br.folds:
            print(fold["note"])
        print(f"branch {'completed' if br.completed else 'NOT completed'}: "
              f"{len(br.points)} points")
    _with_stability(args, br, comm, quiet)
    _notes(br.points, comm)
    if args.json:
        api.save_json(br, args.json, comm)
    if args.csv:
        api.save_csv(br, args.csv, comm)
    return 0 if br.completed else 1


def _floats(text, name):
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{name} wants comma-separated numbers, got {text!r}")
    if not vals or not all(math.isfinite(v) for v in vals):
        raise InputError(f"{name} wants finite numbers, got {text!r}")
    return vals


def _sweep(args, api, comm):
    import json
    from .scene import Scene
    from . import sweep
    ws = _floats(args.w_values, "--w-values")
    vs = _floats(args.reduced_volumes, "--reduced-volumes")
    scene = Scene(reduced_volume=max(vs), rho=args.rho, c_kappa=args.c_kappa, area=args.area,
                  cells=args.cells, degree=args.degree, grading=args.grading)
    for v in vs:
        scene.with_(reduced_volume=v)  # validates
    res = sweep.sweep(scene, ws, vs, args.guess, comm=comm)
    points = [p for row in res["points"] for p in row if p is not None]
    if comm.rank == 0 and not args.quiet:
        for w, row in zip(res["w"], res["points"]):
            print(f"w = {w:g}: " + "  ".join(
                f"{v:g}: {'-' if p is None else f'p0={p.p0:.8g}'}" for v, p in zip(vs, row)))
        print(f"{len(points)} of {len(ws) * len(vs)} grid points on {comm.size} rank(s)")
    if args.json and comm.rank == 0:
        with open(args.json, "w") as fh:
            json.dump(sweep.as_dict(res), fh)
    if args.csv:
        api.save_csv(points, args.csv, comm)
    comm.Barrier()
    return 0 if len(points) == len(ws) * len(vs) else 1


def _discover(args, scene, comm, quiet):
    import json
    from . import deflation
    if args.max_solutions < 1 or args.per_start < 1:
        raise InputError("--max-solutions and --per-start must be at least 1")
    if scene.p_ext is not None or scene.angular_momentum is not None:
        raise InputError("discover works at given Vhat and w (no --p-ext, --angular-momentum)")

    def progress(i, name, res):
        if not quiet and sys.stderr.isatty():
            print(f"\r found {i} (from {name})", end="", file=sys.stderr, flush=True)

    found = deflation.discover(scene, max_solutions=args.max_solutions,
                               per_start=args.per_start, comm=comm, progress=progress)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for res in found:
            print(res.summary())
        print(f"{len(found)} distinct solutions")
    if args.json and comm.rank == 0:
        with open(args.json, "w") as fh:
            json.dump({"solutions": [r.as_dict() for r in found]}, fh)
    comm.Barrier()
    return 0 if found else 1


def _post(args, api, comm):
    """plot and export: figures and files from a saved solve or branch."""
    import os
    obj = api.load(args.file)
    stem = args.out or os.path.splitext(args.file)[0]
    points = obj.points if isinstance(obj, api.Branch) else [obj]
    converged = [p for p in points if p.converged]
    if not converged:
        raise InputError(f"{args.file} holds no converged solution")
    written = []
    if args.command == "export":
        from . import paraview
        if isinstance(obj, api.Branch):
            if not -len(points) <= args.point < len(points):
                raise InputError(f"--point {args.point}: the branch has {len(points)} points")
            one = points[args.point] if args.point != -1 else converged[-1]
            api.save_csv(obj, f"{stem}.csv", comm)
            written.append(f"{stem}.csv")
        else:
            one = obj
        if args.n_theta < 3:
            raise InputError("--n-theta must be at least 3")
        written += paraview.write_surface(one, f"{stem}_surface", args.n_theta, comm)
        written += paraview.write_profile(one, f"{stem}_profile", comm)
    elif comm.rank == 0:
        from . import plotting
        plt = plotting._pyplot()
        pick = converged if len(converged) <= 8 else \
            [converged[i] for i in np.linspace(0, len(converged) - 1, 8).round().astype(int)]
        x = {"reduced-volume": "reduced_volume", "w": "w", None: None}[args.x] or \
            (obj.parameter if isinstance(obj, api.Branch) else "reduced_volume")
        label = x if isinstance(obj, api.Branch) else "reduced_volume"
        ax = plotting.plot_profiles(pick, label=label)
        ax.set_title(_title(converged[-1], x))
        written += plotting.save(ax.figure, f"{stem}_profiles")
        ax = plotting.plot_surface(converged[-1])
        ax.set_title(_title(converged[-1], None))
        written += plotting.save(ax.figure, f"{stem}_surface")
        if isinstance(obj, api.Branch):
            axes = plotting.plot_branch(converged, x=x)
            axes[0].figure.suptitle(_title(converged[-1], x))
            written += plotting.save(axes[0].figure, f"{stem}_branch")
        plt.close("all")
    if comm.rank == 0 and not args.quiet:
        for name in written:
            print(f"wrote {name}")
    return 0


def _title(res, varying):
    parts = [("reduced_volume", r"$\hat V$ = %.3g"), ("w", "w = %.3g"), ("c_kappa", r"$c_\kappa$ = %g")]
    return ", ".join(fmt % getattr(res, k) for k, fmt in parts if k != varying)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    try:
        return run(argv)
    except InputError as e:
        print(f"fenics-membrane: error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # a failure of ours: one line, unless debugging
        if os.environ.get("FENICS_MEMBRANE_DEBUG"):
            raise
        print(f"fenics-membrane: internal error: {type(e).__name__}: {e} "
              "(set FENICS_MEMBRANE_DEBUG=1 for a traceback)", file=sys.stderr)
        return 1

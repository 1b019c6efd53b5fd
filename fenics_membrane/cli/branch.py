"""branch: a branch by natural-parameter or pseudo-arclength continuation (--method), its
points optionally adapted (--adapt), their stability (--stability) and the changes of the
m = 0 index along it (--branch-points); an interrupted branch saves its converged points."""

import sys

from ..algorithms import continuation
from ..core.scene import InputError
from ..io import results
from ..studies import adapt, bifurcation, drivers
from .common import _budget, _notes, _save, _stopped, _with_stability
from .signals import _stop_here


def run(args, comm, scene, guess):
    """branch from guess at scene (at --from); exit status 0 if it completed, 1 if not, 130
    if interrupted."""
    quiet = args.quiet or comm.rank != 0
    _budget(args)  # before any solve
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
        max_points = max_points or drivers.MAX_POINTS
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
            br = drivers.arclength(scene, args.parameter, args.start_value, args.stop_value,
                                   args.step, guess, args.guess_amplitude, comm,
                                   max_points=max_points, progress=progress)
        else:
            br = drivers.branch(scene, args.parameter, args.start_value, args.stop_value,
                                args.step, guess, args.guess_amplitude, comm, progress=progress,
                                max_points=max_points)
    except continuation.Interrupted as e:
        return _interrupted(args, e.partial, comm,
                            f"interrupted: {len(e.partial.points)} converged points")
    if args.adapt is not None:  # every point again on its own adapted mesh
        try:
            br = adapt.adapt_branch(br, scene, args.adapt, comm, _budget(args))
        except KeyboardInterrupt:  # the points are converged on their first mesh: save them
            return _interrupted(args, br, comm, f"interrupted in the mesh adaptation: "
                                                f"{len(br.points)} points (not adapted)")
    what = "after the last point"  # where an interrupt from here on came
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
        if getattr(args, "stability", False):
            what = "in the stability analysis"
        _with_stability(args, br, comm, quiet)
        if getattr(args, "branch_points", False):
            what = "in the search for branch points"
        br = _with_branch_points(args, br, scene, comm, quiet)
        what = "after the last point"
        _notes(br.points, comm, quiet=args.quiet)
        _stop_here(comm)  # a signal that came after the last safe point
    except KeyboardInterrupt:  # the points are converged: save them, as above
        if what == "in the stability analysis":
            what += f" ({sum(p.stability is not None for p in br.points)} done)"
        return _interrupted(args, br, comm, f"interrupted {what}: {len(br.points)} points")
    _write_branch(args, br, comm)
    return 0 if br.completed else 1


def _write_branch(args, br, comm):
    """--json and --csv: br's files (beside existing ones unless br completed)."""
    for write, path in ((results.save_json, args.json), (results.save_csv, args.csv)):
        _save(write, br, path, br.completed, comm)


def _interrupted(args, br, comm, what):
    """An interrupted branch: its converged points saved as a branch not completed (the
    points whose stability was not computed say so: _with_stability), and one line that
    says so; exit status 130."""
    br.completed = False
    return _stopped(comm, what, [(results.save_json, br, args.json),
                                 (results.save_csv, br, args.csv)], bool(br.points))


def _with_branch_points(args, br, scene, comm, quiet):
    """--branch-points: br with its m = 0 index changes (fenics_membrane/studies/bifurcation.py),
    one line each."""
    if not getattr(args, "branch_points", False):
        return br
    events = bifurcation.branch_points(br, scene=scene, comm=comm)
    if not quiet:
        for e in events:
            print(bifurcation.summary(e))
        if not events:
            print("no change of the m = 0 index along the branch")
    return bifurcation.record(br, events)

"""diagram: every branch over a parameter by deflated continuation from named guesses (or,
with --generic, discover's search), no start needed; optionally adapted, with their
stability, and drawn."""

import sys

from ..core.scene import InputError
from ..io import results
from ..studies import adapt, diagram, drivers
from .common import _budget, _figure, _save, _with_stability
from .parser import LIMITS
from .signals import _stop_here


def run(args, comm, scene):
    """Every branch from scene (at --from) to --to; exit status 0 if it found any, else 1."""
    quiet = args.quiet or comm.rank != 0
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
    values = drivers.grid(args.start_value, args.stop_value, args.step, LIMITS["max_points"])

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
        for b in d["branches"]:
            b["points"] = adapt.adapt_branch(results.Branch(name, True, b["points"]), scene,
                                             args.adapt, comm, budget).points
    if getattr(args, "stability", False):
        for b in d["branches"]:
            _with_stability(args, results.Branch(name, True, b["points"]), comm, True)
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
        _figure(diagram.plot, d, args.plot, comm, "the diagram's figure")
    return 0 if ok else 1


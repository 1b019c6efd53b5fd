"""diagram: every branch over a parameter by deflated continuation from named guesses (or,
with --generic, discover's search), no start needed; optionally adapted, with their
stability, and drawn."""

import sys

from ..core.scene import InputError
from ..io import results
from ..studies import adapt, diagram, drivers
from .common import (_budget, _figure, _not_a_membrane, _not_computed, _save, _stopped,
                     _with_stability)
from .parser import LIMITS
from .signals import _signalled, _stop_here


def run(args, comm, scene):
    """Every branch from scene (at --from) to --to; exit status 0 if it found one of
    embedded shapes (membranes), else 1."""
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
    try:
        d = diagram.diagram(scene, args.parameter, values, comm=comm, per_start=args.per_start,
                            max_branches=args.max_branches, search_every=args.search_every,
                            progress=progress, generic=args.generic, passes=args.passes)
    except diagram.Interrupted as e:
        return _interrupted(args, e.partial, comm, "interrupted")
    what = "in the mesh adaptation"  # where an interrupt from here on came
    try:
        if args.adapt is not None:  # every point again on its own adapted mesh
            for b in d["branches"]:
                b["points"] = adapt.adapt_branch(results.Branch(name, True, b["points"]),
                                                 scene, args.adapt, comm, budget).points
                b["embedded"] = diagram.embedded(b["points"])
                # what is counted and listed converged: a branch none of whose points
                # converged on its adapted mesh is kept in the JSON, marked, and not counted
                b["converged"] = any(p.converged for p in b["points"])
        what = "in the stability analysis"
        for j, b in enumerate(d["branches"] if getattr(args, "stability", False) else []):
            try:
                _with_stability(args, results.Branch(name, True, b["points"]), comm, True)
            except KeyboardInterrupt:  # the later branches' points: not computed either
                _not_computed([p for later in d["branches"][j + 1:] for p in later["points"]])
                raise
    except KeyboardInterrupt:
        return _interrupted(args, d, comm, f"interrupted {what}")
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        # the branches of membranes, then apart those of shapes through the axis or
        # themselves (as discover lists its solutions); i is the branch's index in the JSON
        for apart in (False, True):
            for i, b in enumerate(d["branches"]):
                if b["embedded"] == apart or not b.get("converged", True):
                    continue
                pts = b["points"]
                print(f"branch {i} ({b['class'] or 'unclassified'}): {len(pts)} "
                      f"point{'s' * (len(pts) != 1)}, {args.parameter} "
                      f"{getattr(pts[0], name):.6g} .. {getattr(pts[-1], name):.6g}, p0 "
                      f"{pts[0].p0:.8g} .. {pts[-1].p0:.8g}"
                      + (f"; ends: {b['ended']}" if b["ended"] else "")
                      + _not_a_membrane(pts))
        counted = [b for b in d["branches"] if b.get("converged", True)]
        embedded = sum(b["embedded"] for b in counted)
        other = len(counted) - embedded
        failed = len(d["branches"]) - len(counted)
        print(f"{embedded} branches of embedded shapes"
              + (f"; {other} more of shapes that cross the axis or intersect themselves "
                 f"(solutions of the equations, not membranes)" if other else "")
              + (f"; {failed} whose points did not converge on an adapted mesh (not "
                 f"counted; in the JSON, converged false)" if failed else ""))
    ok = any(b["embedded"] and b.get("converged", True) for b in d["branches"])
    if _signalled(comm):  # a signal that came after the last safe point
        return _interrupted(args, d, comm, "interrupted after the last value")
    _save(diagram.save_json, d, args.json, ok, comm)
    if args.plot and ok:
        _figure(diagram.plot, d, args.plot, comm, "the diagram's figure")
    return 0 if ok else 1


def _interrupted(args, d, comm, what):
    """An interrupted diagram: its branches so far saved, marked "completed": false (beside
    an existing file), and one line that says so; exit status 130."""
    d["completed"] = False
    upto = d.get("reached")
    what += f": {len(d['branches'])} branches" + (
        "" if upto is None or upto == d["values"][-1] else f" up to {d['parameter']} = {upto:.6g}")
    return _stopped(comm, what, [(diagram.save_json, d, args.json)], bool(d["branches"]))


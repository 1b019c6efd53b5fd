"""discover: the distinct solutions at one scene, by deflation from many starts and the
passes after them (--passes), optionally each on its own adapted mesh."""

import sys

from ..algorithms import deflation
from ..io.results import write_json
from ..studies import adapt, discover, drivers
from .common import _budget, _not_a_membrane, _notes, _save, _say


def run(args, comm, scene):
    """The distinct solutions at scene; exit status 0 if one is embedded (a membrane), 1 if
    none is, 130 if interrupted."""
    quiet = args.quiet or comm.rank != 0

    def progress(i, name, res):
        if not quiet and sys.stderr.isatty():
            print(f"\r found {i} (from {name})", end="", file=sys.stderr, flush=True)

    budget = _budget(args)
    if scene.reduced_volume == 1:  # only the sphere (see drivers._sphere)
        found = [drivers.solve(scene, comm=comm)]
        found = [r for r in found if r.converged]
    else:
        try:
            found = discover.discover(scene, max_solutions=args.max_solutions,
                                      per_start=args.per_start, comm=comm, progress=progress,
                                      passes=args.passes)
        except deflation.Interrupted as e:
            saved = _save_found(e.found, args, comm, False, say=False)
            _say(comm, f"interrupted: {len(e.found)} solutions found"
                       + (f", saved to {saved}" if saved else ""))
            return 130
    failed = []
    if args.adapt is not None:  # each on its own adapted mesh; two that become one, once
        found, _ = adapt.adapt_results(found, scene, args.adapt, comm, budget)
        # what is counted and listed converged; those that did not adapt are kept apart
        failed = [r for r in found if not r.converged]
        found = adapt.distinct([r for r in found if r.converged], 10 * args.adapt)
    embedded = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    other = len(found) - len(embedded)
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for res in found:
            print(res.summary() + _not_a_membrane([res]))
        print(f"{len(embedded)} distinct embedded solutions"
              + (f"; {other} more that cross the axis or intersect themselves (solutions of "
                 f"the equations, not membranes)" if other else "")
              + (f"; {len(failed)} found did not converge on an adapted mesh (not counted; "
                 f"the JSON's not_converged)" if failed else ""))
    _notes(found + failed, comm, quiet=args.quiet)
    _save_found(found, args, comm, bool(embedded), embedded=len(embedded),
                **({"not_converged": [r.as_dict() for r in failed]} if failed else {}))
    return 0 if embedded else 1


def _save_found(found, args, comm, ok, say=True, **more):
    """--json: the solutions found (and what more names), as _save writes them."""
    return _save(lambda f, path, c: write_json(
        path, "solutions", lambda: {"solutions": [r.as_dict() for r in f], **more}, c),
        found, args.json, ok, comm, say=say)

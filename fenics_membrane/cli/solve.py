"""solve: one equilibrium shape, with its error estimate (on half the cells, or --check on
twice as many), on a mesh adapted to a tolerance (--adapt), and its stability (--stability)."""

from ..io import results
from ..studies import adapt, drivers
from .common import _budget, _notes, _save, _with_stability


def run(args, comm, scene, guess):
    """solve at scene from guess; exit status 0 if it converged, else 1."""
    quiet = args.quiet or comm.rank != 0
    _budget(args)  # before any solve
    if args.adapt is not None:  # (with --stability refused: _budget)
        res = adapt.adapt(scene, guess, args.adapt, args.guess_amplitude, comm, _budget(args))
    else:
        res = drivers.solve(scene, guess, args.guess_amplitude, comm, check=args.check,
                            estimate=True)
    if not quiet:
        print(res.summary())
    _with_stability(args, res, comm, quiet)
    _notes([res], comm, quiet=args.quiet)
    _save(results.save_json, res, args.json, res.converged, comm)
    return 0 if res.converged else 1

"""phase: the lowest-energy stable axisymmetric state over (w, Vhat) or (J, Vhat), from a
diagram over Vhat at each w or J and the stability of its solutions; the rows spread over
the MPI ranks."""

import sys

from ..core.scene import InputError, Scene
from ..studies import phase
from .common import _figure, _save
from .parser import LIMITS
from .signals import _stop_here
from .validate import _floats


def run(args, comm):
    """The phase diagram over the grid, its rows over the ranks; exit status 0 if every grid
    point converged, else 1."""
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
                  f"{p['solutions']} solutions, {p.get('checked')} checked, "
                  f"{p['stable_solutions']} of them stable)"
                  + (f"  {p['note']}" if p.get("note") else ""))
    ok = all(p["converged"] for p in ph["points"])
    _save(phase.save_json, ph, args.json, ok, comm)
    _save(phase.save_csv, ph, args.csv, ok, comm)
    if args.plot:
        _figure(phase.plot, ph, args.plot, comm, "the phase diagram's figure")
    return 0 if ok else 1


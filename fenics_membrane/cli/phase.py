"""phase: the lowest-energy stable axisymmetric state over (w, Vhat) or (J, Vhat), from a
diagram over Vhat at each w or J and the stability of its solutions; the rows spread over
the MPI ranks."""

import sys

from ..core.scene import InputError, Scene
from ..studies import phase
from .common import _figure, _save, _stopped
from .parser import LIMITS
from .signals import _signalled, _stop_here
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

    try:
        ph = phase.phase(scene, vs, **{("w_values" if axis == "w" else "angular_momenta"): vals},
                         comm=comm, modes=args.modes, per_start=args.per_start,
                         search_every=args.search_every, rounds=args.rounds,
                         max_it=args.max_it, lazy=not args.full_stability, progress=progress)
    except phase.Interrupted as e:
        return _interrupted(args, e.partial, comm, "interrupted")
    if not quiet:
        if sys.stderr.isatty():
            print(file=sys.stderr)
        for p in ph["points"]:
            fixed = "stable_fixed_w" if axis == "w" else "stable_fixed_J"
            state = "stable" if p[fixed] else ("UNSTABLE" if p[fixed] is not None else "-")
            checked = f"{p['checked']} checked, " if "checked" in p else ""  # (lazy only)
            print(f"{axis}={p[axis]:g} Vhat={p['reduced_volume']:g}: {p['class'] or 'no state'} "
                  f"({state}; {p['solutions']} solutions, {checked}"
                  f"{p['stable_solutions']} of them stable)"
                  + (f"  {p['note']}" if p.get("note") else ""))
    ok = all(p["converged"] for p in ph["points"])
    if _signalled(comm):  # a signal that came after the last safe point
        return _interrupted(args, ph, comm, "interrupted after the last row")
    _save(phase.save_json, ph, args.json, ok, comm)
    _save(phase.save_csv, ph, args.csv, ok, comm)
    if args.plot:
        _figure(phase.plot, ph, args.plot, comm, "the phase diagram's figure")
    return 0 if ok else 1


def _interrupted(args, ph, comm, what):
    """An interrupted phase diagram: its rows done saved, marked "completed": false (beside
    existing files), and one line that says so; exit status 130."""
    ph["completed"] = False
    return _stopped(comm, f"{what}: {len(ph['timing'])} of {len(ph['values'])} rows",
                    [(phase.save_json, ph, args.json), (phase.save_csv, ph, args.csv)],
                    bool(ph["timing"]))


"""What several commands share: messages on stderr (_say, _notes), the files a command will
write (_outputs) and writing a result (_save, beside the file when it failed), the
--adapt budget, --stability, and the saved result that plot and export read."""

import math
import os
import re
import sys

from ..core.scene import InputError
from .signals import _stop_here


def _budget(args):
    """--adapt and --max-cells checked; the budget of cells."""
    from ..studies import adapt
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
    """--stability: attach the second variation's indices and print one line per point.
    On an interrupt the point it was at and those after it are marked (_not_computed),
    and the KeyboardInterrupt goes on."""
    if not getattr(args, "stability", False):
        return
    from ..studies import spectra
    points = getattr(obj, "points", [obj])
    started = [0]  # the points begun: attach calls after_point before each but the first

    def after_point():
        started[0] += 1
        _stop_here(comm)
    try:
        spectra.attach(obj, args.modes, comm, args.grading, after_point=after_point)
    except KeyboardInterrupt:
        _not_computed(points[started[0]:])
        raise
    if not quiet:
        for res in getattr(obj, "points", [obj]):
            print(spectra.summary(res))


def _not_computed(points):
    """Points whose stability an interrupt left out: stability null, and a note that says
    why (in the JSON)."""
    for p in points:
        p.stability = None
        p.notes.append("stability: not computed (interrupted)")


def _notes(results, comm, limit=12, quiet=False):
    """Diagnoses (closing necks, self-intersection, Vhat = 1) go to stderr, one line each
    (none with --quiet, which prints nothing but errors; they are in the JSON).

    Notes that differ only in their numbers are printed once, with how many points
    share them; at most `limit` lines, then a count of the rest (all are in the JSON).
    """
    if comm.rank != 0 or quiet:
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


def _not_a_membrane(results):
    """The mark of a line of results (one solution, or a branch's points) none of which is
    a membrane (Result.embedded): "  [not a membrane: crosses the axis]" (or "intersects
    itself"); "" where one is."""
    if any(r.converged and r.embedded for r in results):
        return ""
    return "  [not a membrane: " + ("crosses the axis" if any(r.crosses_axis for r in results)
                                    else "intersects itself") + "]"


def _say(comm, text):
    if comm.rank == 0:
        print(f"fenics-membrane: {text}", file=sys.stderr)


def api_kind(args):
    """plot and export: 'branch' or 'solve', what args.file holds (see _loaded)."""
    from ..io import results
    return "branch" if isinstance(_loaded(args)[0], results.Branch) else "solve"


def _outputs(args):
    """The files a command will write, checked before any work."""
    if args.command in ("plot", "export"):
        stem = _stem(args)
        branch = api_kind(args) == "branch"
        if args.command == "export" and args.format:  # the closed surface alone
            return [f"{stem}.{args.format}"]
        if args.command == "export":  # every file, so that none is written if one cannot be
            from ..core import compat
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
    (and say so, unless say is False). Returns the path written. A result that may replace
    a file is not written once a rank was signalled (on several ranks the signal is only
    marked: _stop_here raises KeyboardInterrupt on every rank)."""
    if not path:
        return None
    if ok:
        _stop_here(comm)
    if not ok and comm.bcast(os.path.exists(path) if comm.rank == 0 else None, root=0):
        other = _beside(path)
        if say:
            _say(comm, f"note: {path} exists and this result did not converge (or the "
                       f"branch is not complete): written to {other} instead")
        path = other
    write(obj, path, comm)
    return path


def _stopped(comm, what, files, computed=True):
    """An interrupted run: what it computed saved as a result that is not complete (beside
    an existing file), files [(write, obj, path)] as _save takes them, and one line that
    says so; exit status 130. Nothing is written when nothing was computed."""
    saved = [p for p in (_save(write, obj, path, False, comm, False)
                         for write, obj, path in files) if p] if computed else []
    _say(comm, what + (f" saved to {' and '.join(saved)}" if saved else
                       " (nothing saved: " + ("no output file was given)" if computed
                                              else "nothing was computed yet)")))
    return 130


def _beside(path):
    from ..io.output import beside
    return beside(path)


def _stem(args):
    """plot and export: the stem of the files written: --out, or the JSON's name without its
    extension; an --out that names a folder (ends in / or is one) puts the files in it
    under the JSON's name (plot s.json --out figs/: figs/s_profiles.png)."""
    own = os.path.splitext(args.file)[0]
    if not args.out:
        return own
    if args.out.endswith(("/", os.sep)) or os.path.isdir(args.out):
        return os.path.join(args.out, os.path.basename(own))
    return args.out


def _saved(args):
    """plot and export: the solve or branch in args.file, its points, those that converged
    and the stem of the files to write (see _loaded)."""
    obj, points, converged = _loaded(args)
    return obj, points, converged, _stem(args)


def _loaded(args):
    """plot and export: (the solve or branch in args.file, its points, those that
    converged), read and checked once (results.load, and each converged point with a whole
    profile, what the figures and files draw: a hand-edited file may lack it), when the
    arguments are validated, and kept on args."""
    if getattr(args, "loaded", None) is not None:
        return args.loaded
    from ..io import results
    obj = results.load(args.file)
    points = obj.points if isinstance(obj, results.Branch) else [obj]
    converged = [p for p in points if p.converged]
    if not converged:
        raise InputError(f"{args.file} holds no converged solution")
    curves = ("s", "r", "z", "psi", "kappa")  # load checked those present: lists of numbers
    for p in converged:
        missing = [k for k in curves if k not in p.profile]
        if missing:
            raise InputError(f"{args.file}: a point's profile is incomplete or not numbers: "
                             f"no {', '.join(missing)}")
        if len({len(p.profile[k]) for k in curves}) != 1:
            raise InputError(f"{args.file}: a point's profile needs s, r, z, psi, kappa of "
                             f"one length")
    args.loaded = obj, points, converged
    return args.loaded


def _wrote(args, comm, written):
    """plot and export: one line per file written (rank 0, unless --quiet); exit status 0."""
    if comm.rank == 0 and not args.quiet:
        for name in written:
            print(f"wrote {name}")
    return 0


def _figure(draw, obj, stem, comm, what):
    """--plot STEM: the figure of draw(obj)'s axes to STEM.png and STEM.pdf, on rank 0."""
    from ..io.output import on_root

    def figure():
        from ..io import plotting
        plotting.save(draw(obj).figure, stem)
    on_root(figure, comm, what)

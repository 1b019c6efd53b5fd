"""What several commands share: messages on stderr (_say, _notes), the files a command will
write (_outputs) and writing a result (_save, beside the file when it failed), the
--adapt budget, --stability, and the saved result that plot and export read."""

import math
import os
import re
import sys

import numpy as np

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
    """--stability: attach the second variation's indices and print one line per point."""
    if not getattr(args, "stability", False):
        return
    from ..studies import spectra
    spectra.attach(obj, args.modes, comm, args.grading, after_point=lambda: _stop_here(comm))
    if not quiet:
        for res in getattr(obj, "points", [obj]):
            print(spectra.summary(res))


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


def api_kind(path):
    """'branch' or 'solve' for a result file (the error of load for a bad one)."""
    from ..io import results
    return "branch" if isinstance(results.load(path), results.Branch) else "solve"


def _outputs(args):
    """The files a command will write, checked before any work."""
    if args.command in ("plot", "export"):
        stem = _stem(args)
        branch = api_kind(args.file) == "branch"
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
    from ..io.output import beside
    return beside(path)


def _stem(args):
    """plot and export: the stem of the files written (--out, or the JSON's)."""
    return args.out or os.path.splitext(args.file)[0]


def _saved(args):
    """plot and export: the solve or branch in args.file, its points, those that converged
    (each with a whole profile, what the figures and files draw: a hand-edited file may
    lack it) and the stem of the files to write."""
    from ..io import results
    obj = results.load(args.file)
    stem = _stem(args)
    points = obj.points if isinstance(obj, results.Branch) else [obj]
    converged = [p for p in points if p.converged]
    if not converged:
        raise InputError(f"{args.file} holds no converged solution")
    for p in converged:
        try:
            n = {np.asarray(p.profile[k], dtype=float).shape for k in ("s", "r", "z", "psi",
                                                                         "kappa")}
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{args.file}: a point's profile is incomplete or not numbers "
                             f"({type(e).__name__}: {e})") from None
        if len(n) != 1 or len(n.pop()) != 1:
            raise InputError(f"{args.file}: a point's profile needs s, r, z, psi, kappa of "
                             f"one length")
    return obj, points, converged, stem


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

"""export: ParaView files (XDMF, and VTX where available) of one point of a saved solve or
branch, and a branch's CSV; or, with --format, that point's closed surface alone as STL,
PLY or a Surface Evolver datafile."""

from ..core.scene import InputError
from ..io import paraview, results, surfaces
from .common import _say, _saved, _wrote


def run(args, comm):
    """The files of --point (default: the last converged) of args.file; exit status 0."""
    obj, one, stem = _point(args, comm)
    if args.format:
        write = surfaces.WRITERS[args.format]
        return _wrote(args, comm, write(one, f"{stem}.{args.format}", args.n_theta, comm))
    written = []
    if isinstance(obj, results.Branch):
        results.save_csv(obj, f"{stem}.csv", comm)
        written.append(f"{stem}.csv")
    written += paraview.write_surface(one, f"{stem}_surface", args.n_theta, comm)
    written += paraview.write_profile(one, f"{stem}_profile", comm)
    return _wrote(args, comm, written)


def _point(args, comm):
    """(the solve or branch in args.file, its --point, the stem of the files), with a
    warning when the point did not converge."""
    obj, points, converged, stem = _saved(args)
    if isinstance(obj, results.Branch):
        if not -len(points) <= args.point < len(points):
            raise InputError(f"--point {args.point}: the branch has {len(points)} points")
        one = points[args.point] if args.point != -1 else converged[-1]
    else:
        one = obj
    if not one.converged:
        _say(comm, f"warning: the exported point did not converge ({one.reason}): its "
                   f"files show no solution")
    return obj, one, stem

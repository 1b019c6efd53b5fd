"""sweep: a grid of (w, Vhat), each w's row reached by continuation in Vhat, the rows spread
over the MPI ranks."""

from ..core.scene import InputError, Scene
from ..io import results
from ..io.results import write_json
from ..studies import sweep
from .common import _save
from .validate import _floats


def run(args, comm):
    """The grid of --w-values and --reduced-volumes, its rows over the ranks; exit status 0
    if every point converged, else 1."""
    ws = _floats(args.w_values, "--w-values")
    vs = _floats(args.reduced_volumes, "--reduced-volumes")
    # posed at w = 0, or at c-kappa 0 (which needs a rotation) at the largest |w|; each w is
    # checked below
    scene = Scene(reduced_volume=max(vs), w=max(ws, key=abs) if args.c_kappa == 0 else 0.0,
                  rho=args.rho, c_kappa=args.c_kappa, c0=args.c0, area=args.area,
                  cells=args.cells, degree=args.degree, grading=args.grading,
                  reduced_area_difference=args.area_difference, alpha=args.alpha)
    for v in vs:
        try:
            scene.with_(reduced_volume=v)
        except InputError as e:
            raise InputError(f"--reduced-volumes: {e}") from None
    for w in ws:
        try:
            scene.with_(w=w)
        except InputError as e:
            raise InputError(f"--w-values: {e}") from None
    res = sweep.sweep(scene, ws, vs, args.guess, comm=comm, amplitude=args.guess_amplitude)
    points = [p for row in res["points"] for p in row if p is not None]
    if comm.rank == 0 and not args.quiet:
        for w, row in zip(res["w"], res["points"]):
            print(f"w = {w:g}: " + "  ".join(
                f"{v:g}: {'-' if p is None else f'p0={p.p0:.8g}'}"
                + ("" if p is None or p.area_difference_multiplier is None
                   else f" mu={p.area_difference_multiplier:.8g}") for v, p in zip(vs, row)))
        print(f"{len(points)} of {len(ws) * len(vs)} grid points on {comm.size} rank(s)")
    ok = len(points) == len(ws) * len(vs)
    _save(lambda r, path, c: write_json(path, "sweep", lambda: sweep.as_dict(r), c), res,
          args.json, ok, comm)
    _save(results.save_csv, points, args.csv, ok, comm)
    return 0 if ok else 1


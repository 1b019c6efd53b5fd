"""Where the branches of the scan's solutions that discover misses go (issue 15).

Each embedded scanned solution at (w, Vhat) that discover misses is solved in the FEM from
its scanned profile (the only use of the scan here: to start the investigation) and
followed by pseudo-arclength continuation in Vhat (both ways, within [--lo, --hi]) and in
w (down to 0). Each point prints Vhat, w, p0, the necks (count, narrowest r / R), whether
it is embedded, and its class; folds are printed where located.

    PYTHONPATH=. python3 benchmarks/trace_missed.py --scan-cache /tmp/scan.pkl --p0 31.704,44.316
        [--cells 256 --degree 2] [--lo 0.40 --hi 0.70] [--ds 0.005] [--w-sweep [--w-to W]]
        [--at-w W] [--adapt 1e-8 --cells 64 --degree 4]

--adapt TOL: the solution on a mesh adapted to it (fenics_membrane/adapt.py, from the
scanned root polished by shooting, as benchmarks/adapt.py does), and the branches on that
fixed mesh (a thin neck that moves far along the profile leaves it).
"""

import argparse
import pathlib
import pickle
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))


def describe(p, name):
    neck = min((n["r"] for n in p.necks), default=float("nan"))
    emb = not (p.self_intersecting or p.crosses_axis)
    return (f"  {name}={getattr(p, name):9.5f} p0={p.p0:11.5f} pe={p.p_ext:11.4f} "
            f"necks={len(p.necks)} rmin={neck:7.4f} {'emb' if emb else 'SELF'} {p.klass}")


def _fixed_mesh_arclength(scene, name, start, stop, ds, res, max_points, bounds, verts):
    """continuation.arclength on the mesh of vertices verts (t = s / L)."""
    from mpi4py import MPI

    from fenics_membrane import continuation
    from fenics_membrane.results import result_of
    from fenics_membrane.solver import ALL_TERMS, ShapeSolver
    terms = set()
    for v in (start, stop):
        terms |= set(ShapeSolver.terms_of(scene.with_(**{name: v})))
    solver = ShapeSolver(scene.with_(**{name: start}), MPI.COMM_SELF, vertices=verts,
                         terms=[t for t in ALL_TERMS if t in terms])
    solver.set_guess(res.guess())
    first = result_of(solver, *solver.newton())
    return continuation.arclength(solver, name, start, stop, ds, first,
                                  lambda *a: result_of(solver, *a), max_points,
                                  bounds=bounds)


def trace(scene, res, name, start, stop, ds, bounds, max_points, verts=None):
    from mpi4py import MPI

    from fenics_membrane import api
    t0 = time.process_time()
    try:
        if verts is not None:
            br = _fixed_mesh_arclength(scene, name, start, stop, ds, res, max_points, bounds,
                                       verts)
        else:
            br = api.arclength(scene, name, start, stop, ds, res, comm=MPI.COMM_SELF,
                               max_points=max_points, bounds=bounds)
    except Exception as e:  # noqa: BLE001
        print(f" {name} -> {stop}: failed ({e})")
        return None
    print(f" {name} {start:g} -> {stop:g}: {len(br.points)} points, {time.process_time() - t0:.1f} s"
          f" CPU, completed={br.completed}")
    for f in br.folds:
        print("   FOLD", f["note"])
    for p in br.points[:: max(1, len(br.points) // 40)] + br.points[-1:]:
        print(describe(p, name))
    print("   last note:", (br.points[-1].notes or [""])[-1])
    return br


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--w", type=float, default=4.0)
    ap.add_argument("--reduced-volume", type=float, default=0.48)
    ap.add_argument("--scan-cache", required=True)
    ap.add_argument("--p0", required=True, help="comma-separated scanned p0 values (to 1e-3)")
    ap.add_argument("--cells", type=int, default=256)
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--lo", type=float, default=0.40)
    ap.add_argument("--hi", type=float, default=0.70)
    ap.add_argument("--ds", type=float, default=0.005)
    ap.add_argument("--max-points", type=int, default=120)
    ap.add_argument("--w-sweep", action="store_true", help="and in w from --w to --w-to")
    ap.add_argument("--w-to", type=float, default=0.0)
    ap.add_argument("--at-w", type=float, default=None,
                    help="first carry the solution in w to this value; the Vhat traces there")
    ap.add_argument("--no-vhat", action="store_true")
    ap.add_argument("--adapt", type=float, default=None, metavar="TOL")
    a = ap.parse_args(argv)
    from fenics_membrane import Scene, guesses, solve
    scanned = pickle.loads(pathlib.Path(a.scan_cache).read_bytes())
    scene = Scene(reduced_volume=a.reduced_volume, w=a.w, cells=a.cells, degree=a.degree)
    for want in (float(x) for x in a.p0.split(",")):
        s = min(scanned, key=lambda s: abs(s["p0"] - want))
        print(f"scanned p0 = {s['p0']:.6f} p_ext = {s['p_ext']:.4f} necks {s['necks']} "
              f"neck r {s['neck_r']:.4f} {s['class']}")
        verts = None
        if a.adapt is not None:
            from adapt import shot_guess

            from fenics_membrane import adapt
            g, _ = shot_guess((s["kappa0"], s["p0"], s["p_ext"]))
            res = adapt.adapt(scene, g, tol=a.adapt)
            verts = adapt.vertices_of(res)
            print(f" adapted: {res.cells} cells, converged {res.converged}")
            scene = scene.with_(cells=res.cells)
        else:
            g = guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], a.w)
            res = solve(scene, g)
        print(" FEM:", res.converged, describe(res, "reduced_volume"))
        if not res.converged:
            continue
        at = scene
        if a.at_w is not None:
            br = trace(scene, res, "w", a.w, a.at_w, 0.05, tuple(sorted((a.w, a.at_w))),
                       a.max_points, verts)
            if br is None or not br.completed:
                continue
            res, at = br.points[-1], scene.with_(w=a.at_w)
        if not a.no_vhat:
            for stop in (a.hi, a.lo):
                trace(at, res, "reduced_volume", a.reduced_volume, stop, a.ds, (a.lo, a.hi),
                      a.max_points, verts)
        if a.w_sweep:
            trace(scene, res, "w", a.w, a.w_to, 0.05, (min(0.0, a.w_to), max(a.w + 4, a.w_to)),
                  a.max_points, verts)


if __name__ == "__main__":
    main()

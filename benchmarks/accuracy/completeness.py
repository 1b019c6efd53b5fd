"""Completeness of discover against the independent shooting scan (fenics_membrane/references/scan.py).

The scan (SciPy only) finds up-down symmetric equilibria at one scene; discover
(fenics_membrane/studies/discover.py) searches by deflated Newton from its generic starts. Each
embedded scanned solution is solved in the FEM from its profile on discover's mesh (the
reference on that mesh: a thin neck's p0 differs from the scan's by the mesh error, which
is printed), and counts as found when a discover result agrees with that reference in p0
to 1e-6 relative (scan.match) and in its number of necks (both on the same mesh).

    PYTHONPATH=. python3 benchmarks/accuracy/completeness.py --w 4 --reduced-volume 0.48 [--refine 2]
        [--cells 256 --degree 2] [--scan-cache FILE] [--fold-window 0.05]
        [--rotation-factors 2 | none] [--no-rest-pass] [--plain-damped-only]

prints the scan's counts (embedded / self-intersecting / crossing the axis), discover's
(embedded, CPU seconds), and one line per scanned embedded solution: found or missed.
"""

import argparse
import dataclasses
import pathlib
import pickle
import sys
import time

from fenics_membrane.references.scan import counts, match, scan

def main(argv=None):
    p = argparse.ArgumentParser(description="discover against the shooting scan")
    p.add_argument("--w", type=float, default=4.0)
    p.add_argument("--reduced-volume", type=float, default=0.48)
    p.add_argument("--refine", type=int, default=2)
    p.add_argument("--cells", type=int, default=256)
    p.add_argument("--degree", type=int, default=2)
    p.add_argument("--max-solutions", type=int, default=80)
    p.add_argument("--scan-cache", help="pickle of the scan's solutions (written if absent)")
    p.add_argument("--fold-window", type=float, default=None,
                   help="discover's fold pass: the Vhat window (default DiscoverOptions' fold_window; "
                        "0: none, discover as before it)")
    p.add_argument("--rotation-factors", default=None,
                   help="discover's rotation pass: comma-separated multiples of w (default "
                        "DiscoverOptions' rotation_factors; 'none': no rotation pass)")
    p.add_argument("--no-rest-pass", action="store_true",
                   help="no rest pass (discover's passes without \"rest\"), as before it")
    p.add_argument("--no-limit-pass", action="store_true",
                   help="no limit pass (discover's passes without \"limit\"), as before it")
    p.add_argument("--plain-damped-only", action="store_true",
                   help="the plain solve of each start by deflation's damped Newton only, "
                        "not SNES first (DiscoverOptions(plain_snes=False))")
    p.add_argument("--pass-self-intersecting", action="store_true",
                   help="the fold and rotation passes follow self-intersecting solutions too "
                        "(DiscoverOptions' pass_self_intersecting)")
    args = p.parse_args(argv)
    if args.fold_window is not None and not 0 <= args.fold_window < 1:
        p.error(f"--fold-window must be in [0, 1), got {args.fold_window!r}")
    rotation = None
    if args.rotation_factors is not None:
        try:
            rotation = () if args.rotation_factors.strip().lower() == "none" else \
                tuple(float(f) for f in args.rotation_factors.split(","))
        except ValueError:
            rotation = (0.0,)
        if any(not f > 1 for f in rotation):
            p.error(f"--rotation-factors must be numbers above 1 or 'none', got "
                    f"{args.rotation_factors!r}")
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent.parent))
    from mpi4py import MPI

    from fenics_membrane import DiscoverOptions, Scene
    from fenics_membrane.studies import discover
    from fenics_membrane.core.scene import DISCOVER_PASSES

    cache = pathlib.Path(args.scan_cache) if args.scan_cache else None
    if cache and cache.exists():
        scanned = pickle.loads(cache.read_bytes())
    else:
        scanned, stats = scan(args.w, args.reduced_volume, refine=args.refine)
        print(f"scan: {stats['seconds']:.1f} s CPU")
        if cache:
            cache.write_bytes(pickle.dumps(scanned))
    c = counts(scanned)
    print(f"w = {args.w:g}, Vhat = {args.reduced_volume:g}: scan found {c['found']}: "
          f"{c['embedded']} embedded / {c['self_intersecting']} self-intersecting / "
          f"{c['crosses_axis']} crossing the axis")
    scene = Scene(reduced_volume=args.reduced_volume, w=args.w, cells=args.cells,
                  degree=args.degree)
    options = DiscoverOptions()
    if args.fold_window is not None:
        options = dataclasses.replace(options, fold_window=args.fold_window)
    if args.rotation_factors is not None:
        options = dataclasses.replace(options, rotation_factors=rotation)
    options = dataclasses.replace(options, pass_self_intersecting=args.pass_self_intersecting,
                                  plain_snes=not args.plain_damped_only)
    passes = tuple(p for p in DISCOVER_PASSES if not (args.no_rest_pass and p == "rest")
                   and not (args.no_limit_pass and p == "limit"))
    t0 = time.process_time()
    found = discover.discover(scene, max_solutions=args.max_solutions, comm=MPI.COMM_SELF,
                               passes=passes, options=options)
    cpu = time.process_time() - t0
    emb = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    print(f"discover (P{args.degree}, {args.cells} cells): {len(found)} solutions, "
          f"{len(emb)} embedded, {cpu:.1f} s CPU")
    rows = match(scanned, emb, args.w, args.reduced_volume, args.cells, args.degree)
    print(f"{'scan p0':>12} {'necks':>5} {'neck r':>7} {'class':>11} {'FEM p0 (mesh)':>14} "
          f"{'found':>6}")
    for s, ref, hit in rows:
        print(f"{s['p0']:12.6f} {s['necks']:5d} {s['neck_r']:7.4f} {s['class']:>11} "
              f"{ref.p0 if ref.converged else float('nan'):14.6f} "
              f"{'yes' if hit else 'MISSED':>6}")
    n = sum(hit is not None for _, _, hit in rows)
    extra = [r for r in emb if not any(hit is r for _, _, hit in rows)]
    print(f"matched {n} of {len(rows)} embedded scanned solutions; discover's other "
          f"embedded ones (up-down asymmetric, or outside the scan's grid): "
          + ", ".join(f"{r.p0:.6g}" for r in sorted(extra, key=lambda r: r.p0)))


if __name__ == "__main__":
    main()

"""Is discover's search robust to rounding? Its inner product scaled by 1 + eps.

Deflation's distances and Newton's basins are continuous in the data, but a search from
many starts can still be chaotic: a change in the last bits (another BLAS, another
summation order) may send a start to another root, and the solutions deflated after it
then differ too. At rest, before diagram.PLAIN, 4 of 5 such changes lost every
stomatocyte of the diagram at Vhat = 0.6. This runs discover at each scene with the inner
product scaled by 1 + eps for each eps and prints, per run, the embedded solutions
found and those of the union over the runs it missed (p0 to 1e-6 and the neck count;
a mirror pair of up-down asymmetric solutions counts twice).

    PYTHONPATH=. python3 benchmarks/accuracy/rounding.py [--scenes 0:0.6,4:0.85,4:0.48]
        [--eps 0,1e-14,-1e-14] [--cells 256 --degree 2] [--passes eigenmodes,rest,...]
"""

import argparse
import time


def main(argv=None):
    p = argparse.ArgumentParser(description="discover under rounding-level perturbations")
    p.add_argument("--scenes", default="0:0.6,4:0.85,4:0.48", help="comma-separated w:Vhat")
    p.add_argument("--eps", default="0,1e-14,-1e-14",
                   help="comma-separated relative scalings of the inner product")
    p.add_argument("--cells", type=int, default=256)
    p.add_argument("--degree", type=int, default=2)
    p.add_argument("--passes", default=None, help="discover's passes (default: all)")
    args = p.parse_args(argv)
    from mpi4py import MPI

    from fenics_membrane import Scene
    from fenics_membrane.studies import discover
    from fenics_membrane.core.solver import ShapeSolver

    inner = ShapeSolver.inner
    epss = [float(e) for e in args.eps.split(",")]
    for item in args.scenes.split(","):
        w, vhat = (float(x) for x in item.split(":"))
        scene = Scene(reduced_volume=vhat, w=w, cells=args.cells, degree=args.degree)
        runs = []
        for eps in epss:
            ShapeSolver.inner = (lambda e: lambda self, X, Y: inner(self, X, Y) * (1 + e))(eps)
            t0 = time.process_time()
            try:
                found = discover.discover(scene, comm=MPI.COMM_SELF, passes=args.passes)
            finally:
                ShapeSolver.inner = inner
            emb = sorted((r.p0, len(r.necks)) for r in found
                         if not (r.self_intersecting or r.crosses_axis))
            runs.append((eps, emb, len(found), time.process_time() - t0))
        # a multiset: an up-down asymmetric solution and its mirror image share p0 and necks
        union = []
        for _, emb, _, _ in runs:
            union += _unmatched(emb, union)
        print(f"w = {w:g}, Vhat = {vhat:g} (P{args.degree}, {args.cells} cells): "
              f"{len(union)} embedded in the union of {len(runs)} runs")
        for eps, emb, total, cpu in runs:
            missed = sorted(_unmatched(union, emb))
            print(f"  eps = {eps:8.1e}: {len(emb):3d} embedded of {total:3d} found, "
                  f"{cpu:6.1f} s CPU; missed: "
                  + (", ".join(f"p0 = {p0:.6f} ({n} necks)" for p0, n in missed) or "none"))


def _unmatched(these, others, rtol=1e-6):
    """The (p0, necks) of these that no distinct one of others matches (p0 to rtol, as
    benchmarks/accuracy/completeness.py matches, and the neck count)."""
    free, out = list(others), []
    for p0, n in these:
        i = next((i for i, (q, m) in enumerate(free)
                  if m == n and abs(p0 - q) <= rtol * max(1.0, abs(p0))), None)
        if i is None:
            out.append((p0, n))
        else:
            free.pop(i)
    return out

if __name__ == "__main__":
    main()

"""discover at one w (no rotation pass; fold pass as --fold-window) on a given mesh, against
references pickled by benchmarks/missed_branch.py ({w: [Result dicts]}): prints discover's
embedded solutions, CPU seconds, and for each reference whether a result has its p0 (to
--rtol) and necks. Investigation only (issue 15).

    PYTHONPATH=. python3 benchmarks/probe_at_w.py --w 8 --refs /tmp/branch.pkl
        [--cells 256 --degree 2] [--fold-window 0.05] [--pass-self-intersecting]
        [--eigenmodes 4 --eigenmode-eps 0.1,-0.1,0.2,-0.2]
"""

import argparse
import pathlib
import pickle
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--w", type=float, required=True)
    ap.add_argument("--reduced-volume", type=float, default=0.48)
    ap.add_argument("--refs", required=True)
    ap.add_argument("--cells", type=int, default=256)
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--fold-window", type=float, default=0.05)
    ap.add_argument("--out", default=None, help="pickle of the embedded results (dicts)")
    ap.add_argument("--pass-self-intersecting", action="store_true")
    ap.add_argument("--eigenmodes", type=int, default=None, help="deflation.EIGENMODES")
    ap.add_argument("--eigenmode-eps", default=None, help="deflation.EIGENMODE_EPS, comma-separated")
    a = ap.parse_args(argv)
    from mpi4py import MPI

    from fenics_membrane import Scene, api, deflation
    refs = [api.Result.from_dict(d) for d in pickle.loads(pathlib.Path(a.refs).read_bytes())
            .get(a.w, [])]
    deflation.ROTATION_FACTORS = ()
    deflation.FOLD_WINDOW = a.fold_window
    deflation.PASS_SELF_INTERSECTING = a.pass_self_intersecting
    if a.eigenmodes is not None:
        deflation.EIGENMODES = a.eigenmodes
    if a.eigenmode_eps is not None:
        eps = tuple(float(x) for x in a.eigenmode_eps.split(","))
        deflation.eigenmode_starts.__defaults__ = (eps, deflation.EIGENMODES)
    elif a.eigenmodes is not None:
        deflation.eigenmode_starts.__defaults__ = (deflation.EIGENMODE_EPS, a.eigenmodes)
    scene = Scene(reduced_volume=a.reduced_volume, w=a.w, cells=a.cells, degree=a.degree)
    t0 = time.process_time()
    found = deflation.discover(scene, max_solutions=80, comm=MPI.COMM_SELF)
    cpu = time.process_time() - t0
    emb = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    print(f"discover at w = {a.w:g} (P{a.degree}/{a.cells}, fold window {a.fold_window:g}): "
          f"{len(found)} solutions, {len(emb)} embedded, {cpu:.1f} s CPU")
    for r in sorted(emb, key=lambda r: r.p0):
        print(f"  p0 = {r.p0:11.5f} necks {len(r.necks)} rmin "
              f"{min((n['r'] for n in r.necks), default=float('nan')):.4f}  {r.notes[-1][:70]}")
    for ref in refs:
        hit = [r for r in emb if abs(r.p0 - ref.p0) <= 1e-3 * abs(ref.p0)]
        print(f"reference p0 = {ref.p0:.5f} ({len(ref.necks)} necks): nearest found "
              + (", ".join(f"{r.p0:.6f}" for r in hit) or "none within 1e-3"))
    if a.out:
        pathlib.Path(a.out).write_bytes(pickle.dumps([r.as_dict() for r in emb]))


if __name__ == "__main__":
    main()

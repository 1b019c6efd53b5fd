"""From a point of a missed solution's branch at (w', Vhat') back to the scene (issue 15).

References pickled by benchmarks/missed_branch.py ({w: [Result dicts]} at the scene's
Vhat) are carried in Vhat at w' to Vhat' (--to-vhat; the points where the branch crosses
it, solved there: pickled to --out for benchmarks/probe_at_w.py --reduced-volume). With
--back, each is then followed back: in Vhat at w' to the scene's Vhat, then by
deflation.rotation_starts (factor w' / w) in w to the scene's w, and Newton there; prints
the solutions reached at the scene. Investigation only.

    PYTHONPATH=. python3 benchmarks/missed_paths.py --refs /tmp/branch.pkl --at-w 9
        --to-vhat 0.51 --out /tmp/ref_9_051.pkl [--back]
"""

import argparse
import pathlib
import pickle
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))


def carry(res, scene, v1, lo=0.36, hi=0.70, ds=0.005):
    """The points of res's Vhat-branch (both ways within [lo, hi]) crossing v1, solved at v1."""
    from mpi4py import MPI

    from fenics_membrane import api, solve
    from fenics_membrane.deflation import crossings, same_solution
    out = []
    for stop in (hi, lo):
        br = api.arclength(scene, "reduced_volume", scene.reduced_volume, stop, ds, res,
                           comm=MPI.COMM_SELF, max_points=120, bounds=(lo, hi))
        for near in crossings(br, "reduced_volume", v1):
            r = solve(scene.with_(reduced_volume=v1), near.guess())
            if r.converged and not any(same_solution(r, o) for o in out):
                out.append(r)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--refs", required=True)
    ap.add_argument("--at-w", type=float, required=True)
    ap.add_argument("--w", type=float, default=4.0)
    ap.add_argument("--reduced-volume", type=float, default=0.48)
    ap.add_argument("--to-vhat", type=float, required=True)
    ap.add_argument("--cells", type=int, default=256)
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--out", default=None)
    ap.add_argument("--back", action="store_true")
    a = ap.parse_args(argv)
    from mpi4py import MPI

    from fenics_membrane import Scene, api, deflation
    from fenics_membrane.solver import ShapeSolver
    t0 = time.process_time()
    at = Scene(reduced_volume=a.reduced_volume, w=a.at_w, cells=a.cells, degree=a.degree)
    refs = [api.Result.from_dict(d) for d in
            pickle.loads(pathlib.Path(a.refs).read_bytes())[a.at_w]]
    there = []
    for r in refs:
        there += [x for x in carry(r, at, a.to_vhat)
                  if not any(deflation.same_solution(x, o) for o in there)]
    for x in there:
        print(f"at w = {a.at_w:g}, Vhat = {a.to_vhat:g}: p0 = {x.p0:.6f} necks {len(x.necks)}"
              f" rmin {min(n['r'] for n in x.necks):.4f}")
    if a.out:
        pathlib.Path(a.out).write_bytes(pickle.dumps({a.at_w: [x.as_dict() for x in there]}))
    if a.back:
        scene = Scene(reduced_volume=a.reduced_volume, w=a.w, cells=a.cells, degree=a.degree)
        starts = []
        for x in there:
            starts += [("back in Vhat", y.guess()) for y in
                       carry(x, at.with_(reduced_volume=a.to_vhat), a.reduced_volume)]
        more = deflation.rotation_starts(scene, starts=starts, factors=(a.at_w / a.w,))
        solver = ShapeSolver(scene, MPI.COMM_SELF)
        found = []
        deflation.search(solver, deflation.Deflation(solver), more, 1, 8,
                         lambda res, X, label: found.append(res) or True, plain=True)
        for f in found:
            print(f"back at w = {a.w:g}, Vhat = {a.reduced_volume:g}: p0 = {f.p0:.6f} "
                  f"necks {len(f.necks)}")
    print(f"{time.process_time() - t0:.1f} s CPU")


if __name__ == "__main__":
    main()

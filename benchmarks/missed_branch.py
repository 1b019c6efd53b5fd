"""The w-branch of a scanned solution discover misses, carried onto discover's mesh (issue 15).

The scanned solution (its (kappa(0), p0, p_ext), polished by shooting) is solved on a mesh
adapted to it (fenics_membrane/adapt.py) and followed in w on that fixed mesh from --w
to --w-to; where the branch crosses each w of --at (both halves past a fold), its point
is solved on discover's mesh (--cells, --degree) at that w. Prints those references and
pickles them ({w: [Result.as_dict()]}) to --out: only to investigate which search reaches
them (never a start of the delivered search).

    PYTHONPATH=. python3 benchmarks/missed_branch.py --scan-cache /tmp/h7_scan_w4.pkl
        --p0 31.704 --at 6,8,9 [--w-to 12] [--out /tmp/branch.pkl]
"""

import argparse
import pathlib
import pickle
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))

from trace_missed import describe, trace  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scan-cache", required=True)
    ap.add_argument("--p0", type=float, required=True)
    ap.add_argument("--w", type=float, default=4.0)
    ap.add_argument("--reduced-volume", type=float, default=0.48)
    ap.add_argument("--w-to", type=float, default=12.0)
    ap.add_argument("--at", default="8")
    ap.add_argument("--cells", type=int, default=256)
    ap.add_argument("--degree", type=int, default=2)
    ap.add_argument("--adapt", type=float, default=1e-8)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    from adapt import shot_guess

    from fenics_membrane import Scene, adapt, solve
    from fenics_membrane.deflation import crossings
    scanned = pickle.loads(pathlib.Path(a.scan_cache).read_bytes())
    s = min(scanned, key=lambda s: abs(s["p0"] - a.p0))
    scene = Scene(reduced_volume=a.reduced_volume, w=a.w, cells=64, degree=4)
    g, _ = shot_guess((s["kappa0"], s["p0"], s["p_ext"]))
    res = adapt.adapt(scene, g, tol=a.adapt)
    verts = adapt.vertices_of(res)
    scene = scene.with_(cells=res.cells)
    print(f"adapted: {res.cells} cells", describe(res, "w"))
    br = trace(scene, res, "w", a.w, a.w_to, 0.05, (0.5 * a.w, a.w_to), 400, verts)
    out = {}
    for w in (float(x) for x in a.at.split(",")):
        out[w] = []
        for near in crossings(br, "w", w):
            r = solve(Scene(reduced_volume=a.reduced_volume, w=w, cells=a.cells,
                            degree=a.degree), near.guess())
            print(f"w = {w:g}: adapted" + describe(near, "w"))
            print(f"   on P{a.degree}/{a.cells}: converged {r.converged}" + describe(r, "w"))
            if r.converged:
                out[w].append(r.as_dict())
    if a.out:
        pathlib.Path(a.out).write_bytes(pickle.dumps(out))


if __name__ == "__main__":
    main()

"""How far the missed neck-pair chain (issue 15) lies from discover's rippled starts.

At w = 4, Vhat = 0.48 discover misses the scan's p0 = 31.704 (its image on discover's mesh
is p0 = 31.961). Its branch in w crosses the rotation pass's w' = 8 (tests/
test_completeness.py). This takes that crossing, solved at w' on discover's mesh, and
prints:
- along its branch in w, how far its coefficients lie outside the rippled starts' boxes;
- its tangent angle's sine coefficients a_k (psi - pi t = sum_k a_k sin 2 k pi t; a_1 is
  the rippled prolates' elongation), against the box of discover's rippled starts
  (deflation.RIPPLES: a_2 .. a_K uniform in +-amplitude);
- the size of its Newton basin in those coordinates: of --draws rippled prolates
  (guesses.rippled) with a_2 .. a_10 drawn within +-delta of its own, how many reach it;
- with --search, the same coefficients' distance from each solution discover's own
  search (its starts, no passes) finds at w'.

    PYTHONPATH=. python3 benchmarks/missed_basin.py [--w 8] [--deltas 0.05,0.1,0.2]
        [--draws 20] [--search]
"""

import argparse
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "tests"))

from scan import scan  # noqa: E402
from test_completeness import NECK_PAIR_BOX  # noqa: E402

K = 10  # the modes compared (the rippled starts go to 8 and 10)


def coefficients(g, modes=K):
    """a_1 .. a_modes of psi(t) - pi t in sin(2 k pi t) on [0, 1]."""
    t = np.linspace(0.0, 1.0, 4001)
    dev = np.interp(t, g["t"], g["psi"]) - np.pi * t
    trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 1.24 lacks trapezoid
    return np.array([2 * trapz(dev * np.sin(2 * k * np.pi * t), t) for k in range(1, modes + 1)])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--w", type=float, default=8.0, help="the faster rotation w'")
    ap.add_argument("--deltas", default="0.05,0.1,0.2")
    ap.add_argument("--draws", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--search", action="store_true")
    a = ap.parse_args(argv)
    from mpi4py import MPI

    from fenics_membrane import Scene, api, deflation, guesses, solve
    from fenics_membrane.solver import ShapeSolver

    w, vhat = 4.0, 0.48
    s = next(t for t in scan(w, vhat, box=NECK_PAIR_BOX)[0]
             if t["embedded"] and abs(t["p0"] - 31.704) < 1e-2)
    scene = Scene(reduced_volume=vhat, w=w)
    ref = solve(scene, guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], w))
    br = api.arclength(scene, "w", w, 20.0, 0.05, ref, comm=MPI.COMM_SELF, max_points=200,
                       bounds=(2.0, 20.0))
    print(f"its branch in w from p0 = {ref.p0:.6f} at w = 4 (P2/256), every 8th point: how far "
          f"its a_k lie outside each box of rippled starts (max over k of |a_k| - amplitude)")
    for p in br.points[::8]:
        if p.converged:
            c = coefficients(p.guess())
            out = [max(max(abs(c[k - 1]) - amp, 0.0) for k in range(2, modes + 1))
                   for _, modes, amp, _ in deflation.RIPPLES]
            print(f"  w = {p.w:6.3f}  neck {min(n['r'] for n in p.necks):.3f} R  outside by "
                  + ", ".join(f"{x:.2f}" for x in out))
    fast = scene.with_(w=a.w)
    crossing = deflation.crossings(br, "w", a.w)
    if not crossing:
        sys.exit(f"the branch does not cross w = {a.w:g}")
    target = solve(fast, crossing[0].guess())
    c = coefficients(target.guess())
    print(f"the missed chain (p0 = {ref.p0:.6f} at w = 4, P2/256) at w = {a.w:g}: "
          f"p0 = {target.p0:.6f}, necks {len(target.necks)}, converged {target.converged}")
    print("  a_1 .. a_10:", " ".join(f"{x:+.3f}" for x in c))
    for count, modes, amplitude, _ in deflation.RIPPLES:
        out = [k + 1 for k in range(1, modes) if abs(c[k]) > amplitude]
        print(f"  rippled starts ({count}, a_2 .. a_{modes} in +-{amplitude:g}): "
              + (f"a_{', a_'.join(map(str, out))} outside" if out else "inside the box"))
    solver = ShapeSolver(fast, MPI.COMM_SELF)
    rng = np.random.default_rng(a.seed)
    for delta in (float(x) for x in a.deltas.split(",")):
        hits = tried = 0
        for _ in range(a.draws):
            rip = {k + 1: c[k] + rng.uniform(-delta, delta) for k in range(1, K)}
            g = guesses.rippled(rip, vhat, fast.area, w=a.w)
            if g is None:
                continue
            tried += 1
            r = solve(fast, g, solver=solver)
            hits += bool(r.converged and abs(r.p0 - target.p0) < 1e-6 * abs(target.p0))
        print(f"  basin: within +-{delta:g} of its a_2 .. a_10, {hits} of {tried} starts reach it")
    if a.search:
        found = deflation.discover(fast, comm=MPI.COMM_SELF, passes=())
        print(f"  discover's search at w = {a.w:g} (no passes): {len(found)} solutions; "
              f"max |a_k - its a_k| (k >= 2) for each:")
        for r in sorted(found, key=lambda r: r.p0):
            d = np.abs(coefficients(r.guess()) - c)[1:]
            print(f"    p0 = {r.p0:10.4f} ({len(r.necks)} necks"
                  f"{', not embedded' if r.self_intersecting or r.crosses_axis else ''}): "
                  f"{d.max():.2f}")


if __name__ == "__main__":
    main()

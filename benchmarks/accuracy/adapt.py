"""Adaptive P4 meshes against uniform ones: bead chains at w = 4, Vhat = 0.48, and the
Fig. 4 disc at w = 128 (fenics_membrane/studies/adapt.py).

Per shape it prints: the cells the adaptation ends with (from a uniform start of
START_CELLS), its estimated and true relative error of p0 and p_ext, the uniform P4
errors on 32 * 2^j cells and the uniform cells needed for the tolerance (the first
power of two that reaches it, and the count interpolated at the observed rate), and CPU
times. True errors are against a fine uniform solve: P5 on the finest uniform mesh
(2 x the last uniform P4 mesh), whose own check |P4 - P5| there is printed.

The bead chains are up-down symmetric equilibria of fenics_membrane/references/scan.py's independent
shooting scan (its table in docs/discover.md: 'w = 4, Vhat = 0.48'), polished here by shooting from
their (kappa(0), p0, p_ext) and started in the FEM from the shot profile. The disc is the
w = 0 oblate branch to Vhat = 0.51 spun up to w = 128 (demos/demo_fig4_rotation.py).

    PYTHONPATH=. /usr/bin/python3 benchmarks/accuracy/adapt.py [--tol 1e-8] [--shapes NAME,...]
"""

import argparse
import math
import time

import scipy.optimize as so

from fenics_membrane.references.scan import HalfShooting

from fenics_membrane import Scene, branch, solve  # noqa: E402
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.adapt import adapt  # noqa: E402

START_CELLS = 64
W, VHAT = 4.0, 0.48
# (kappa(0), p0, p_ext) of scanned bead chains (fenics_membrane/references/scan.py --w 4
# --reduced-volume 0.48 --refine 2), polished again below
CHAINS = {
    "4-neck chain (p0 = 45.96)": (-11.6691, 45.958917, -205.30399),
    "4-neck chain (p0 = 16.11)": (9.2285, 16.113786, -85.83151),
    "3-neck chain (p0 = 31.70)": (-1.9846, 31.704242, -145.59342),
    "3-neck chain (p0 = 4.72)": (9.1466, 4.721445, -43.37945),
    "4-neck chain (p0 = 84.07)": (19.0668, 84.070387, -363.76888),
    # scan.py with --kappa0 -45,45,61 --p0 240,600,46 --p-ext -2600,-1000,41 --refine 1
    "7-neck chain (p0 = 343.77)": (25.1776, 343.766807, -1443.25369),
}


def cpu():
    return time.process_time()


def shot_guess(q):
    sh = HalfShooting(VHAT, w=W, rtol=1e-12)
    sol = so.root(sh.residual, q, method="hybr", options={"xtol": 1e-13, "maxfev": 80})
    prof, L = sh.profile(sol.x, n=4001)
    return guesses.from_profile(prof, L, sol.x[1], sol.x[2], W), sol.x


def disc_start():
    """The Fig. 4 disc at w = 128 on P4/64 (continued from the w = 0 oblate at 0.51)."""
    sc = Scene(cells=64, degree=4)
    rest = branch(sc, "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
    # steps of 4 as tests/test_rotation.py (steps of 8 jump to another branch, p0 = -8928)
    spin = branch(sc.with_(reduced_volume=0.51), "w", 0, 128, 4, guess=rest.points[-1])
    assert spin.completed, spin.points[-1].notes
    return spin.points[-1]


def rel(res, ref, what):
    size = max(abs(ref.p0), abs(ref.p_ext), 1.0)
    return abs(getattr(res, what) - getattr(ref, what)) / size


def run(name, scene, start, tol, max_uniform, start_cells=START_CELLS):
    print(f"\n== {name}: w = {scene.w:g}, Vhat = {scene.reduced_volume:g}, P4, tol {tol:g}",
          flush=True)
    t = cpu()
    res = adapt(scene.with_(cells=start_cells, degree=4), start, tol=tol)
    t_adapt = cpu() - t
    rec = res.error_estimate["adapt"]
    print(f"adapt: {'converged' if res.converged else 'NOT CONVERGED'}, {res.cells} cells, "
          f"steps {[s['cells'] for s in rec['steps']]}, estimate {rec['estimate']:.2e}, "
          f"{t_adapt:.2f} s CPU (with the P5 estimates)", flush=True)
    uni, g = {}, start
    n = start_cells
    while n <= max_uniform:
        t = cpu()
        r = solve(scene.with_(cells=n, degree=4), start)  # as scan.py's fem_check
        if not r.converged and g is not start:
            r = solve(scene.with_(cells=n, degree=4), g)
        dt = cpu() - t
        if r.converged:
            uni[n], g = (r, dt), r
        else:
            uni[n] = (None, dt)
        n *= 2
    n_ref = 2 * max(uni)
    t = cpu()
    ref = solve(scene.with_(cells=n_ref, degree=5), g)
    t_ref = cpu() - t
    ref4 = solve(scene.with_(cells=n_ref, degree=4), ref)
    check = max(rel(ref4, ref, "p0"), rel(ref4, ref, "p_ext"))
    print(f"reference: P5/{n_ref} p0 = {ref.p0:.12g} p_ext = {ref.p_ext:.12g} "
          f"(|P4 - P5| on {n_ref} cells: {check:.1e} relative; {t_ref:.2f} s CPU)")
    true = max(rel(res, ref, "p0"), rel(res, ref, "p_ext"))
    print(f"adapted: true error p0 {rel(res, ref, 'p0'):.2e}, p_ext {rel(res, ref, 'p_ext'):.2e}"
          f" (relative); estimate / true = {rec['estimate'] / max(true, 1e-300):.2f}")
    print(f"{'uniform':>8} {'err p0':>9} {'err p_ext':>9} {'CPU s':>7}")
    errs = {}
    for n, (r, dt) in sorted(uni.items()):
        if r is None:
            print(f"{n:8d}   not converged {dt:7.2f}")
            continue
        errs[n] = max(rel(r, ref, "p0"), rel(r, ref, "p_ext"))
        print(f"{n:8d} {rel(r, ref, 'p0'):9.2e} {rel(r, ref, 'p_ext'):9.2e} {dt:7.2f}")
    enough = [n for n in sorted(errs) if errs[n] <= tol]
    needed = "more than %d" % max(uni) if not enough else str(enough[0])
    interp = ""
    if enough and enough[0] // 2 in errs:
        lo, hi = enough[0] // 2, enough[0]
        rate = math.log2(errs[lo] / errs[hi])
        interp = f", {lo * (errs[lo] / tol) ** (1 / rate):.0f} at the observed rate h^{rate:.1f}"
    print(f"uniform P4 cells needed for {tol:g}: {needed}{interp}; adapted: {res.cells}")
    return {"name": name, "adapted": res.cells, "converged": res.converged, "true": true,
            "estimate": rec["estimate"], "uniform": needed, "adapt_cpu": t_adapt}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tol", type=float, default=1e-8)
    p.add_argument("--shapes", default="all", help="comma-separated names' starts, or all")
    p.add_argument("--max-uniform", type=int, default=4096)
    p.add_argument("--start-cells", type=int, default=START_CELLS,
                   help=f"the first mesh of the chains (default {START_CELLS}; the disc: 16)")
    args = p.parse_args(argv)
    rows = []
    chain_scene = Scene(reduced_volume=VHAT, w=W)
    for name, q in CHAINS.items():
        if args.shapes != "all" and not any(name.startswith(k) for k in args.shapes.split(",")):
            continue
        g, qx = shot_guess(q)
        rows.append(run(f"{name}, shot q = ({qx[0]:.6f}, {qx[1]:.6f}, {qx[2]:.5f})",
                        chain_scene, g, args.tol, args.max_uniform, args.start_cells))
    if args.shapes == "all" or "disc" in args.shapes:
        t = cpu()
        d = disc_start()
        print(f"\n(disc at w = 128 reached by continuation on P4/64 in {cpu() - t:.1f} s CPU)")
        rows.append(run("Fig. 4 disc", Scene(reduced_volume=0.51, w=128.0), d, args.tol,
                        args.max_uniform, start_cells=16))
    print(f"\n{'shape':<60} {'adapted':>7} {'uniform':>12} {'true err':>9} {'estimate':>9} "
          f"{'CPU s':>6}")
    for r in rows:
        print(f"{r['name'][:60]:<60} {r['adapted']:7d} {r['uniform']:>12} {r['true']:9.1e} "
              f"{r['estimate']:9.1e} {r['adapt_cpu']:6.2f}" + ("" if r["converged"] else "  NOT CONVERGED"))


if __name__ == "__main__":
    main()

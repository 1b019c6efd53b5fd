"""An independent completeness scan: every up-down symmetric equilibrium at one scene.

SciPy and NumPy only (no dolfinx, no FEM): a check of the FEM search from outside it.

An up-down symmetric closed profile of length L is mirror symmetric about s = L/2, so
there psi = +-pi/2 (cos psi = 0) and kappa_s = 0 (gamma = r kappa_s = 0), and s = L/2 is
where the area from the pole reaches A/2 (dA/ds = 2 pi r > 0). From the pole the
profile is fixed by three numbers q = (kappa(0), p0, p_ext) (the regular series start of
fenics_membrane/references/baselines.py: Shooting, whose ODE is used here). So the symmetric equilibria
at (w, Vhat, c_kappa, rho, A) are the roots of

    F(q) = (cos psi, gamma, (V_half - V/2) / V) at the half-area point,

three equations in three unknowns. The scan:

1. a box of q (DEFAULT_BOX, or --kappa0, --p0, --p-ext) on an equispaced grid,
   each grid point shot at once by a vectorised classical Runge-Kutta method of fixed
   step (a trajectory that reaches r <= 0, |kappa| > 1e3 or s > 10 R before the half
   area is invalid);
2. every grid cell whose eight corners are valid and in which each of the three
   components of F takes both signs is a candidate;
3. from each candidate cell's corner of least |F|, Newton's method on the coarse F (all
   candidates at once, a finite-difference Jacobian, damped steps); the distinct coarse
   roots are polished by MINPACK's hybrid method on the accurate shooting (DOP853, rtol
   1e-10) and kept when |F| < 1e-8 there; these are the solutions.

Each solution's full profile (the half profile and its mirror image) gets the shape
diagnostics of fenics_membrane/geometry/diagnostics.py: necks, self-intersection, axis crossing
(a trajectory that reaches the axis before the half area is discarded, so a scanned
solution never crosses the axis: the count is 0 by construction), and neck_closing when a
neck is narrower than diagnostics.NECK_CLOSED * R (such a neck, r of about 0.01 R, is
not resolved by the FEM's uniform mesh of 96 to 384 P4 cells, whose p0 then differs by
1e-2).

The scan is only as complete as its box and grid, and the shooting map is exponentially
sensitive: for Fig. 5's dumbbell cos psi at the half area changes sign over 0.25 in
kappa(0) and 0.5 in p0, so the default grid misses it (a finer box around it finds it,
tests/test_scan.py). A root in a cell where a component of F changes sign twice is missed.

    python3 -m fenics_membrane.references.scan --w 4 --reduced-volume 0.48 [--fem] [--kappa0 LO,HI,N ...]

prints the table (--fem: and the FEM's p0 from each scanned profile).
"""

import argparse
import math
import time

import numpy as np
import scipy.optimize as so
from scipy.integrate import solve_ivp

from ..geometry import classify, diagnostics
from .baselines import Shooting, _Astray


class HalfShooting(Shooting):
    """Shooting from the pole to the half-area point (the mirror plane)."""

    def _integrate(self, q, dense=False):
        kappa0, p0, pe = q

        def half(s, y, *a):
            return y[4] - self.A / 2
        half.terminal, half.direction = True, 1

        def astray(s, y, *a):
            return min(y[1], 4 * self.R - y[1], 1e3 - abs(y[2]))
        astray.terminal = True
        self._calls = 0
        try:
            sol = solve_ivp(self.rhs, (self.S0, self.smax), self.start(kappa0, p0, pe),
                            method="DOP853", rtol=self.rtol, atol=self.rtol * 1e-2,
                            events=(half, astray), args=(p0, pe), dense_output=dense)
        except _Astray:
            return None
        if not sol.t_events[0].size:
            return None
        return sol

    def residual(self, q):
        sol = self._integrate(q)
        if sol is None:
            return np.array([1e3, 1e3, 1e3])
        y = sol.y_events[0][0]
        return np.array([math.cos(y[0]), y[3], (y[5] - self.V / 2) / self.V])

    def profile(self, q, n=801):
        """The full profile {s, r, z, psi, kappa} (pole to pole) and its length."""
        sol = self._integrate(q, dense=True)
        half = sol.t_events[0][0]
        s = np.linspace(self.S0, half, n)
        y = sol.sol(s)
        psi, r, kappa = y[0], y[1], y[2]
        # z from z_s = sin psi (trapezoid on the dense samples; the pole at z = 0)
        k0 = q[0]
        z = np.concatenate([[k0 / 4 * self.S0**2],
                            np.cumsum(0.5 * (np.sin(psi[1:]) + np.sin(psi[:-1])) * np.diff(s))
                            + k0 / 4 * self.S0**2])
        s = np.concatenate([[0.0], s])
        psi, r, kappa, z = (np.concatenate([[a0], a]) for a0, a in
                            ((0.0, psi), (0.0, r), (k0, kappa), (0.0, z)))
        L = 2 * half
        # the mirror image about the plane z = z(L/2), run on from s = L/2 to L
        zh = z[-1]
        full = {"s": np.concatenate([s, L - s[-2::-1]]),
                "r": np.concatenate([r, r[-2::-1]]),
                "z": np.concatenate([z, 2 * zh - z[-2::-1]]),
                # psi(L - s) = 2 psi(L/2) - psi(s), psi(L/2) = pi/2 modulo pi
                "psi": np.concatenate([psi, 2 * psi[-1] - psi[-2::-1]]),
                "kappa": np.concatenate([kappa, kappa[-2::-1]])}
        return full, L


def _rhs(y, p0, pe, W, c):
    """The shape ODE of baselines.Shooting.rhs for arrays of trajectories (rows of y)."""
    psi, r, kappa, gamma = y[0], y[1], y[2], y[3]
    sn = np.sin(psi)
    psi_s = kappa - sn / r
    K = psi_s * sn / r
    cen = W * r * (0.5 * r * psi_s + 1.5 * sn)
    gamma_s = r * (-(cen + p0 * kappa + pe) / c - 0.5 * kappa**3 + 2 * K * kappa)
    return np.stack([psi_s, np.cos(psi), gamma / r, gamma_s, 2 * np.pi * r, np.pi * r**2 * sn])


def coarse_residuals(sh, k0, p0, pe, h=0.01, s0=0.02):
    """F at the half-area point for arrays k0, p0, pe (same shape) by RK4 of step h.

    Returns (F of shape (3,) + k0.shape, valid mask)."""
    shape = k0.shape
    k0, p0, pe = (np.asarray(a, dtype=float).ravel() for a in (k0, p0, pe))
    n = k0.size
    W = sh.rho * sh.w**2
    # the pole series to fourth order in s (baselines.Shooting.start)
    k2 = -(p0 * k0 + pe) / (4 * sh.c)
    a1, a3 = k0 / 2, k2 / 4
    y = np.stack([a1 * s0 + a3 * s0**3, s0 - a1**2 * s0**3 / 6 + 0 * k0, k0 + k2 * s0**2,
                  2 * k2 * s0**2, np.pi * s0**2 + 0 * k0, np.pi * a1 * s0**4 / 4])
    out = np.full((6, n), np.nan)
    live = np.ones(n, bool)
    half = sh.A / 2
    s = s0
    with np.errstate(all="ignore"):
        while live.any() and s < sh.smax:
            idx = np.flatnonzero(live)
            yl = y[:, idx]
            a, b = p0[idx], pe[idx]
            k1 = _rhs(yl, a, b, W, sh.c)
            k2_ = _rhs(yl + 0.5 * h * k1, a, b, W, sh.c)
            k3 = _rhs(yl + 0.5 * h * k2_, a, b, W, sh.c)
            k4 = _rhs(yl + h * k3, a, b, W, sh.c)
            yn = yl + h / 6 * (k1 + 2 * k2_ + 2 * k3 + k4)
            s += h
            done = yn[4] >= half
            bad = ~np.isfinite(yn).all(axis=0) | (yn[1] <= 0) | (np.abs(yn[2]) > 1e3)
            bad &= ~done
            if done.any():  # linear interpolation to the half area
                t = (half - yl[4, done]) / (yn[4, done] - yl[4, done])
                out[:, idx[done]] = yl[:, done] + t * (yn[:, done] - yl[:, done])
            y[:, idx] = yn
            live[idx[done | bad]] = False
    F = np.stack([np.cos(out[0]), out[3], (out[5] - sh.V / 2) / sh.V])
    valid = np.isfinite(F).all(axis=0)
    return F.reshape((3,) + shape), valid.reshape(shape)


def newton_coarse(sh, q, h, iterations=25, tol=1e-9):
    """Newton's method on the coarse F for all rows of q at once (FD Jacobian).

    Rows that do not converge become NaN."""
    q = np.array(q, dtype=float)
    d = np.array([1e-6, 1e-6, 1e-5]) * (1 + np.abs(q))
    for _ in range(iterations):
        pts = np.concatenate([q] + [q + d * e for e in np.eye(3)])
        F, valid = coarse_residuals(sh, pts[:, 0], pts[:, 1], pts[:, 2], h=h)
        n = len(q)
        F0 = F[:, :n].T
        J = np.stack([(F[:, (i + 1) * n:(i + 2) * n].T - F0) / d[:, i:i + 1]
                      for i in range(3)], axis=2)
        ok = valid.reshape(4, n).all(axis=0)
        conv = ok & (np.abs(F0).max(axis=1) < tol)
        step = np.full_like(q, np.nan)
        good = ok & ~conv & (np.abs(np.linalg.det(np.where(ok[:, None, None], J, np.eye(3))))
                             > 0)
        step[good] = -np.linalg.solve(J[good], F0[good][:, :, None])[:, :, 0]
        step[conv] = 0
        # a damped step: at most a tenth of the box's typical size per iteration
        lim = np.array([1.0, 5.0, 50.0])
        fac = np.minimum(1.0, np.min(lim / (np.abs(step) + 1e-300), axis=1))
        q = q + fac[:, None] * step
        d = np.array([1e-6, 1e-6, 1e-5]) * (1 + np.abs(q))
        if conv[np.isfinite(q).all(axis=1)].all():
            break
    F, valid = coarse_residuals(sh, q[:, 0], q[:, 1], q[:, 2], h=h)
    q[~(valid & (np.abs(F).max(axis=0) < 1e-7))] = np.nan
    return q


def candidates(F, valid):
    """Grid cells (i, j, k) with eight valid corners where every component of F changes sign."""
    corners = [(a, b, c) for a in (0, 1) for b in (0, 1) for c in (0, 1)]
    n0, n1, n2 = valid.shape
    sl = lambda a, b, c: (slice(a, n0 - 1 + a), slice(b, n1 - 1 + b), slice(c, n2 - 1 + c))
    ok = np.ones((n0 - 1, n1 - 1, n2 - 1), bool)
    for cr in corners:
        ok &= valid[sl(*cr)]
    for comp in F:
        pos = np.zeros_like(ok)
        neg = np.zeros_like(ok)
        for cr in corners:
            v = comp[sl(*cr)]
            pos |= v > 0
            neg |= v < 0
        ok &= pos & neg
    return np.argwhere(ok)


DEFAULT_BOX = {"kappa0": (-8.0, 12.0, 41), "p0": (-20.0, 60.0, 41), "p_ext": (-400.0, 50.0, 46)}


def subdivide(sh, lower, width, h):
    """Each candidate cell (lower corner, common width) cut in eight: the sub-cells that
    pass the sign test, their width, and each one's corner of least |F|."""
    n = len(lower)
    g = np.arange(3) / 2
    off = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1) * width
    pts = lower[:, None, None, None, :] + off[None]
    F, valid = coarse_residuals(sh, pts[..., 0], pts[..., 1], pts[..., 2], h=h)
    norm = np.where(valid, np.sqrt((F**2).sum(axis=0)), np.inf)
    new_lower, starts = [], []
    for a in (0, 1):
        for b in (0, 1):
            for c in (0, 1):
                sub = (slice(None), slice(a, a + 2), slice(b, b + 2), slice(c, c + 2))
                ok = valid[sub].reshape(n, 8).all(axis=1)
                for comp in F:
                    v = comp[sub].reshape(n, 8)
                    ok &= (v > 0).any(axis=1) & (v < 0).any(axis=1)
                best = np.argmin(norm[sub].reshape(n, 8), axis=1)
                new_lower.append(lower[ok] + np.array([a, b, c]) * width / 2)
                starts.append(pts[sub].reshape(n, 8, 3)[ok, best[ok]])
    return np.concatenate(new_lower), width / 2, np.concatenate(starts)


def scan(w, vhat, rho=1.0, c_kappa=1.0, area=4 * math.pi, box=None, h=0.01, refine=0,
         progress=None):
    """The up-down symmetric equilibria found in the box. Returns (solutions, stats).

    refine: how many times each candidate cell is cut in eight (sub-cells that pass the
    sign test again are kept) before Newton starts from them."""
    box = dict(DEFAULT_BOX, **(box or {}))
    t0 = time.process_time()
    sh = HalfShooting(vhat, w=w, rho=rho, c_kappa=c_kappa, area=area, rtol=1e-10)
    axes = [np.linspace(*box[k]) for k in ("kappa0", "p0", "p_ext")]
    K0, P0, PE = np.meshgrid(*axes, indexing="ij")
    F, valid = coarse_residuals(sh, K0, P0, PE, h=h)
    cells = candidates(F, valid)
    t_grid = time.process_time() - t0
    if progress:
        progress(f"grid {K0.shape}: {valid.sum()} valid shots, {len(cells)} candidate cells, "
                 f"{t_grid:.1f} s")
    norm = np.sqrt((F**2).sum(axis=0))
    corners = np.array([(a, b, c) for a in (0, 1) for b in (0, 1) for c in (0, 1)])
    q0 = []
    for cell in cells:
        best = min(corners, key=lambda cr: norm[tuple(cell + cr)])
        q0.append([axes[d][cell[d] + best[d]] for d in range(3)])
    q0 = np.array(q0).reshape(-1, 3)
    lower = np.array([[axes[d][c[d]] for d in range(3)] for c in cells]).reshape(-1, 3)
    width = np.array([ax[1] - ax[0] for ax in axes])
    for level in range(refine):
        lower, width, q0 = subdivide(sh, lower, width, h)
        if progress:
            progress(f"refinement {level + 1}: {len(lower)} candidate cells, "
                     f"{time.process_time() - t0:.1f} s")
    q = newton_coarse(sh, q0, h)
    # distinct coarse roots, then each polished on the accurate shooting
    scale = np.array([1.0, 1.0, 10.0])
    sols = []
    for qc in q[np.isfinite(q).all(axis=1)]:
        if any(np.abs((qc - s) / scale).max() < 1e-2 for s in sols):
            continue
        sols.append(qc)
    if progress:
        progress(f"{len(sols)} distinct coarse roots, {time.process_time() - t0:.1f} s")
    polished = []
    for qc in sols:
        res = so.root(sh.residual, qc, method="hybr", options={"xtol": 1e-12, "maxfev": 60})
        if not res.success or np.abs(sh.residual(res.x)).max() > 1e-8:
            continue
        if any(np.abs(res.x - s).max() < 1e-6 * (1 + np.abs(res.x).max()) for s in polished):
            continue
        polished.append(res.x)
    sols = [{"q": q} for q in polished]
    diag, cls = diagnostics, classify
    out = []
    for s in sols:
        prof, L = sh.profile(s["q"])
        rep = diag.shape_report(prof, sh.R)
        out.append({"kappa0": float(s["q"][0]), "p0": float(s["q"][1]),
                    "p_ext": float(s["q"][2]), "length": float(L),
                    "necks": len(rep["necks"]), "self_intersecting": rep["self_intersecting"],
                    "crosses_axis": rep["crosses_axis"],
                    "embedded": not (rep["self_intersecting"] or rep["crosses_axis"]),
                    "neck_r": min((n["r"] for n in rep["necks"]), default=float("nan")),
                    "neck_closing": any(n["r"] < diag.NECK_CLOSED * sh.R for n in rep["necks"]),
                    "class": cls.shape_class(prof, vhat, sh.R)[0], "profile": prof})
    out.sort(key=lambda s: s["p0"])
    stats = {"grid": list(K0.shape), "valid": int(valid.sum()), "candidates": len(cells),
             "grid_seconds": t_grid, "seconds": time.process_time() - t0,
             "box": box, "step": h, "refine": refine}
    return out, stats


def counts(solutions):
    emb = sum(s["embedded"] for s in solutions)
    si = sum(s["self_intersecting"] for s in solutions)
    ax = sum(s["crosses_axis"] for s in solutions)
    closing = sum(s["embedded"] and s["neck_closing"] for s in solutions)
    return {"found": len(solutions), "embedded": emb, "self_intersecting": si, "crosses_axis": ax,
            "embedded_neck_closing": closing}


def fem_check(solutions, w, vhat, cells=(96, 192, 384, 768), degree=4, tol=1e-6):
    """Solve the FEM from each scanned profile (imports fenics_membrane, so dolfinx).

    On each mesh of `cells` in turn, started from the previous mesh's solution, until p0
    agrees with the scan's to tol * max(1, |p0|) (thin necks need the finer meshes; the
    FEM error falls as h^8). Returns a list of (scanned solution, FEM Result)."""
    from ..core.scene import Scene
    from ..studies.drivers import solve
    from ..geometry import guesses
    cells = (cells,) if isinstance(cells, int) else tuple(cells)
    out = []
    for s in solutions:
        g = guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], w)
        for n in cells:
            r = solve(Scene(reduced_volume=vhat, w=w, cells=n, degree=degree), g)
            if r.converged and abs(r.p0 - s["p0"]) < tol * max(1, abs(s["p0"])):
                break
            if r.converged:
                g = r
        out.append((s, r))
    return out


# a discover result matches a scanned solution's FEM image to this in p0 (relative)
MATCH_RTOL = 1e-6


def match(scanned, found, w, vhat, cells, degree, rtol=MATCH_RTOL):
    """[(scanned solution, FEM reference on discover's mesh, the discover result or None)]
    for each embedded scanned solution: found when a result agrees with the scanned
    profile's FEM image on the same mesh in p0 to rtol and in its number of necks."""
    out = []
    emb = [s for s in scanned if s["embedded"]]
    for s, ref in fem_check(emb, w, vhat, cells=(cells,), degree=degree, tol=0.0):
        p0, necks = (ref.p0, len(ref.necks)) if ref.converged else (s["p0"], s["necks"])
        hit = next((r for r in found if abs(r.p0 - p0) <= rtol * max(1.0, abs(p0))
                    and len(r.necks) == necks), None)
        out.append((s, ref, hit))
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description="Shooting scan for up-down symmetric equilibria")
    p.add_argument("--w", type=float, default=4.0)
    p.add_argument("--reduced-volume", type=float, default=0.48)
    p.add_argument("--rho", type=float, default=1.0)
    p.add_argument("--c-kappa", type=float, default=1.0)
    for name, key in (("--kappa0", "kappa0"), ("--p0", "p0"), ("--p-ext", "p_ext")):
        lo, hi, n = DEFAULT_BOX[key]
        p.add_argument(name, metavar="LO,HI,N", default=f"{lo:g},{hi:g},{n}",
                       help=f"the grid of {key} (default {lo:g},{hi:g},{n})")
    p.add_argument("--refine", type=int, default=0,
                   help="cut every candidate cell in eight this many times (default 0)")
    p.add_argument("--fem", action="store_true",
                   help="solve the FEM from every scanned profile and compare p0")
    args = p.parse_args(argv)
    box = {}
    for key in ("kappa0", "p0", "p_ext"):
        lo, hi, n = getattr(args, key).split(",")
        box[key] = (float(lo), float(hi), int(n))
    sols, stats = scan(args.w, args.reduced_volume, args.rho, args.c_kappa, box=box,
                       refine=args.refine,
                       progress=lambda m: print(m, flush=True))
    print(f"w = {args.w:g}, Vhat = {args.reduced_volume:g}: {counts(sols)}; "
          f"{stats['seconds']:.1f} s CPU")
    fem = dict()
    if args.fem:
        for s, r in fem_check(sols, args.w, args.reduced_volume):
            fem[id(s)] = r
    print(f"{'kappa0':>10} {'p0':>12} {'p_ext':>12} {'L':>8} {'necks':>5} {'embedded':>8} "
          f"{'self-int':>8} {'axis':>5} {'neck r':>7} {'class':>11}"
          + (f" {'FEM p0':>14} {'|dp0|':>8} {'cells':>5} {'FEM class':>11}" if args.fem else ""))
    for s in sols:
        line = (f"{s['kappa0']:10.5f} {s['p0']:12.6f} {s['p_ext']:12.5f} {s['length']:8.4f} "
                f"{s['necks']:5d} {str(s['embedded']):>8} {str(s['self_intersecting']):>8} "
                f"{str(s['crosses_axis']):>5} {s['neck_r']:7.4f} {s['class']:>11}")
        if args.fem:
            r = fem[id(s)]
            line += (f" {r.p0 if r.converged else float('nan'):14.8f} "
                     f"{abs(r.p0 - s['p0']):8.1e} {r.cells:5d} {r.klass!s:>11}")
        print(line)


if __name__ == "__main__":
    main()

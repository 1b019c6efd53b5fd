"""Energies along branches, and where two branches exchange the lower energy.

The rotating equilibria are the stationary points of the effective energy
F = H - (w^2 / 2) I at fixed area and volume, with H = c_kappa/2 int kappa^2 dA and
I = rho int r^2 dA (stationarity of F gives the shape equation of forms/__init__.py with
its centrifugal term); at w = 0, F = H.
Along a branch at fixed A and w, dF/dV = p_ext.
"""

import numpy as np


def interpolate(xs, ys, t):
    """ys(t) from samples (xs, ys): the cubic through the four samples nearest to t."""
    near = np.argsort(np.abs(xs - t))[:4]
    return float(np.polyval(np.polyfit(xs[near] - t, ys[near], min(3, len(near) - 1)), 0.0))


def crossings(a, b, key="effective_energy", x="reduced_volume"):
    """Where the energies of branches a and b cross: the x values, in increasing order.

    Both are Branches (or lists of Results) over overlapping ranges of x. The
    difference is interpolated by cubics through the four nearest points of each.
    """
    def curve(br):
        pts = [p for p in (br.points if hasattr(br, "points") else br) if p.converged]
        xs = np.array([getattr(p, x) for p in pts])
        ys = np.array([getattr(p, key) for p in pts])
        order = np.argsort(xs)
        return xs[order], ys[order]

    (xa, ya), (xb, yb) = curve(a), curve(b)
    lo, hi = max(xa[0], xb[0]), min(xa[-1], xb[-1])
    grid = np.unique(np.concatenate([xa, xb]))
    grid = grid[(grid >= lo) & (grid <= hi)]

    def diff(t):
        return interpolate(xa, ya, t) - interpolate(xb, yb, t)

    out = []
    d = [diff(t) for t in grid]
    for (t0, d0), (t1, d1) in zip(zip(grid, d), zip(grid[1:], d[1:])):
        if d0 == 0:
            out.append(float(t0))
        elif d0 * d1 < 0:
            for _ in range(60):  # bisection on the interpolant
                tm = 0.5 * (t0 + t1)
                dm = diff(tm)
                t0, d0, t1 = (tm, dm, t1) if d0 * dm > 0 else (t0, d0, tm)
            out.append(float(0.5 * (t0 + t1)))
    return out

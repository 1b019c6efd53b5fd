"""Principal moments of inertia of a surface of revolution from its profile (NumPy)."""

import math

import numpy as np


def principal_moments(profile, rho, degree):
    """{"I_zz", "I_xx"} about the centre of mass from a profile {s, r, z} at the P_k nodes
    (degree k): Gauss quadrature of the cells' interpolating polynomials.
    I_zz = rho int r^2 dA, I_xx = I_zz / 2 + rho int (z - z_c)^2 dA."""
    s, r, z = (np.asarray(profile[k], dtype=float) for k in ("s", "r", "z"))
    k = degree
    gx, gw = np.polynomial.legendre.leggauss(2 * k + 4)
    # all cells at once: each cell's k + 1 nodes, its interpolating polynomials in the
    # local coordinate t in [0, 1] (a batched Vandermonde solve), evaluated at the points
    idx = np.arange((len(s) - 1) // k)[:, None] * k + np.arange(k + 1)
    a, h = s[idx[:, 0]], s[idx[:, -1]] - s[idx[:, 0]]
    powers = np.arange(k + 1)
    V = ((s[idx] - a[:, None]) / h[:, None])[:, :, None] ** powers
    coef = np.linalg.solve(V, np.stack([r[idx], z[idx]], axis=-1))  # (cells, k+1, 2)
    rq, zq = np.moveaxis(((gx + 1) / 2)[:, None] ** powers @ coef, -1, 0)  # (cells, points)
    w = h[:, None] / 2 * gw  # int ds over the cells: (w * f).sum()
    sums = np.array([(w * rq).sum(), (w * rq * zq).sum(), (w * rq * zq**2).sum(),
                     (w * rq**3).sum()])  # int r, r z, r z^2, r^3 ds
    I_zz = 2 * math.pi * rho * sums[3]
    z2 = sums[2] - sums[1]**2 / sums[0]
    return {"I_zz": float(I_zz), "I_xx": float(I_zz / 2 + 2 * math.pi * rho * z2)}

"""Two peers of the FEM solver, written here in SciPy for the side-by-side comparison.

- PaperFD: the staggered finite differences of the paper's Section 3: r on the nodes
  x_i = i h (i = 0..N), psi on the half nodes (j - 1/2) h (j = 0..N+1, two of them
  ghosts), 2N + 6 equations for r, psi, L, p0, p_ext; Newton's method with a sparse
  finite-difference Jacobian (SciPy's column grouping) and a backtracking line search.
- Shooting: the classical shooting method for up-down symmetric shapes: from the pole,
  with a series start, the first-order system for (psi, r, kappa, gamma = r kappa_s) and
  the area and volume is integrated by an adaptive Runge-Kutta method (DOP853) up to the
  equator psi = pi/2, and Newton (MINPACK's hybrid method) adjusts kappa(0), p0 and p_ext
  so that gamma = 0 and the half area and half volume are met there.

Neither uses the FEM or dolfinx; both use rho, w, c_kappa as the paper does.
"""

import math
import time

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.integrate import solve_ivp
from scipy.optimize._numdiff import approx_derivative


class PaperFD:
    """The paper's staggered finite-difference scheme on N intervals."""

    def __init__(self, N, vhat, w=0.0, rho=1.0, c_kappa=1.0, area=4 * math.pi):
        self.N, self.w, self.rho, self.c = N, w, rho, c_kappa
        self.A = area
        R = math.sqrt(area / (4 * math.pi))
        self.V = vhat * 4 * math.pi / 3 * R**3
        self.sparsity = self._sparsity()

    def split(self, x):
        N = self.N
        return x[: N + 1], x[N + 1: 2 * N + 3], x[2 * N + 3], x[2 * N + 4], x[2 * N + 5]

    def residual(self, x):
        N, c, rho, w = self.N, self.c, self.rho, self.w
        r, psi, L, p0, pe = self.split(x)
        h = L / N
        rh = 0.5 * (r[:-1] + r[1:])                      # r at the half nodes 1..N
        ps = psi[1:-1]                                    # psi at the inner half nodes
        psi_s = (psi[2:] - psi[:-2]) / (2 * h)
        kappa = psi_s + np.sin(ps) / rh
        K = psi_s * np.sin(ps) / rh
        # (1/r)(r kappa_s)_s at the half nodes; r vanishes at the end nodes, so the fluxes
        # there are zero and no kappa beyond the inner half nodes is needed
        flux = np.zeros(N + 1)
        flux[1:-1] = r[1:-1] * (kappa[1:] - kappa[:-1]) / h
        lap = (flux[1:] - flux[:-1]) / (h * rh)
        e1 = (rho * w**2 * rh * (0.5 * rh * psi_s + 1.5 * np.sin(ps)) + p0 * kappa
              + c * (lap + 0.5 * kappa**3 - 2 * K * kappa) + pe)
        e2 = (r[1:] - r[:-1]) / h - np.cos(ps)
        bc = [r[0], r[-1], psi[0] + psi[1], psi[-2] + psi[-1] - 2 * math.pi]
        area = 2 * math.pi * h * (r.sum() - 0.5 * (r[0] + r[-1])) - self.A
        vol = math.pi * h * np.sum(rh**2 * np.sin(ps)) - self.V
        return np.concatenate([e1, e2, bc, [area, vol]])

    def _sparsity(self):
        N = self.N
        n = 2 * N + 6
        S = sp.lil_matrix((n, n), dtype=np.int8)
        for j in range(N):                   # e1 and e2 at half node j + 1
            for row in (j, N + j):
                for q in range(max(0, j - 2), min(N + 1, j + 4)):
                    S[row, q] = 1                        # r
                for q in range(max(0, j - 2), min(N + 2, j + 5)):
                    S[row, N + 1 + q] = 1                # psi
                S[row, 2 * N + 3:] = 1                   # L, p0, p_ext
        for k, cols in enumerate(([0], [N], [N + 1, N + 2], [2 * N + 1, 2 * N + 2])):
            S[2 * N + k, cols] = 1
        S[2 * N + 4, : N + 1] = 1
        S[2 * N + 4, 2 * N + 3] = 1
        S[2 * N + 5, :] = 1
        return S.tocsr()

    def initial(self, guess):
        """Unknowns from a geometric guess {t, psi, r, L} (arrays on t in [0, 1])."""
        N, L = self.N, guess["L"]
        t_nodes = np.arange(N + 1) / N
        t_half = (np.arange(N + 2) - 0.5) / N
        r = np.interp(t_nodes, guess["t"], guess["r"])
        r[0] = r[-1] = 0
        psi = np.interp(t_half, guess["t"], guess["psi"])
        psi[0], psi[-1] = -psi[1], 2 * math.pi - psi[-2]
        # multipliers: p0 = 6 c / R^2 and the virial identity 2 p0 A + 3 p_ext V = 0 (w = 0)
        R = math.sqrt(self.A / (4 * math.pi))
        p0 = 6 * self.c / R**2
        return np.concatenate([r, psi, [L, p0, -2 * p0 * self.A / (3 * self.V)]])

    def solve(self, x, tol=1e-11, max_it=50):
        """Newton with a sparse FD Jacobian. Returns (x, converged, iterations, seconds)."""
        t0 = time.perf_counter()
        f = self.residual(x)
        for it in range(1, max_it + 1):
            J = approx_derivative(self.residual, x, sparsity=self.sparsity, f0=f,
                                  method="3-point")
            dx = spla.spsolve(sp.csc_matrix(J), -f)
            lam, fn = 1.0, np.linalg.norm(f)
            while lam > 1e-4:
                xn = x + lam * dx
                fnew = self.residual(xn)
                if np.linalg.norm(fnew) < (1 - 1e-4 * lam) * fn:
                    break
                lam /= 2
            x, f = xn, fnew
            # the residual's round-off floor grows as h^-2 (the fourth-order operator)
            floor = max(tol, 1e-13 * self.N**2)
            if np.linalg.norm(f) < floor or np.linalg.norm(lam * dx) < 1e-12 * np.linalg.norm(x):
                return x, bool(np.linalg.norm(f) < floor), it, time.perf_counter() - t0
        return x, False, max_it, time.perf_counter() - t0

    def with_p0(self, x, p0, step=0.05, tol=1e-10):
        """The member with the given p0 of the one-parameter family of solutions through x.

        The scheme's Jacobian is singular at its solutions (the sawtooth of psi on the
        half nodes is a null vector, with nonzero p0 and p_ext parts), so its solutions
        come in families. This walks the family from x to p0 in steps of `step`, each by
        Gauss-Newton on the equations plus p0 = target. Returns (x, converged).
        """
        x = np.array(x, dtype=float)
        pin = np.zeros(len(x))
        pin[-2] = 1.0
        for target in np.linspace(x[-2], p0, int(abs(p0 - x[-2]) / step) + 2)[1:]:
            for _ in range(30):
                F = np.append(self.residual(x), x[-2] - target)
                if np.linalg.norm(F) < tol:
                    break
                J = np.vstack([approx_derivative(self.residual, x, method="3-point"), pin])
                x = x + np.linalg.lstsq(J, -F, rcond=None)[0]
            else:
                return x, False
        return x, True


class _Astray(Exception):
    pass


class Shooting:
    """Shooting from the pole to the equator for up-down symmetric shapes."""

    S0 = 1e-3  # the series start, r = s: its error is O(S0^4)

    def __init__(self, vhat, w=0.0, rho=1.0, c_kappa=1.0, area=4 * math.pi, rtol=1e-10):
        self.w, self.rho, self.c = w, rho, c_kappa
        self.A = area
        R = math.sqrt(area / (4 * math.pi))
        self.V = vhat * 4 * math.pi / 3 * R**3
        self.rtol = rtol
        self.R = R
        self.smax = 10 * R

    MAX_RHS = 50_000  # per integration: beyond, the trajectory is taken as failed

    def rhs(self, s, y, p0, pe):
        self._calls += 1
        if self._calls > self.MAX_RHS:
            raise _Astray
        psi, r, kappa, gamma, _, _ = y
        psi_s = kappa - math.sin(psi) / r
        K = psi_s * math.sin(psi) / r
        cen = self.rho * self.w**2 * r * (0.5 * r * psi_s + 1.5 * math.sin(psi))
        gamma_s = r * (-(cen + p0 * kappa + pe) / self.c - 0.5 * kappa**3 + 2 * K * kappa)
        return [psi_s, math.cos(psi), gamma / r, gamma_s, 2 * math.pi * r,
                math.pi * r**2 * math.sin(psi)]

    def start(self, kappa0, p0, pe):
        """The regular pole series: kappa = k0 + k2 s^2 with k2 = -(p0 k0 + p_ext) / (4 c)."""
        s = self.S0
        k2 = -(p0 * kappa0 + pe) / (4 * self.c)
        a1, a3 = kappa0 / 2, k2 / 4
        psi = a1 * s + a3 * s**3
        r = s - a1**2 * s**3 / 6
        return [psi, r, kappa0 + k2 * s**2, 2 * k2 * s**2, math.pi * s**2,
                math.pi * a1 * s**4 / 4]

    def shoot(self, q):
        kappa0, p0, pe = q
        def equator(s, y, *a):
            return y[0] - math.pi / 2
        equator.terminal, equator.direction = True, 1

        def astray(s, y, *a):  # the trajectory has left every sensible shape
            return min(y[1], 4 * self.R - y[1], 1e3 - abs(y[2]))
        astray.terminal = True
        self._calls = 0
        try:
            sol = solve_ivp(self.rhs, (self.S0, self.smax), self.start(kappa0, p0, pe),
                            method="DOP853", rtol=self.rtol, atol=self.rtol * 1e-2,
                            events=(equator, astray), args=(p0, pe))
        except _Astray:
            return np.array([1e3, 1e3, 1e3]), None
        if not sol.t_events[0].size:
            return np.array([1e3, 1e3, 1e3]), None
        y = sol.y_events[0][0]
        return np.array([y[3], y[4] - self.A / 2, y[5] - self.V / 2]), (sol.t_events[0][0], y)

    def solve(self, q0):
        """Newton on (kappa(0), p0, p_ext). Returns (q, converged, evaluations, seconds)."""
        t0 = time.perf_counter()
        res = so.root(lambda q: self.shoot(q)[0], q0, method="hybr",
                      options={"xtol": max(1e-14, self.rtol), "maxfev": 200})
        return res.x, bool(res.success), res.nfev, time.perf_counter() - t0

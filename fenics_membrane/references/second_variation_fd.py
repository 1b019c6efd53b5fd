"""An independent reference for the second variation (fenics_membrane/algorithms/stability.py):
finite differences of the full nonlinear Lagrangian of the 3D surface, NumPy only.

At a converged equilibrium, the profile's tilt angle psi is fitted by one smooth Legendre
series on [0, L]; r and z are its spectral integrals. For a displacement u(s) cos(m theta)
along the normal n, the surface X + eps u cos(m theta) n is sampled on a tensor grid
(Gauss-Legendre in s, equispaced in theta) and differentiated spectrally (the Legendre
interpolant in s, FFT in theta); its first and second fundamental forms give the mean
curvature kappa = -g^ij b_ij and dA = |X_theta x X_s| ds dtheta, hence

    H = 1/2 int kappa^2 dA,  A,  V = int z n_z dA (divergence theorem),
    I = rho int (|Y|^2 delta_ij - Y_i Y_j) dA, Y = X - centroid (the full tensor),

and the Lagrangians (the project's signs, forms/second_variation.py)

    fixed w:  H - p0 A - p_ext V - (w^2/2) I_zz         (I_zz about the centre of mass)
    fixed J:  H - p0 A - p_ext V + (J^2/2) (I^-1)_zz,    J = w I_zz at eps = 0,

with the spontaneous curvature's, the bilayer coupling's and the ADE energy's terms where
asked (lagrangian). Nothing of the independent side uses UFL or forms/. The n-point central
difference in the complex eps plane (Cauchy's integral by the trapezoid rule on |eps| = 0.01,
16 points; 12 digits, where the real second difference Richardson-extrapolated from
eps = 0.01..0.00125 gives 8 and loses the rest to round-off) is d^2 L / d eps^2 (taylor; the
real one: richardson).

Case is the bridge to the module (it imports dolfinx when made, this module does not): one
equilibrium solved by the FEM, its Stability, the smooth profile fitted to it and a trial
function u = r^m (a0 + a1 z + a2 z^2 + a3 cos psi) given both as UFL and as numbers; the
tests (tests/algorithms/test_stability_fd.py, tests/algorithms/test_ade_stability_fd.py)
and benchmarks/accuracy/stability_fd.py compare Stability.quadratic_form and its border rows
with these derivatives.
"""

import math

import numpy as np
from numpy.polynomial import legendre as leg


def legendre_grid(n, length):
    """Gauss-Legendre nodes and weights on [0, length], the Vandermonde matrix and the
    spectral differentiation matrix of the degree n - 1 interpolant through the nodes."""
    x, wq = leg.leggauss(n)
    V = leg.legvander(x, n - 1)
    Dc = np.zeros((n, n))
    for k in range(1, n):
        e = np.zeros(k + 1)
        e[k] = 1.0
        Dc[:k, k] = leg.legder(e)
    D = V @ Dc @ np.linalg.inv(V) * (2.0 / length)
    return (x + 1) * length / 2, wq * length / 2, V, D


class SmoothProfile:
    """A smooth profile from samples (s, psi) on [0, length]: psi a Legendre least-squares
    fit of the given degree, r = int cos psi, z = int sin psi (spectral integration),
    everything at n Gauss-Legendre nodes; z is measured from the centre of mass."""

    def __init__(self, s, psi, length, degree=60, n=160):
        self.length = length
        coef = leg.legfit(2 * np.asarray(s) / length - 1, psi, degree)
        self.s, self.w, V, self.D = legendre_grid(n, length)
        x = 2 * self.s / length - 1
        self.psi = leg.legval(x, coef)
        Vi = np.linalg.inv(V)

        def integral(f):
            c = leg.legint(Vi @ f, lbnd=-1) * length / 2
            return leg.legval(x, c), float(leg.legval(1.0, c))

        self.r, self.r_end = integral(np.cos(self.psi))
        z, _ = integral(np.sin(self.psi))
        self.z = z - np.sum(self.w * self.r * z) / np.sum(self.w * self.r)

    def kappa(self):
        """psi_s + sin(psi) / r at the nodes."""
        return self.D @ self.psi + np.sin(self.psi) / self.r


def measures(P, u, m, eps, n_theta=24, rho=1.0):
    """A, V, H / c_kappa, int x dA and the inertia tensor about the centroid of the
    surface X + eps u cos(m theta) n, n = (sin psi cos theta, sin psi sin theta, -cos psi)."""
    th = 2 * math.pi * np.arange(n_theta) / n_theta
    k = np.fft.fftfreq(n_theta, 1.0 / n_theta)
    phi = eps * u[:, None] * np.cos(m * th)[None, :]
    a = P.r[:, None] + phi * np.sin(P.psi)[:, None]
    X = np.stack([a * np.cos(th), a * np.sin(th), P.z[:, None] - phi * np.cos(P.psi)[:, None]])

    def d_theta(F, order):
        D = np.fft.ifft((1j * k) ** order * np.fft.fft(F, axis=-1), axis=-1)
        return D if np.iscomplexobj(F) else D.real

    def d_s(F):
        return np.einsum("ij,cjk->cik", P.D, F)

    Xs, Xt, Xtt = d_s(X), d_theta(X, 1), d_theta(X, 2)
    Xss, Xst = d_s(Xs), d_s(Xt)
    normal = np.cross(Xt, Xs, axis=0)  # outward: (sin psi, 0, -cos psi) r at theta = 0
    density = np.sqrt(np.sum(normal**2, axis=0))
    N = normal / density
    E, F, G = (np.sum(p * q, axis=0) for p, q in ((Xs, Xs), (Xs, Xt), (Xt, Xt)))
    e, f, g = (np.sum(p * N, axis=0) for p in (Xss, Xst, Xtt))
    kappa = -(G * e - 2 * F * f + E * g) / (E * G - F**2)
    W = P.w[:, None] * (2 * math.pi / n_theta) * density  # dA at the grid points
    A = np.sum(W)
    centroid = np.array([np.sum(W * X[i]) for i in range(3)]) / A
    Y = X - centroid[:, None, None]
    Y2 = np.sum(Y**2, axis=0)
    I = np.array([[rho * np.sum(W * ((i == j) * Y2 - Y[i] * Y[j])) for j in range(3)]
                  for i in range(3)])
    return {"A": A, "V": np.sum(W * X[2] * N[2]), "H": 0.5 * np.sum(W * kappa**2),
            "M": np.sum(W * kappa),
            "x_area": np.sum(W * X[0]), "I": I, "I_zz_axis": rho * np.sum(W * (X[0]**2 + X[1]**2))}


def lagrangian(P, u, m, eps, reals, fixed="w", c_kappa=1.0, rho=1.0, I0=None, c0=0.0,
               mu=0.0, ade=None):
    """The Lagrangian of the perturbed surface. The bending energy is c_kappa/2 int (kappa -
    c0)^2 dA = c_kappa (H - c0 M + c0^2 A / 2), M = int kappa dA; the bilayer coupling's
    term is -mu M (mu its multiplier), the ADE energy (k/2) (M - M0)^2 for ade = (k, M0)
    (then mu is not used: it is the equilibrium's k (M0 - M))."""
    q = measures(P, u, m, eps, rho=rho)
    value = (c_kappa * (q["H"] - c0 * q["M"] + c0**2 * q["A"] / 2)
             - reals["p0"] * q["A"] - reals["p_ext"] * q["V"])
    if ade is None:
        value = value - mu * q["M"]
    else:
        k, M0 = ade
        value = value + k / 2 * (q["M"] - M0) ** 2
    w = reals["w"]
    if fixed == "w" or w == 0:
        return value - w**2 / 2 * q["I"][2, 2]
    J = w * I0
    return value + J**2 / 2 * np.linalg.inv(q["I"])[2, 2]


def richardson(f, order, h=0.01, levels=4):
    """The first (order 1) or second (order 2) derivative of f at 0 by central
    differences at eps = h, h/2, ..., Richardson extrapolated (error O(h^(2 levels)));
    round-off limits it to about 1e-16 |f| / (h 2^(1 - levels))^2."""
    f0 = f(0.0) if order == 2 else 0.0
    steps = h / 2.0 ** np.arange(levels)
    D = [(f(e) - 2 * f0 + f(-e)) / e**2 if order == 2 else (f(e) - f(-e)) / (2 * e)
         for e in steps]
    for j in range(1, levels):
        D = [(4**j * D[i + 1] - D[i]) / (4**j - 1) for i in range(len(D) - 1)]
    return D[0]


def taylor(f, order, radius=0.01, n=16):
    """The order-th derivative of f at 0 from f at eps = radius exp(2 pi i k / n): the
    trapezoid rule of Cauchy's integral (the n-point central difference in the complex
    plane), exact up to the Taylor coefficient of order n + order times radius^n, with
    round-off 1e-16 |f| / radius^order. f real on the real axis: f(conj e) = conj f(e).
    radius 0.05 was too large for m = 3 on the oblate (off by 1e-8: the Taylor series in eps
    converges only for eps m^2 u / r below about 1); 0.005 to 0.02 agree to 1e-12."""
    e = radius * np.exp(2j * math.pi * np.arange(n // 2 + 1) / n)
    vals = np.array([f(x) for x in e]) * e ** (-order)
    full = np.concatenate([vals, np.conj(vals[1:(n + 1) // 2][::-1])])
    return math.factorial(order) * float(np.mean(full).real)


# u = r^m (a0 + a1 z + a2 z^2 + a3 cos psi), z about the centre of mass: mode m's pole
# regularity (u ~ r^m; u_s = 0 at the poles for m = 0), even and odd parts in z
COEFFICIENTS = {0: (0.5, -0.4, 0.0, 0.7), 1: (1.0, 0.3, 0.2, 0.0), 2: (0.5, -0.4, 0.0, 0.7),
                3: (1.0, 0.3, 0.2, 0.0)}


class Case:
    """One equilibrium: its ShapeSolver, Stability, smooth profile, and a trial function
    u = r^m (...) given both as UFL (one compiled expression for every m) and as numbers.
    guess: as fenics_membrane.solve takes it; fit: (degree of psi's series, nodes); scene:
    more Scene fields (c0, reduced_area_difference, alpha)."""

    def __init__(self, guess, w, cells=64, degree=4, vhat=0.75, fit=(60, 160), **scene):
        import ufl
        from dolfinx import fem
        from mpi4py import MPI
        from petsc4py import PETSc

        from ..algorithms.stability import Stability
        from ..core.scene import Scene
        from ..core.solver import ShapeSolver
        from ..studies.drivers import solve
        scene = Scene(reduced_volume=vhat, w=w, cells=cells, degree=degree, **scene)
        self.solver = ShapeSolver(scene, MPI.COMM_SELF)
        assert solve(scene, guess=guess, solver=self.solver, comm=MPI.COMM_SELF).converged
        assert self.solver.R == 1.0  # A = 4 pi: the module's unit scale is the scene's
        self.st = Stability(self.solver)
        self.reals = self.solver.reals
        prof = self.solver.profile()
        # psi sampled at 200 (or 3 x fit degree) Chebyshev points from the cells' polynomials
        # (a least-squares fit to the nodes alone is off by 3e-6 in kappa at the poles of the
        # prolate, w = 2)
        L = self.reals["L"]
        n = max(200, 3 * fit[0])
        s = L / 2 * (1 + np.cos(math.pi * (np.arange(n) + 0.5) / n))
        self.P = SmoothProfile(s, cellwise(prof["s"], prof["psi"], degree, s), L, *fit)
        # the fit is the solver's shape: its curvature is the solver's kappa field
        kappa = cellwise(prof["s"], prof["kappa"], degree, self.P.s)
        self.kappa_misfit = float(np.max(np.abs(self.P.kappa() - kappa)))
        self.I0 = measures(self.P, 0 * self.P.s, 0, 0.0)["I"][2, 2]
        msh = self.solver.msh
        self.m = fem.Constant(msh, PETSc.ScalarType(0))
        self.a = [fem.Constant(msh, PETSc.ScalarType(0)) for _ in range(4)]
        a = self.a
        self.u_ufl = lambda psi, r, z: r**self.m * (a[0] + a[1] * z + a[2] * z**2
                                                    + a[3] * ufl.cos(psi))

    def set_u(self, m, coef):
        self.m.value = m
        for c, v in zip(self.a, coef):
            c.value = v
        P = self.P
        return P.r**m * (coef[0] + coef[1] * P.z + coef[2] * P.z**2 + coef[3] * np.cos(P.psi))

    def second_variation(self, m, coef, fixed):
        """(module, independent) d^2 L / d eps^2 along u cos(m theta) n."""
        u = self.set_u(m, coef)
        q = self.st.quadratic_form(m, fixed, self.u_ufl)
        fd = taylor(lambda e: lagrangian(self.P, u, m, e, self.reals, fixed, I0=self.I0), 2)
        return q, fd

    def rows(self, m, coef, fixed="J"):
        """{name: (module row applied to the interpolated u, independent first derivative)}."""
        import ufl
        from dolfinx import fem
        u = self.set_u(m, coef)
        x = fem.Function(self.st.W)
        pts = self.st.V0.element.interpolation_points
        pts = pts() if callable(pts) else pts
        psi, _, r = ufl.split(self.solver.u)
        x.sub(0).interpolate(fem.Expression(self.u_ufl(psi, r, self.st.z), pts))
        _, border = self.st.border(m, fixed)
        X = x.x.array[: self.st.n_owned]
        module = {name: float(row @ X) for name, row, _ in border}
        P = self.P
        fd = {"area": lambda q: q["A"], "volume": lambda q: q["V"],
              "inertia": lambda q: q["I_zz_axis"], "centroid": lambda q: q["x_area"],
              "product": lambda q: q["I"][0, 2], "area_difference": lambda q: q["M"]}
        return {name: (module[name], taylor(lambda e, name=name: fd[name](measures(P, u, m, e)), 1))
                for name in module if name in fd}


def cellwise(s, values, k, query):
    """The P_k profile values (at its nodes, k + 1 per cell) evaluated at query points."""
    out = np.empty_like(query)
    cells = (len(s) - 1) // k
    c = np.clip(np.searchsorted(s[::k], query, side="right") - 1, 0, cells - 1)
    for i in range(cells):
        idx = np.arange(i * k, i * k + k + 1)
        sel = c == i
        coef = np.polyfit(s[idx] - s[idx[0]], values[idx], k)
        out[sel] = np.polyval(coef, query[sel] - s[idx[0]])
    return out

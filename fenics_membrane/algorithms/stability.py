"""Stability of an axisymmetric equilibrium: the second variation for Fourier modes m.

At a converged ShapeSolver state, a normal displacement phi = u(s) cos(m theta) gives the
second variation of the Lagrangian L = H - p0 A - p_ext V - (w^2/2) I_zz (the project's
signs, forms/second_variation.py), a 1D quadratic form in u for each m. Tangential
displacements are reparametrisations and add only multiples of dL = 0.

Discretisation, for each m: unknowns (u, beta, mu) in P_k^3 on the solver's mesh, beta the
L2 projection of u_s (its multiplier mu) standing for u_s, and beta_s for u_ss. Pole
regularity of mode m (u ~ r^m) as strong conditions: m = 0: beta = 0; m = 1: u = 0;
m >= 2: u = beta = 0. mu stays free at the poles (the projection is tested with all of
P_k): with mu = 0 there too, m = 0 kept the breathing mode (lambda = 2 p0, which the
volume constraint must remove): u = 1 plus a pole layer that cancels its volume, cheap
because beta did not see u's slope in the pole cells (lambda = -12.05 at the sphere
with p0 = -6, whose constrained spectrum starts at 48). The slope rows then have full
rank: they are counted as constraints.
Border rows and columns, on the last rank after dolfinx's numbering:

    constraints (corner 0):  dA, dV (m = 0); M-orthogonality to the exact neutral modes
                             (m = 0: axial translation cos psi; m = 1: translation sin psi
                             and, at w = 0, the tilt z sin psi + r cos psi)
    low-rank terms c b b^T (corner -1/c, eliminated exactly by the Schur complement):
        m = 1, both:    w^2 rho / A (d int x dA)^2        (I about the centre of mass)
        m = 0, fixed J: w^2 / I_zz (dI_zz)^2
        m = 1, fixed J: w^2 / I_xx (dI_xz)^2               (from the second variation
                        of the kinetic energy J^2 / (2 I), as for m = 0)

Sylvester's law: the number of unstable directions (per family: cos, and the same for sin
when m >= 1) is the KKT matrix's count of negative eigenvalues, from MUMPS's LDL^T
(Cholesky PC, Mat.getInertia), minus the constraint rows (mu's free dofs, the border
constraints) minus the low-rank rows. The lowest eigenvalues of K x = lambda M x, M the
mass int u^2 dA on u only, come from SLEPc by shift-and-invert below the spectrum (a shift
found by the same inertia count). Eigenvalues are reported in the scene's units.
"""

import math

import numpy as np
import ufl
from ufl.algorithms import expand_derivatives
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

from ..forms import second_variation as sv

from ..core import compat


class Stability:
    """The mode-m second variations at the current state of a ShapeSolver (read only)."""

    def __init__(self, solver, jit=None):
        self.solver = solver
        self.comm = solver.comm
        k = solver.scene.degree
        self.W = compat.mixed_space(solver.msh, k, 3)
        self.V0 = self.W.sub(0).collapse()[0]
        self.z = fem.Function(self.V0)
        c = lambda v=0.0: fem.Constant(solver.msh, PETSc.ScalarType(v))  # noqa: E731
        self.L, self.p0, self.p_ext, self.w, self.rho, self.ck = (c() for _ in range(6))
        self.m, self.wa, self.wb = c(), c(), c()
        # the spontaneous curvature, in the forms only where the solver has its term
        self.c0 = c() if "spontaneous" in solver.terms else 0.0
        # BC and ADE: the multiplier mu of M = int kappa dA (its term -mu M), and for m = 0
        # the constraint dM = 0 (BC) or the rank-one term k (dM)^2 (ADE)
        self.mu = c() if "area_difference" in solver.terms else 0.0
        psi, kappa, r = ufl.split(solver.u)
        U = fem.Function(self.W)  # the perturbation's point of expansion: zero
        u, beta, mu = ufl.split(U)
        v, du = ufl.TestFunction(self.W), ufl.TrialFunction(self.W)
        dx = ufl.dx(metadata={"quadrature_degree": 5 * k + 2})
        L = self.L

        def density(cos, sin):
            p = sv.Perturbation(u, beta, self.m, cos, sin, L)
            g = sv.surface(psi, kappa, r, L, p)
            return (sv.bending(g, self.ck, self.c0) + sv.tension(g, self.p0)
                    + (0.0 if isinstance(self.mu, float) else sv.area_difference(g, self.mu))
                    + sv.centrifugal(g, self.rho, self.w) + sv.pressure(p, kappa, r, self.p_ext))

        # theta integral, exact for densities quadratic in (cos m theta, sin m theta):
        # 2 pi Q(0) for m = 0 (wa = 2 pi, wb = 0), pi (Q(0) + Q(pi / 2m)) for m >= 1
        E = ((self.wa * density(1.0, 0.0) + self.wb * density(0.0, 1.0))
             + sv.slope_constraint(u, beta, mu, L)) * L * dx
        K = expand_derivatives(ufl.derivative(ufl.derivative(E, U, v), U, du))
        K = ufl.replace(K, {U: ufl.as_vector([0.0, 0.0, 0.0])})
        vu, uu = ufl.split(v)[0], ufl.split(du)[0]
        self.K_form = compat.form(K, jit)
        self.M_form = compat.form(self.wa * sv.mass(uu, vu, r) * L * dx, jit)
        rows = {
            "area": sv.area_row(vu, kappa, r),
            "volume": sv.volume_row(vu, r),
            "axial": sv.mass(ufl.cos(psi), vu, r),
            "translation": sv.mass(ufl.sin(psi), vu, r),
            "tilt": sv.mass(self.z * ufl.sin(psi) + r * ufl.cos(psi), vu, r),
            "inertia": sv.inertia_row(vu, psi, kappa, r, self.rho),
            "centroid": sv.centroid_row(vu, psi, kappa, r),
            "product": sv.product_of_inertia_row(vu, psi, kappa, r, self.z, self.rho),
        }
        if not isinstance(self.mu, float):
            rows["area_difference"] = sv.area_difference_row(vu, psi, L)
        self.row_forms = {key: compat.form(self.wa * f * L * dx, jit) for key, f in rows.items()}
        self.scalar_forms = {
            "area": compat.form(2 * math.pi * r * L * dx, jit),
            "z_area": compat.form(2 * math.pi * self.z * r * L * dx, jit),
            "I_zz": compat.form(self.rho * 2 * math.pi * r**3 * L * dx, jit),
            "z2": compat.form(self.rho * 2 * math.pi * self.z**2 * r * L * dx, jit),
            "tilt": compat.form(2 * math.pi * (self.z * ufl.sin(psi) + r * ufl.cos(psi))**2
                                * r * L * dx, jit),
            "translation": compat.form(2 * math.pi * ufl.sin(psi)**2 * r * L * dx, jit),
        }
        tdim = solver.msh.topology.dim
        ends = mesh.locate_entities_boundary(
            solver.msh, tdim - 1, lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], 1.0))
        self.pole_dofs = [fem.locate_dofs_topological(self.W.sub(i), tdim - 1, ends)
                          for i in range(3)]
        imap = self.W.dofmap.index_map
        self.n_owned = imap.size_local * self.W.dofmap.index_map_bs
        self.n_fields = imap.size_global * self.W.dofmap.index_map_bs
        self.first = imap.local_range[0] * self.W.dofmap.index_map_bs
        self.is_last = self.comm.rank == self.comm.size - 1
        self.update()

    # -- base state ---------------------------------------------------------------------

    def _scalar(self, f):
        return self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM)

    def update(self):
        """Read the solver's current state (unit scale, A = 4 pi)."""
        s = self.solver
        R, re = s.R, s.reals
        K = s.K  # the unit scale has c_kappa = 1: p0, p_ext and rho divided by c_kappa
        self.L.value, self.p0.value = re["L"] / R, re["p0"] * R**2 / K
        self.p_ext.value, self.w.value = re["p_ext"] * R**3 / K, re["w"] * R**2
        self.rho.value, self.ck.value = s.unit.rho, s.unit.c_kappa
        if not isinstance(self.c0, float):
            self.c0.value = s.unit.c0
        if not isinstance(self.mu, float):
            from ..core.solver import MU_TO_UNIT
            self.mu.value = re["mu"] * MU_TO_UNIT(R, K)
        prof = s.profile()
        t, zn = prof["s"] / re["L"], prof["z"] / R
        compat.interpolate(self.z, lambda x: np.interp(x[0], t, zn))
        compat.scatter_forward(self.z)
        self.z.x.array[:] -= self._scalar(self.scalar_forms["z_area"]) / self._scalar(
            self.scalar_forms["area"])
        compat.scatter_forward(self.z)

    def inertia(self):
        """I_zz = rho int r^2 dA and I_xx = rho int (y^2 + z^2) dA about the centre of mass,
        in the scene's units."""
        I_zz = self._scalar(self.scalar_forms["I_zz"])
        I_xx = I_zz / 2 + self._scalar(self.scalar_forms["z2"])
        R4 = self.solver.R**4 * self.solver.K
        return {"I_zz": I_zz * R4, "I_xx": I_xx * R4}

    # -- the mode-m system --------------------------------------------------------------

    def _set_mode(self, m):
        self.m.value = m
        self.wa.value, self.wb.value = (2 * math.pi, 0.0) if m == 0 else (math.pi, math.pi)
        fixed = {0: (1,), 1: (0,)}.get(m, (0, 1))
        zero = PETSc.ScalarType(0)
        return [fem.dirichletbc(zero, self.pole_dofs[i], self.W.sub(i)) for i in fixed]

    def _row(self, key, bcs):
        b = fem.petsc.assemble_vector(self.row_forms[key])
        b.ghostUpdate(PETSc.InsertMode.ADD, PETSc.ScatterMode.REVERSE)
        fem.petsc.set_bc(b, bcs, None, 0.0)
        out = b.getArray(readonly=True)[: self.n_owned].copy()
        b.destroy()
        return out

    def border(self, m, fixed="w", area=True, tilt=None, neutral=True):
        """The border rows of mode m: list of (name, owned row values, corner value).

        corner 0: a constraint; corner -1/c: the low-rank term c b b^T. tilt: remove the
        tilt as a neutral mode (default: at w = 0, unless it vanishes, as on the sphere).
        neutral=False keeps every neutral mode in (to see their eigenvalues).
        """
        bcs = self._set_mode(m)
        w, rho = float(self.w.value), float(self.rho.value)
        inertia = self.inertia()
        R4 = self.solver.R**4 * self.solver.K
        I_zz, I_xx = inertia["I_zz"] / R4, inertia["I_xx"] / R4
        out = []
        if m == 0:
            if area:
                out.append(("area", self._row("area", bcs), 0.0))
            out.append(("volume", self._row("volume", bcs), 0.0))
            model = self.solver.scene.model
            k = self.solver.ade_stiffness()
            if model == "BC":
                out.append(("area_difference", self._row("area_difference", bcs), 0.0))
            elif model == "ADE" and k > 0:
                out.append(("area_difference", self._row("area_difference", bcs), -1 / k))
            if neutral:
                out.append(("axial", self._row("axial", bcs), 0.0))
            if fixed == "J" and w * w > 0:  # (a w so small that w^2 underflows: as w = 0)
                out.append(("inertia", self._row("inertia", bcs), -I_zz / w**2))
        if m == 1:
            if neutral:
                out.append(("translation", self._row("translation", bcs), 0.0))
            if not neutral:
                tilt = False
            elif tilt is None:
                ratio = self._scalar(self.scalar_forms["tilt"]) / self._scalar(
                    self.scalar_forms["translation"])
                tilt = w == 0 and ratio > 1e-10
            if tilt:
                out.append(("tilt", self._row("tilt", bcs), 0.0))
            if w != 0:
                A = self._scalar(self.scalar_forms["area"])
                out.append(("centroid", self._row("centroid", bcs), -A / (w**2 * rho)))
                if fixed == "J":
                    out.append(("product", self._row("product", bcs), -I_xx / w**2))
        return bcs, out

    def matrices(self, m, fixed="w", area=True, tilt=None, neutral=True):
        """(K, M, k, names): the bordered KKT matrix, its mass, the number of rows to
        subtract from its negative count, and the border rows' names."""
        bcs, border = self.border(m, fixed, area, tilt, neutral)
        Kf = fem.petsc.assemble_matrix(self.K_form, bcs=bcs, diagonal=1.0)
        Kf.assemble()
        Mf = fem.petsc.assemble_matrix(self.M_form, bcs=bcs, diagonal=0.0)
        Mf.assemble()
        rows = [b for _, b, _ in border]
        corner = [c for _, _, c in border]
        K = self._bordered(Kf, rows, corner)
        M = self._bordered(Mf, [np.zeros(self.n_owned) for _ in rows], [0.0] * len(rows))
        Kf.destroy()
        Mf.destroy()
        # rows to subtract: mu's free dofs (the slope constraint) and every border row
        n_mu = self.n_fields // 3
        return K, M, n_mu + len(border), [name for name, _, _ in border]

    def _owned_count(self, dofs):
        return int(np.count_nonzero(np.asarray(dofs) < self.n_owned))

    def _bordered(self, A, rows, corner):
        """[[A, B^T], [B, diag(corner)]] as one AIJ matrix; B's rows on the last rank."""
        nb = len(rows)
        ai, aj, av = A.getValuesCSR()
        n = self.n_owned
        counts = np.diff(ai) + nb
        ptr = np.concatenate([[0], np.cumsum(counts)]).astype(PETSc.IntType)
        rows_of = np.repeat(np.arange(n), np.diff(ai))
        pos_a = np.arange(len(aj)) + nb * rows_of
        cols = np.empty(ptr[-1], dtype=PETSc.IntType)
        vals = np.empty(ptr[-1], dtype=PETSc.ScalarType)
        cols[pos_a], vals[pos_a] = aj, av
        border_ids = np.arange(self.n_fields, self.n_fields + nb, dtype=PETSc.IntType)
        if nb:
            pos_c = ptr[1:, None] - nb + np.arange(nb)[None, :]
            cols[pos_c] = border_ids[None, :]
            vals[pos_c] = np.array(rows).T
        n_local = n + (nb if self.is_last else 0)
        N = self.n_fields + nb
        nnz = np.concatenate([counts, np.full(nb if self.is_last else 0, N)])
        d_nnz = np.minimum(nnz, n_local).astype(PETSc.IntType)
        o_nnz = np.minimum(nnz, N - n_local).astype(PETSc.IntType)
        B = PETSc.Mat().createAIJ(((n_local, N), (n_local, N)), nnz=(d_nnz, o_nnz),
                                  comm=self.comm)
        B.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        B.setUp()
        ptr_all = np.concatenate([ptr, np.full(nb if self.is_last else 0, ptr[-1])]
                                 ).astype(PETSc.IntType)
        B.setValuesCSR(ptr_all, cols, vals, addv=PETSc.InsertMode.INSERT)
        if nb:
            owned = np.arange(self.first, self.first + n, dtype=PETSc.IntType)
            B.setValues(border_ids, owned, np.array(rows), addv=PETSc.InsertMode.INSERT)
            if self.is_last:
                B.setValues(border_ids, border_ids, np.diag(corner),
                            addv=PETSc.InsertMode.INSERT)
        B.assemble()
        B.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return B

    # -- counts and eigenvalues ---------------------------------------------------------

    def negative_count(self, K, M=None, shift=0.0):
        """Negative (and zero) eigenvalues of K - shift M, from MUMPS's LDL^T (Cholesky).

        The matrix is first equilibrated by the congruence D A D, D = diag(1 / sqrt(max_j
        |A_ij|)), which leaves the inertia unchanged (Sylvester): its rows range over 1e9
        (pole terms m^4 u^2 / r^3 against the slope constraint's mass entries). Measured
        against LAPACK's eigvalsh (tests/test_stability.py): unequilibrated, MUMPS's
        default scaling miscounted at 128 cells (P4, Fig. 5's dumbbell: 420 for 516
        negative eigenvalues), and without scaling its null-pivot test (ICNTL(24), which
        getInertia needs) took 1 to 3 pivots for zeros at 256 cells (P2, m = 2..4).
        """
        A = K.copy()
        if shift:
            A.axpy(-shift, M, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        ai, _, av = A.getValuesCSR()
        big = np.maximum.reduceat(np.abs(av), ai[:-1]) if len(av) else np.zeros(0)
        big[np.diff(ai) == 0] = 1.0
        D = A.createVecRight()
        D.getArray()[:] = 1.0 / np.sqrt(np.where(big > 0, big, 1.0))
        A.diagonalScale(D, D)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        ksp = PETSc.KSP().create(self.comm)
        ksp.setOperators(A)
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("cholesky")
        pc.setFactorSolverType("mumps")
        pc.setFactorSetUpSolverType()
        F = pc.getFactorMatrix()
        F.setMumpsIcntl(13, 1)  # no ScaLAPACK on the root front: the inertia stays exact
        F.setMumpsIcntl(24, 1)  # null-pivot detection (getInertia needs it) ...
        F.setMumpsCntl(3, 1e-30)  # ... for pivots below 1e-30 |A| only
        F.setMumpsIcntl(8, 0)  # the matrix is equilibrated already
        pc.setUp()
        neg, zero, pos = F.getInertia()
        ksp.destroy()
        A.destroy()
        D.destroy()
        return neg, zero

    def eigenvalues(self, K, M, k, n_eigs=4, vectors=False):
        """The lowest n_eigs eigenvalues of K x = lambda M x (unit scale), ascending; with
        vectors, also the eigenvectors (bordered PETSc vectors) in the same order."""
        from slepc4py import SLEPc
        # a shift below the spectrum: no negative eigenvalue of K - sigma M beyond the k rows
        sigma = -1.0
        while self.negative_count(K, M, sigma)[0] > k:
            sigma *= 10
        eps = SLEPc.EPS().create(self.comm)
        eps.setOperators(K, M)
        eps.setProblemType(SLEPc.EPS.ProblemType.GNHEP)
        eps.setDimensions(n_eigs)
        eps.setTarget(sigma)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
        eps.setTolerances(1e-12, 200)
        st = eps.getST()
        st.setType("sinvert")
        st.setShift(sigma)
        ksp = st.getKSP()
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps")
        eps.solve()
        pairs = sorted((eps.getEigenvalue(i).real, i) for i in range(eps.getConverged()))
        vals = [v for v, _ in pairs][:n_eigs]
        vecs = []
        if vectors:
            for _, i in pairs[:n_eigs]:
                x = K.createVecRight()
                eps.getEigenvector(i, x)
                vecs.append(x)
        eps.destroy()
        return (vals, vecs) if vectors else vals

    def lowest_mode(self, m, fixed="J", nth=0):
        """The lowest eigenpair of mode m: {"eigenvalue" (scene units), "s", "u"}, u the
        normal displacement's amplitude at the profile's nodes (every rank, sorted by arc
        length, scaled to max |u| = 1); phi = u cos(m theta). nth: the (nth + 1)-th lowest
        instead."""
        K, M, k, _ = self.matrices(m, fixed)
        vals, vecs = self.eigenvalues(K, M, k, nth + 1, vectors=True)
        vals, vecs = vals[nth:], vecs[nth:] + vecs[:nth]
        V, dofs = self.W.sub(0).collapse()
        n = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        dofs = np.asarray(dofs)[:n]
        x = vecs[0].getArray(readonly=True)
        own = dofs < self.n_owned
        t = np.concatenate(self.comm.allgather(V.tabulate_dof_coordinates()[:n][own, 0]))
        u = np.concatenate(self.comm.allgather(x[dofs[own]]))
        order = np.argsort(t, kind="stable")
        u = u[order]
        u = u / u[np.argmax(np.abs(u))]
        for A in (K, M, vecs[0]):
            A.destroy()
        return {"eigenvalue": vals[0] * self.solver.K / self.solver.R**4,
                "s": t[order] * self.solver.reals["L"], "u": u * self.solver.R}

    def mode(self, m, fixed="w", n_eigs=4, area=True, tilt=None, neutral=True):
        """{"index", "eigenvalues" (scene units), "neutral"} of mode m."""
        K, M, k, names = self.matrices(m, fixed, area, tilt, neutral)
        neg, zero = self.negative_count(K)
        index = neg - k
        eig = self.eigenvalues(K, M, k, n_eigs)
        K.destroy()
        M.destroy()
        neutral = sum(name in ("axial", "translation", "tilt") for name in names)
        R4 = self.solver.R**4 / self.solver.K
        return {"index": int(index), "eigenvalues": [float(x / R4) for x in eig],
                "neutral": int(neutral), "zero_pivots": int(zero)}

    def quadratic_form(self, m, fixed, u_func):
        """K(u, u) with the mode's low-rank terms, for u = u_func(psi, r, z) (UFL) and beta
        the L2 projection of u_s: the second derivative of the Lagrangian along the normal
        displacement u cos(m theta) (unit scale)."""
        bcs, border = self.border(m, fixed)
        psi, kappa, r = ufl.split(self.solver.u)
        x = fem.Function(self.W)
        pts = self.V0.element.interpolation_points  # a method up to dolfinx 0.9, then a property
        pts = pts() if callable(pts) else pts
        x.sub(0).interpolate(fem.Expression(u_func(psi, r, self.z), pts))
        compat.scatter_forward(x)
        # beta: the slope constraint's projection of u_s, with beta's pole conditions
        V1, dofs1 = self.W.sub(1).collapse()
        b, e = ufl.TrialFunction(V1), ufl.TestFunction(V1)
        u = x.sub(0)
        bc1 = [fem.dirichletbc(PETSc.ScalarType(0), fem.locate_dofs_topological(
            V1, 0, mesh.locate_entities_boundary(
                self.solver.msh, 0, lambda p: np.isclose(p[0], 0) | np.isclose(p[0], 1))), V1)] \
            if m != 1 else []
        beta = fem.petsc.LinearProblem(
            b * e * ufl.dx, u.dx(0) / self.L * e * ufl.dx, bcs=bc1,
            petsc_options={"ksp_type": "preonly", "pc_type": "lu"}).solve()
        x.x.array[dofs1] = beta.x.array
        compat.scatter_forward(x)
        Kf = fem.petsc.assemble_matrix(self.K_form, bcs=bcs, diagonal=1.0)
        Kf.assemble()
        X = Kf.createVecRight()
        X.getArray()[:] = x.x.array[: self.n_owned]
        Y = X.duplicate()
        Kf.mult(X, Y)
        q = Y.dot(X)
        for _, row, corner in border:
            if corner != 0:
                q += -self.comm.allreduce(float(row @ X.getArray(readonly=True))) ** 2 / corner
        Kf.destroy()
        return q

    def rigid_tilt(self, fixed="w"):
        """(K(u_t, u_t), closed formula) for the tilt u_t = z sin psi + r cos psi (m = 1),
        scene units: w^2 (I_zz - I_xx) at fixed w, w^2 I_zz (I_zz - I_xx) / I_xx at fixed J
        (the energy's change w^2 alpha^2 (I_zz - I_xx) / 2 under a rotation by alpha, times
        2 / alpha^2)."""
        q = self.quadratic_form(1, fixed, lambda psi, r, z: z * ufl.sin(psi) + r * ufl.cos(psi))
        I = self.inertia()
        w = self.solver.reals["w"]
        closed = w**2 * (I["I_zz"] - I["I_xx"])
        if fixed == "J":
            closed *= I["I_zz"] / I["I_xx"]
        return q * self.solver.R**2 * self.solver.K, closed


def stability(solver, modes=4, n_eigs=4, jit=None, st=None):
    """The JSON contract's "stability" and "inertia" of the solver's current state.

    stability: {"modes": [0..M], "fixed_w": {"<m>": {"index", "eigenvalues", "neutral"}},
    "fixed_J": {...}, "stable_fixed_w", "stable_fixed_J"}; index and neutral count one
    family (cos m theta; for m >= 1 the sin family has the same numbers). st: a Stability
    of this solver to reuse (it reads the solver's current state).
    """
    if st is None:
        st = Stability(solver, jit)
    else:
        st.update()
    out = {"modes": list(range(modes + 1))}
    for fixed in ("w", "J"):
        table = {}
        for m in range(modes + 1):
            res = st.mode(m, fixed, n_eigs)
            res.pop("zero_pivots")
            table[str(m)] = res
        out["fixed_" + fixed] = table
    for fixed in ("w", "J"):
        out["stable_fixed_" + fixed] = all(v["index"] == 0
                                           for v in out["fixed_" + fixed].values())
    inertia = st.inertia()
    inertia["tumbles"] = bool(inertia["I_zz"] < inertia["I_xx"]) and solver.reals["w"] != 0
    return out, inertia


def release(comm):
    """Free the PETSc objects whose Python references are gone. petsc4py 3.18 defers the
    destruction of objects on a communicator to a collective garbage_cleanup; without it
    every factorisation of a stability point stayed allocated (measured: about 9.5 MB per
    point on P4/48, and a phase diagram grew to 9.6 GB per rank). Collective on comm."""
    import gc
    gc.collect()
    if hasattr(PETSc, "garbage_cleanup"):
        PETSc.garbage_cleanup(comm)




# The fewest profile intervals (cells x degree) on which the modes' constraints (up to
# three for m = 0) leave a meaningful space: on P1/3 cells the factorisation is singular,
# and on Debian 13 MUMPS returns eigenvalues of -1e18 instead of failing.
MIN_NODES = 8


def scene_of(res, grading=0.0):
    """The scene of a Result (its physics and model, mesh and degree)."""
    from ..core.scene import Scene
    return Scene.derived(reduced_volume=res.reduced_volume, w=res.w, rho=res.rho,
                         c_kappa=res.c_kappa, c0=getattr(res, "c0", 0.0), area=res.area,
                         cells=res.cells, degree=res.degree, grading=grading,
                         reduced_area_difference=getattr(res, "reference_area_difference", None),
                         alpha=getattr(res, "alpha", None))


def solver_for(solver, st, res, grading, comm):
    """(solver, st, scene) to compute the stability of a Result on its own mesh: the given
    solver (and its Stability st) set to the Result's scene where it fits, else a new
    solver with the scene's terms (and st None)."""
    from ..core.solver import ALL_TERMS, ShapeSolver
    scene = scene_of(res, grading)
    try:
        solver.set_parameters(scene)
    except (AttributeError, ValueError):
        terms = [t for t in ALL_TERMS if t in ShapeSolver.terms_of(scene)]
        solver, st = ShapeSolver(scene, comm, terms=terms), None
    return solver, st, scene

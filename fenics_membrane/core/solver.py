"""The bordered nonlinear system for (psi, kappa, r; L, p0, p_ext, w) and its PETSc SNES.

Unknowns: the mixed P_k field u = (psi, kappa, r) on a 1D mesh of [0, 1] in scaled
arc length, and four reals theta = (L, p0, p_ext, w), in the slots REALS. dolfinx has no
Real space, so the reals are appended to dolfinx's global numbering: every rank owns its
dolfinx dofs as numbered by dolfinx, and the last rank also owns the reals, after its
field entries. A bordered vector is [u owned; theta on the last rank]. The Jacobian

    [ dF/du   dF/dtheta ]      rows: field equations (E1, E3, E2) and the border rows
    [ dg/du   dg/dtheta ]            ROWS: g = (turning - pi, area - A, volume - V, w - w0)

The last two border rows have variants: p_ext - p0_ext in place of the volume (a given
pressure), and w I - J in place of w - w0 (a given angular momentum, w unknown).
The area-difference models (scene.model BC and ADE) have a fifth real, mu (slot I_MU),
the multiplier of M = int kappa dA, and a fifth row (G_AREA_DIFFERENCE): M - M0 (BC) or
(mu + k (M - M0)) / (1 + k) with k = alpha pi c_kappa / (4 A) (ADE: mu = dE/dM0 of the
penalty (k/2) (M - M0)^2); the SC model has neither (self.nr = 4 reals, 5 with mu).

It is solved by Keller's bordering on the LU of the field block dF/du alone
(fenics_membrane/core/bordering.py; -membrane_bordering full instead factors it as one AIJ
matrix, self.J). Its blocks are filled from forms compiled once: dF/du by ufl.derivative, the
columns dF/dtheta and the corner dg/dtheta by ufl.diff with respect to the
wrapped Constants, the rows dg/du by ufl.derivative of the functionals.
Strong conditions psi(0) = 0, r(0) = 0 are identity rows.

Algorithms (fenics_membrane/algorithms/continuation.py, deflation.py) see only the problem interface
of fenics_membrane/core/problem.py, which ShapeSolver implements: residual, jacobian and
solve_linear, the derivative of the residual with respect to any scene parameter by name
(derivative), one assembled inner product (inner, norm), state and set_state, and the
functionals. Pseudo-arclength continuation adds its own row and column around them.

Units: the discrete problem is posed at the scale of the scene the solver was built for,
scaled to area 4 pi (R = 1), by the paper's scaling remark: if (Gamma, p0, p_ext) solves the
scene with area A = 4 pi R^2 and rotation w, then (Gamma / R, R^2 p0, R^3 p_ext) solves it
with area 4 pi and rotation R^2 w; and the shape equation is divided by c_kappa (p0, p_ext,
rho and J with it). Unknowns, residuals and tolerances are then of order one for any area;
guesses go in and results come out in the scene's own units. The units (R, K) stay those of
the first scene while parameters change (a branch in the area or in c_kappa runs at fixed
units, down to c_kappa = 0).
"""

import math
import time

import numpy as np
import ufl
from ufl.algorithms.analysis import extract_type
from dolfinx import fem, mesh
from mpi4py import MPI
from petsc4py import PETSc

from .. import forms

from . import bordering, compat, newton, ranks
from .scene import PARAMETERS, Scene

PSI, KAPPA, R = 0, 1, 2
# the slots of the reals in a bordered vector (after the fields, on the last rank), and
# of the border rows (the constraints g, in the same order)
REALS = ("L", "p0", "p_ext", "w")
ROWS = ("turning", "area", "volume", "rotation")
NR = len(REALS)  # the base model's reals; a solver has self.nr (NR + 1 with mu)
I_L, I_P0, I_PEXT, I_W = range(NR)
G_TURNING, G_AREA, G_VOLUME, G_ROTATION = range(NR)
I_MU = G_AREA_DIFFERENCE = NR  # BC and ADE: the multiplier mu and its row
# The factor that takes each of the scene's parameters (scene.PARAMETERS, those that
# continuation can vary by name) from the scene's units to the solver's (R: the radius
# of the first scene, K: its c_kappa, or 1 for the pure fluid); see the module's docstring.
TO_UNIT = {"reduced_volume": lambda R, K: 1.0, "w": lambda R, K: R**2,
           "rho": lambda R, K: 1 / K, "c_kappa": lambda R, K: 1 / K,
           "area": lambda R, K: 1 / R**2, "p_ext": lambda R, K: R**3 / K,
           "angular_momentum": lambda R, K: 1 / (R**2 * K), "c0": lambda R, K: R,
           "reduced_area_difference": lambda R, K: 1.0, "alpha": lambda R, K: 1.0}
# mu (an energy per length, like c_kappa / R) to the solver's units; M (a length) is M / R
MU_TO_UNIT = lambda R, K: R / K  # noqa: E731
ALL_TERMS = ("psi_relation", "r_relation", "tension", "pressure", "bending", "spontaneous",
             "area_difference", "centrifugal")


def unknowns(scene):
    """The number of unknowns of the scene's discrete problem: three P_k fields and the
    reals (four, five with the area difference's multiplier)."""
    return 3 * (scene.degree * scene.cells + 1) + NR + (scene.model != "SC")


def not_continuable(scene, name):
    """None if the scene parameter `name` can be varied in `scene`, else why not."""
    if name not in PARAMETERS:
        return f"unknown parameter {name!r} (one of {', '.join(PARAMETERS)})"
    why = {"p_ext": scene.p_ext is None and "p_ext is a parameter only at a given pressure "
                                            "(a scene with p_ext)",
           "reduced_volume": scene.p_ext is not None and "at a given pressure the reduced "
                                                          "volume is an outcome, not a parameter",
           "angular_momentum": scene.angular_momentum is None and "angular_momentum is a "
                               "parameter only at a given J (a scene with angular_momentum)",
           "w": scene.angular_momentum is not None and "at a given angular momentum w is an "
                                                       "outcome, not a parameter",
           "reduced_area_difference": scene.reduced_area_difference is None and
           "reduced_area_difference is a parameter only in the BC and ADE models (a scene "
           "with reduced_area_difference)",
           "alpha": scene.alpha is None and "alpha is a parameter only in the ADE model (a "
                                            "scene with alpha and reduced_area_difference)"}.get(name)
    return why or None


def _checked_vertices(vertices, scene):
    """vertices as an array: cells + 1 increasing positions from 0 to 1 (else ValueError)."""
    v = np.asarray(vertices, dtype=float)
    if v.shape != (scene.cells + 1,) or v[0] != 0.0 or v[-1] != 1.0 \
            or not (np.diff(v) > 0).all() or scene.grading:
        raise ValueError(f"vertices must be {scene.cells + 1} increasing positions from 0 to 1 "
                         f"(and no grading), got {v.shape[0] if v.ndim else v} of them")
    return v


class ShapeSolver:
    """The discrete problem of one scene: mesh, space, forms, bordered matrix, SNES.

    The structure (which terms, mesh, degree) is fixed at construction; the
    parameter values (w, rho, c_kappa, A, Vhat) can change between solves, which
    is what continuation does. Only the terms the scene needs are compiled: no
    centrifugal form at w = 0, no bending form at c_kappa = 0.
    """

    def __init__(self, scene: Scene, comm=MPI.COMM_WORLD, options_prefix="", jit=None,
                 terms=None, vertices=None):
        # comm: the ranks that share the work; self.comm: those that share the mesh, the
        # same or, below the crossover, this rank alone (work_comm; self.serial: the
        # Newton solve then runs on rank 0 and the other ranks take its answer)
        self.ranks_comm = comm
        self.comm = ranks.work_comm(comm, unknowns(scene), options_prefix)
        self.serial = self.comm is not comm
        comm = self.comm
        # the units, fixed for the solver's life (see the module's docstring)
        self.R = scene.radius
        self.K = scene.c_kappa if scene.c_kappa > 0 else 1.0
        self._scale(scene)
        self.prefix = options_prefix
        self.msh = compat.unit_interval(comm, scene.cells)
        # vertices: the positions in [0, 1] of the scene.cells + 1 mesh vertices, in place
        # of the uniform (or graded) ones: an adapted mesh (fenics_membrane/studies/adapt.py).
        self.vertices = None if vertices is None else _checked_vertices(vertices, scene)
        if self.vertices is not None:
            x = self.msh.geometry.x
            x[:, 0] = self.vertices[np.rint(x[:, 0] * scene.cells).astype(int)]
        if scene.grading:
            # t = xi - a sin(2 pi xi) / (2 pi): cells shrink by 1 - a at both poles,
            # a smooth map, so the rates of convergence stay.
            x = self.msh.geometry.x
            x[:, 0] -= scene.grading * np.sin(2 * np.pi * x[:, 0]) / (2 * np.pi)
        self.W = compat.mixed_space(self.msh, scene.degree, 3)
        self.u = fem.Function(self.W)

        c = lambda v: fem.Constant(self.msh, PETSc.ScalarType(v))  # noqa: E731
        # The reals (slots REALS), each wrapped once in a ufl.variable so that ufl.diff
        # finds it; so are the parameters that enter the forms (rho, c_kappa, c0), for
        # the residual's derivative with respect to them (derivative).
        # terms: the scene's own, or more (a branch in w that starts at w = 0 needs the
        # centrifugal term from its first step on).
        self.terms = self.terms_of(scene) if terms is None else tuple(terms)
        # the multiplier mu of the area difference (BC, ADE) is a fifth real
        self.nr = NR + ("area_difference" in self.terms)
        self._real_consts = [c(1.0), c(0.0), c(0.0), c(self.unit.w)] + [c(0.0)] * (self.nr - NR)
        self._real_vars = [ufl.variable(k) for k in self._real_consts]
        self.rho, self.c_kappa = c(self.unit.rho), c(self.unit.c_kappa)
        self.c0 = c(self.unit.c0)  # the spontaneous curvature (unit scale: c0 R)
        self._param_vars = {"rho": ufl.variable(self.rho), "c_kappa": ufl.variable(self.c_kappa),
                            "c0": ufl.variable(self.c0)}
        self._param_forms = {}  # dF/d(rho, c_kappa, c0), compiled on first use
        self._mass = None  # the mass matrix of inner(), assembled on first use
        missing = set(self.terms_of(scene)) - set(self.terms)
        if missing or set(self.terms) - set(ALL_TERMS):
            raise ValueError(f"terms {self.terms} do not fit the scene (missing {missing})")
        self._build_forms(jit)
        self._build_layout()
        newton.build_snes(self)
        self._profile_solver = None

    def _scale(self, scene):
        """Record the scene and its twin in the solver's units (R, K fixed at
        construction: area A / R^2, w R^2, the shape equation divided by K, so that p0,
        p_ext, rho and J are divided by it; see TO_UNIT)."""
        self.scene = scene
        R, K = self.R, self.K
        unit = {name: getattr(scene, name) * TO_UNIT[name](R, K) for name in PARAMETERS
                if name != "reduced_volume" and getattr(scene, name) is not None}
        self.unit = scene.with_(**dict({"p_ext": None, "angular_momentum": None}, **unit))

    # -- forms ------------------------------------------------------------------------

    @staticmethod
    def terms_of(scene):
        """The names of the residual terms this scene needs, in ALL_TERMS order."""
        rotating = scene.w != 0 if scene.angular_momentum is None else scene.angular_momentum != 0
        need = {"bending": scene.c_kappa != 0, "centrifugal": rotating,
                "spontaneous": scene.c_kappa != 0 and scene.c0 != 0,
                "area_difference": scene.reduced_area_difference is not None}
        return tuple(t for t in ALL_TERMS if need.get(t, True))

    def _build_forms(self, jit):
        psi, kappa, r = ufl.split(self.u)
        chi, xi, eta = ufl.TestFunctions(self.W)
        L, p0, p_ext, w = self._real_vars[:NR]
        rho, c_kappa, c0 = (self._param_vars[k] for k in ("rho", "c_kappa", "c0"))
        # One quadrature degree for every form, so that the Jacobian is the exact
        # derivative of the discrete residual (UFL's estimates differ between a form and
        # its derivative). 5k + 2 integrates r kappa^3 xi exactly; sin and cos of psi get
        # two degrees more than their argument.
        k = self.scene.degree
        dx = ufl.dx(metadata={"quadrature_degree": 5 * k + 2})
        term = {
            "psi_relation": lambda: forms.psi_relation(psi, kappa, r, chi, L, dx),
            "r_relation": lambda: forms.r_relation(r, psi, eta, L, dx),
            "tension": lambda: forms.tension(kappa, r, xi, p0, L, dx),
            "pressure": lambda: forms.pressure(r, xi, p_ext, L, dx),
            "bending": lambda: forms.bending(psi, kappa, r, xi, L, c_kappa, dx),
            "spontaneous": lambda: forms.spontaneous_curvature(psi, kappa, r, xi, L, c_kappa,
                                                               c0, dx),
            "area_difference": lambda: forms.area_difference(psi, xi, self._real_vars[-1], L, dx),
            "centrifugal": lambda: forms.centrifugal(psi, r, xi, rho, w, L, dx),
        }
        F = self._F = sum(term[name]() for name in self.terms)
        g = [forms.turning(psi, L, dx), forms.area(r, L, dx), forms.volume(psi, r, L, dx),
             forms.moment_of_inertia(r, self.rho, L, dx)]
        if self.nr > NR:  # M = int kappa dA, the row of mu
            g.append(forms.integrated_mean_curvature(kappa, r, L, dx))

        def compiled(a):
            # Not expanded here: FFCx applies the derivatives when it compiles (a cache
            # miss), and on a hit expanding them was half the cost of a new solver (25 of
            # 56 ms at the default scene).
            return None if a.empty() else compat.form(a, jit)

        def diffs(a, vs):
            """[da/dv compiled for v in vs]; None where a does not contain v (the derivative
            is empty). a's variables are found once, not once per v."""
            present = extract_type(a, ufl.classes.Variable)
            return [compiled(ufl.diff(a, v)) if v in present else None for v in vs]

        self._compiled, self._diffs = compiled, diffs

        du = ufl.TrialFunction(self.W)
        self.F_form = compiled(F)
        self.J_form = compiled(ufl.derivative(F, self.u, du))
        self.F_cols = diffs(F, self._real_vars)
        self.g_forms = [compiled(gi) for gi in g]
        self.g_rows = [compiled(ufl.derivative(gi, self.u, ufl.TestFunction(self.W))) for gi in g]
        self.g_corner = [diffs(gi, self._real_vars) for gi in g]
        c0 = self.c0 if "spontaneous" in self.terms else 0  # no c0 in the forms at c0 = 0
        self.energy_form = compiled(forms.bending_energy(psi, kappa, r, L, self.c_kappa, dx, c0))
        self.inertia_form = self.g_forms[G_ROTATION]
        # M = int kappa dA, reported in every model (the reduced area difference)
        self.M_form = self.g_forms[G_AREA_DIFFERENCE] if self.nr > NR else \
            compiled(forms.integrated_mean_curvature(kappa, r, L, dx))

    # -- layout -----------------------------------------------------------------------

    def _build_layout(self):
        comm = self.comm
        imap = self.W.dofmap.index_map
        bs = self.W.dofmap.index_map_bs
        self.n_owned = imap.size_local * bs
        self.n_fields = imap.size_global * bs
        self.first = imap.local_range[0] * bs
        self.is_last = comm.rank == comm.size - 1
        nr = self.nr
        self.n_local = self.n_owned + (nr if self.is_last else 0)
        self.n_global = self.n_fields + nr
        self.real_rows = np.arange(self.n_fields, self.n_fields + nr, dtype=PETSc.IntType)
        self.owned_cols = np.arange(self.first, self.first + self.n_owned, dtype=PETSc.IntType)

        # Strong conditions psi(0) = 0, r(0) = 0 and r(1) = 0 are identity rows; psi(1) = pi
        # holds through the turning constraint. The continuous problem has one redundant
        # condition (a first integral), so r(1) = 0 takes the place of the r relation (E2)
        # tested with the hat function at t = 1; that row's residual is the closure
        # residual. Measured (P2, 64 cells): the Jacobian's condition number is 1.2e5
        # (elastic) and 9e6 (pure fluid). Leaving r(1) free instead has a near-null mode
        # (a small hole at the far pole) whose singular value falls as h^3.5: condition
        # 5.6e11, and L drifts at the 1e-7 level with the mesh. Replacing the last E3 row
        # instead leaves kappa(1) barely determined in the pure fluid (condition 1.6e8).
        tdim = self.msh.topology.dim
        left = mesh.locate_entities_boundary(self.msh, tdim - 1, lambda x: np.isclose(x[0], 0.0))
        right = mesh.locate_entities_boundary(self.msh, tdim - 1, lambda x: np.isclose(x[0], 1.0))

        def owned(i, facets):
            d = fem.locate_dofs_topological(self.W.sub(i), tdim - 1, facets)
            return np.unique(d[d < self.n_owned]).astype(PETSc.IntType)

        self.end_r = owned(R, right)
        self.bc_local = np.concatenate([owned(PSI, left), owned(R, left), self.end_r])
        # Rows replaced by a unit entry: (row, column) local pairs.
        self._unit_rows = list(zip(self.bc_local, self.bc_local))

        self._bc_global = (self.first + self.bc_local).astype(PETSc.IntType)

        # The field block A00, as dolfinx assembles it, the strong-condition rows made unit
        # rows in place (its pattern kept, so the LU's analysis is done once).
        self.A00 = fem.petsc.create_matrix(self.J_form)
        self.A00.setOption(PETSc.Mat.Option.KEEP_NONZERO_PATTERN, True)
        self._border = bordering.Border(comm, self.n_owned, self.nr, self.is_last)
        self.X = PETSc.Vec().createMPI((self.n_local, self.n_global), comm=comm)
        self.Fvec = self.X.duplicate()
        self._b = fem.petsc.create_vector(self.F_form)
        self._J = None  # the whole bordered AIJ matrix, built on first use (see J)

    @property
    def J(self):
        """The bordered Jacobian as one AIJ matrix (the full-LU path, deflation, tests).

        Only structural nonzeros are stored: the field block's pattern, and of the border
        the entries that are nonzero at a random state (explicit zeros of the dense
        border rows made MUMPS's analysis quadratic).
        """
        if self._J is None:
            self._build_full()
        return self._J

    def _border_pattern(self):
        """Rows of the border columns and columns of the border rows that are nonzero at
        a random state: the structural pattern (a zero there is a coincidence)."""
        saved = self.u.x.array.copy(), [k.value.copy() for k in self._real_consts]
        rng = np.random.default_rng(7)
        self.u.x.array[:] = rng.uniform(0.5, 1.5, len(self.u.x.array))
        for k in self._real_consts:
            k.value = rng.uniform(0.5, 1.5)
        cols = np.zeros((self.n_owned, self.nr), bool)
        for j, f in enumerate(self.F_cols):
            if f is not None:
                cols[:, j] = self._assemble_owned(f) != 0
        cols[self.bc_local] = False
        rows = [np.flatnonzero(self._assemble_owned(f) != 0) if f is not None
                else np.zeros(0, int) for f in self.g_rows]
        self.u.x.array[:] = saved[0]
        for k, v in zip(self._real_consts, saved[1]):
            k.value = v
        return cols, rows

    def _build_full(self):
        comm = self.comm
        cmask, self._row_pattern = self._border_pattern()
        if PETSc.Options().getBool(self.prefix + "membrane_dense_border", False):
            # the former layout, every border entry stored (for benchmarks/performance/cost.py)
            cmask[:] = True
            self._row_pattern = [np.arange(self.n_owned)] * len(self._row_pattern)
        self._assemble_field_block()
        ai, aj, _ = self.A00.getValuesCSR()
        nfield = np.diff(ai)
        counts = nfield + cmask.sum(axis=1)
        ptr = np.concatenate([[0], np.cumsum(counts)]).astype(PETSc.IntType)
        shift = ptr[:-1] - ai[:-1]
        self._pos_a = np.arange(len(aj)) + np.repeat(shift, nfield)
        ri, rj = np.nonzero(cmask)  # row-major: within a row by real index
        within = np.arange(len(ri)) - np.repeat(np.cumsum(cmask.sum(axis=1)) - cmask.sum(axis=1),
                                                cmask.sum(axis=1))
        self._pos_c = (ptr[ri] + nfield[ri] + within, ri, rj)
        cols = np.empty(ptr[-1], dtype=PETSc.IntType)
        cols[self._pos_a] = aj
        cols[self._pos_c[0]] = self.real_rows[rj]
        self._cols = cols
        # setValuesCSR fills the rank's rows from its first; on the last rank the real
        # rows follow, empty here (they are set by setValues from every rank).
        self._csr_ptr = np.concatenate([ptr, np.full(self.nr if self.is_last else 0, ptr[-1])]
                                       ).astype(PETSc.IntType)
        self._vals = np.zeros(len(cols), dtype=PETSc.ScalarType)

        lo, hi = self.first, self.first + self.n_local
        inside = ((cols >= lo) & (cols < hi)).astype(PETSc.IntType)
        d_nnz = np.add.reduceat(inside, ptr[:-1]) if len(cols) else np.zeros(0, PETSc.IntType)
        d_nnz = np.where(counts > 0, d_nnz, 0).astype(PETSc.IntType)[: self.n_owned]
        o_nnz = (counts - d_nnz).astype(PETSc.IntType)
        if self.is_last:
            d_nnz = np.concatenate([d_nnz, np.full(self.nr, self.n_local, PETSc.IntType)])
            o_nnz = np.concatenate([o_nnz, np.full(self.nr, self.n_global - self.n_local,
                                                   PETSc.IntType)])
        J = PETSc.Mat().createAIJ(((self.n_local, self.n_global), (self.n_local, self.n_global)),
                                  nnz=(d_nnz, o_nnz), comm=comm)
        J.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
        J.setUp()
        self._J = J

    # -- state ------------------------------------------------------------------------

    def _set_from(self, X):
        """Copy the bordered vector X into the Function u and the real Constants."""
        x = X.getArray(readonly=True)
        self.u.x.array[: self.n_owned] = x[: self.n_owned]
        compat.scatter_forward(self.u)
        reals = bordering.bcast_last(self.comm, x[self.n_owned:], self.nr)
        for k, v in zip(self._real_consts, reals):
            k.value = v

    def _get_into(self, X):
        x = X.getArray()
        x[: self.n_owned] = self.u.x.array[: self.n_owned]
        if self.is_last:
            x[self.n_owned:] = [k.value for k in self._real_consts]

    @property
    def reals(self):
        """L, p0, p_ext, w (and mu in BC and ADE) in the scene's units."""
        L, p0, p_ext, w = (float(k.value) for k in self._real_consts[:NR])
        out = {"L": L * self.R, "p0": p0 * self.K / self.R**2,
               "p_ext": p_ext * self.K / self.R**3, "w": w / self.R**2}
        if self.nr > NR:
            out["mu"] = float(self._real_consts[I_MU].value) / MU_TO_UNIT(self.R, self.K)
        return out

    def set_parameters(self, scene: Scene):
        """Change parameter values; the structure (terms, mesh, degree) must match."""
        mesh_of = lambda sc: (sc.cells, sc.degree, sc.grading)  # noqa: E731
        if not set(self.terms_of(scene)) <= set(self.terms) or mesh_of(scene) != mesh_of(self.scene):
            raise ValueError("scene needs a different discrete problem; build a new ShapeSolver")
        self._scale(scene)
        self.rho.value, self.c_kappa.value = self.unit.rho, self.unit.c_kappa
        self.c0.value = self.unit.c0
        # Given values start where they are prescribed, so that the first residual is
        # the field's response to the change (continuation steps).
        if scene.angular_momentum is None:
            self._real_consts[I_W].value = self.unit.w
        if scene.p_ext is not None:
            self._real_consts[I_PEXT].value = self.unit.p_ext

    def state(self):
        """A copy of the current unknowns, a bordered vector (see the module)."""
        self._get_into(self.X)
        return self.X.copy()

    def set_state(self, X):
        X.copy(self.X)
        self._set_from(self.X)

    def set_guess(self, guess):
        """Interpolate a guess {t, psi, kappa, r, L[, p0, p_ext, w]} (scene units) onto the mesh.

        psi, kappa, r are samples at t, or functions of t (interpolated exactly).
        """
        to_unit = {"psi": 1.0, "kappa": self.R, "r": 1 / self.R}
        for i, key in ((PSI, "psi"), (KAPPA, "kappa"), (R, "r")):
            f, c = guess[key], to_unit[key]
            if callable(f):
                compat.interpolate(self.u.sub(i), lambda x, f=f, c=c: c * f(x[0]))
            else:
                t, vals = np.asarray(guess["t"]), np.asarray(f) * c
                compat.interpolate(self.u.sub(i), lambda x, v=vals, t=t: np.interp(x[0], t, v))
        compat.scatter_forward(self.u)
        self.u.x.array[self.bc_local] = 0.0
        compat.scatter_forward(self.u)
        self._real_consts[I_L].value = guess["L"] / self.R
        free_w = self.scene.angular_momentum is not None and "w" in guess
        self._real_consts[I_W].value = (guess["w"] if free_w else self.scene.w) * self.R**2
        if self.nr > NR:  # mu: the guess's, else 0
            self._real_consts[I_MU].value = guess.get("mu", 0.0) * MU_TO_UNIT(self.R, self.K)
        if "p0" in guess and "p_ext" in guess:
            self._real_consts[I_P0].value = guess["p0"] * self.R**2 / self.K
            self._real_consts[I_PEXT].value = guess["p_ext"] * self.R**3 / self.K
        else:
            self._fit_multipliers()
        self._get_into(self.X)

    def _fit_multipliers(self):
        """Guess p0 and p_ext for the current shape.

        p_ext follows from p0 by the virial identity of the equilibria,
        2 p0 A + 3 p_ext V + 2 rho w^2 I = 0 (stationarity of H - w^2 I / 2 under
        dilation; H is scale invariant). p0 is 6 c_kappa / R^2, where the oblate and
        prolate branches leave the sphere; for the pure fluid it is the least-squares
        fit of the shape equation, which is then algebraic in the curvature.
        """
        s = self.unit
        ratio = -2 * s.area / (3 * s.volume)
        w = float(self._real_consts[I_W].value)
        rot = -2 * w**2 * self._scalar(self.inertia_form) / (3 * s.volume)
        if s.c_kappa > 0:
            p0 = 6 * s.c_kappa
            if "spontaneous" in self.terms:  # the l = 2 threshold of the sphere, and the
                # energy's dilation term -c0 int kappa dA + c0^2 A (int kappa dA ~ 8 pi)
                p0 += s.c_kappa * (s.c0**2 / 2 - 2 * s.c0)
                rot += s.c_kappa * s.c0 * (s.c0 * s.area - 8 * math.pi) / (3 * s.volume)
        else:
            self._real_consts[I_P0].value, self._real_consts[I_PEXT].value = 0.0, rot
            f0 = self._assemble_owned(self.F_form)
            d = self._assemble_owned(self.F_cols[I_P0]) + ratio * self._assemble_owned(self.F_cols[I_PEXT])
            keep = np.setdiff1d(np.arange(self.n_owned), self.bc_local)
            f0, d = f0[keep], d[keep]
            p0 = -self.comm.allreduce(d @ f0) / self.comm.allreduce(d @ d)
        if s.p_ext is not None:  # a given pressure: p0 from the virial identity
            p0 = (s.p_ext - rot) / ratio
        self._real_consts[I_P0].value = p0
        self._real_consts[I_PEXT].value = ratio * p0 + rot

    # -- assembly ---------------------------------------------------------------------

    def _assemble_owned(self, f):
        """Assemble a linear form and return the owned values (a copy)."""
        with self._b.localForm() as loc:
            loc.set(0.0)
        fem.petsc.assemble_vector(self._b, f)
        self._b.ghostUpdate(PETSc.InsertMode.ADD, PETSc.ScatterMode.REVERSE)
        return self._b.getArray(readonly=True).copy()

    def _scalar(self, f):
        return 0.0 if f is None else float(bordering.sum_all(self.comm, [fem.assemble_scalar(f)])[0])

    def _scalars(self, fs):
        """Several functionals at once: one allreduce for all of them."""
        local = np.array([0.0 if f is None else fem.assemble_scalar(f) for f in fs])
        return bordering.sum_all(self.comm, local)

    def _constraints(self, rows=False):
        """The values g (ROWS, in the solver's units) and, with rows, their derivative rows.

        Returns g, or (g, rows of dg/du on the owned dofs, corner dg/dtheta).
        """
        u = self.unit
        # the volume's and the inertia's functional, row and corner only where the
        # variant uses them (they are replaced below otherwise): fewer passes
        need = [True, True, u.p_ext is None, u.angular_momentum is not None]
        need += [u.model != "SC"] * (self.nr - NR)  # M (BC, ADE)
        gf = [f if n else None for f, n in zip(self.g_forms, need)]
        flat = [f if n else None for row, n in zip(self.g_corner, need) for f in row] if rows else []
        both = self._scalars(gf + flat)
        funcs = both[: len(self.g_forms)]
        theta = [float(k.value) for k in self._real_consts]
        g = funcs - [math.pi, u.area, u.volume, 0.0, self.reference_area_difference()][:self.nr]
        if rows:
            drow = np.array([self._assemble_owned(f) if n and f is not None
                             else np.zeros(self.n_owned) for f, n in zip(self.g_rows, need)])
            corner = both[len(self.g_forms):].reshape(self.nr, self.nr)
        unit_row = lambda i: np.eye(self.nr)[i]  # noqa: E731
        if self.nr > NR and u.model == "SC":  # the slot of mu unused: mu = 0
            g[G_AREA_DIFFERENCE] = theta[I_MU]
            if rows:
                drow[G_AREA_DIFFERENCE], corner[G_AREA_DIFFERENCE] = 0.0, unit_row(I_MU)
        elif self.nr > NR and u.model == "ADE":  # (mu + k (M - M0)) / (1 + k) = 0
            # (divided by 1 + k: mu = 0 at alpha = 0, the BC row M - M0 as alpha -> infinity)
            k = self.ade_stiffness()
            g[G_AREA_DIFFERENCE] = (theta[I_MU] + k * g[G_AREA_DIFFERENCE]) / (1 + k)
            if rows:
                drow[G_AREA_DIFFERENCE] *= k / (1 + k)
                corner[G_AREA_DIFFERENCE] = (k * corner[G_AREA_DIFFERENCE] + unit_row(I_MU)) / (1 + k)
        if u.p_ext is not None:  # a given pressure in place of the volume
            g[G_VOLUME] = theta[I_PEXT] - u.p_ext
            if rows:
                drow[G_VOLUME], corner[G_VOLUME] = 0.0, unit_row(I_PEXT)
        if u.angular_momentum is None:  # a given w
            g[G_ROTATION] = theta[I_W] - u.w
            if rows:
                drow[G_ROTATION], corner[G_ROTATION] = 0.0, unit_row(I_W)
        else:  # a given angular momentum J = w I, w unknown
            w, inertia = theta[I_W], funcs[G_ROTATION]
            g[G_ROTATION] = w * inertia - u.angular_momentum
            if rows:
                drow[G_ROTATION] *= w
                corner[G_ROTATION] = w * corner[G_ROTATION] + inertia * unit_row(I_W)
        return (g, drow, corner) if rows else g

    def reference_area_difference(self):
        """M0 = 8 pi R reduced_area_difference in the solver's units (0 in the SC model)."""
        u = self.unit
        return 0.0 if u.reduced_area_difference is None else \
            8 * math.pi * u.radius * u.reduced_area_difference

    def ade_stiffness(self):
        """k = alpha pi c_kappa / (4 A) in the solver's units (the ADE penalty is
        (k/2) (M - M0)^2); 0 outside the ADE model."""
        u = self.unit
        return 0.0 if u.alpha is None else u.alpha * math.pi * u.c_kappa / (4 * u.area)

    def _bcast_reals(self, V):
        return bordering.bcast_last(self.comm, V.getArray(readonly=True)[self.n_owned:], self.nr)

    def constraint_values(self):
        """The border rows' values g (ROWS): turning - pi, area - A, volume - V (or p_ext -
        given), w - given (or w I - J), and in BC M - M0, in ADE (mu + k (M - M0)) / (1 + k), in the
        solver's units."""
        return self._constraints()

    def constraint_errors(self):
        """{name: relative error} of each constraint the scene fixes, on its own scale (not
        the residual's, whose terms grow with c0^2, p0 and w^2): the turning angle
        (psi(L) - pi over pi), the area and, where fixed, the volume, the area difference
        (BC) and the angular momentum."""
        u, g = self.unit, self._constraints()
        out = {"turning": abs(g[G_TURNING]) / math.pi, "area": abs(g[G_AREA]) / u.area}
        if u.p_ext is None:
            out["volume"] = abs(g[G_VOLUME]) / u.volume
        if u.angular_momentum is not None and u.angular_momentum != 0:
            out["angular_momentum"] = abs(g[G_ROTATION]) / abs(u.angular_momentum)
        if u.model == "BC":
            out["area_difference"] = abs(g[G_AREA_DIFFERENCE]) / max(
                abs(self.reference_area_difference()), 8 * math.pi * u.radius)
        return out

    # -- the problem interface (fenics_membrane/core/problem.py) -----------------------------

    parameters = PARAMETERS

    def continuable(self, name):
        """None if `name` can be varied in this scene, else why not (one line)."""
        return not_continuable(self.scene, name)

    def parameter(self, name):
        """The value of a scene parameter (the scene's units)."""
        return getattr(self.scene, name)

    def set_parameter(self, name, value):
        """Give one scene parameter a new value (the units stay; see the module)."""
        self.set_parameters(self.scene.with_(**{name: value}))

    def residual(self, X, F):
        """F = the bordered residual at the state X (the solver's state becomes X)."""
        self._residual(None, X, F)

    def jacobian(self, X):
        """Assemble the bordered Jacobian at X, for the next solve_linear calls."""
        self._jacobian(None, X, self._M if self.bordering == "keller" else self.J,
                       self._M if self.bordering == "keller" else self.J)
        self._full_stale = True

    def solve_linear(self, b, x):
        """x = J^-1 b with the Jacobian of the last jacobian() (the same solvers as SNES:
        Keller's bordering with its checked fallbacks, or the full LU)."""
        if self.bordering == "keller":
            self._keller.apply(None, b, x)
        else:
            self._full_solve(b, x)

    def derivative(self, name, out=None):
        """dF/d(name) at the current state, a bordered vector, per unit of the scene's
        parameter: the forms' derivative for rho, c_kappa and c0 (ufl.diff, compiled on
        first use), the border rows' for the prescribed values (reduced volume, area,
        w, p_ext, J, the reduced area difference and alpha)."""
        D = out if out is not None else self.X.duplicate()
        D.set(0.0)
        d = D.getArray()
        u = self.unit
        if name in self._param_vars:
            if name not in self._param_forms:
                self._param_forms[name], = self._diffs(self._F, [self._param_vars[name]])
            form = self._param_forms[name]
            if form is not None:
                d[: self.n_owned] = self._assemble_owned(form)
                d[self.bc_local] = 0.0
        g = np.zeros(self.nr)
        volume_fixed = u.p_ext is None
        if name == "reduced_volume" and volume_fixed:  # V = Vhat (4 pi / 3) (A / 4 pi)^1.5
            g[G_VOLUME] = -u.volume / u.reduced_volume
        elif name == "area":
            g[G_AREA] = -1.0
            if volume_fixed:
                g[G_VOLUME] = -1.5 * u.volume / u.area
        elif name == "w" and u.angular_momentum is None:
            g[G_ROTATION] = -1.0
        elif name == "p_ext" and u.p_ext is not None:
            g[G_VOLUME] = -1.0
        elif name == "angular_momentum" and u.angular_momentum is not None:
            g[G_ROTATION] = -1.0
        elif name == "rho" and u.angular_momentum is not None:  # w I, I linear in rho
            w = float(self._real_consts[I_W].value)
            g[G_ROTATION] = w * self._scalar(self.inertia_form) / u.rho
        if u.model != "SC" and name in ("reduced_area_difference", "alpha", "area", "c_kappa"):
            # the row M - M0 (BC) or mu + k (M - M0) (ADE), M0 = 8 pi R a0, k = alpha pi c / 4A
            M0, k = self.reference_area_difference(), self.ade_stiffness()
            excess = self._scalar(self.g_forms[G_AREA_DIFFERENCE]) - M0
            mu = float(self._real_consts[I_MU].value)
            dM0 = {"reduced_area_difference": 8 * math.pi * u.radius,
                   "area": M0 / (2 * u.area)}.get(name, 0.0)
            dk = {"alpha": math.pi * u.c_kappa / (4 * u.area), "area": -k / u.area,
                  "c_kappa": k / u.c_kappa}.get(name, 0.0)
            g[G_AREA_DIFFERENCE] = -dM0 if u.model == "BC" else \
                (dk * excess - k * dM0) / (1 + k) - (mu + k * excess) * dk / (1 + k) ** 2
        if self.is_last:
            d[self.n_owned:] = g
        D.scale(TO_UNIT[name](self.R, self.K))
        return D

    def inner(self, X, Y):
        """<X, Y>: the L2 product on [0, 1] of the fields (psi, kappa, r), by the mixed
        space's assembled mass matrix, so that it does not grow with the mesh, plus the
        dot product of the reals; in the solver's units. Every algorithm measures
        distances and steps with it (deflation's line search a million times in a
        discover): one mat-vec by a matrix in the states' layout (the mass matrix, 1 on the
        reals' diagonal) and two BLAS dots, the fields' summed over the ranks. (The fields'
        and the reals' dots are summed apart, as before this matrix, which keeps every
        result to the last bit; one dot over the whole state changed the last bits, and
        with them which solutions a deflated search from the guesses found: DiscoverOptions.plain_first.)"""
        if self._mass is None:
            self._mass = self._inner_matrix()
            self._my = self._mass.createVecLeft()
        self._mass.mult(X, self._my)
        n, m, y = self.n_owned, self._my.getArray(readonly=True), Y.getArray(readonly=True)
        # (np.dot: no warning for a failed step's NaN)
        if self.comm.size == 1:  # the same two dots, without the collectives' copies
            return float(np.dot(m[:n], y[:n]) + np.dot(m[n:], y[n:]))
        fields = bordering.sum_all(self.comm, [np.dot(m[:n], y[:n])])[0]
        return float(fields + np.dot(self._bcast_reals(self._my), self._bcast_reals(Y)))

    def _inner_matrix(self):
        a = ufl.inner(ufl.TrialFunction(self.W), ufl.TestFunction(self.W)) * ufl.dx
        M = fem.petsc.assemble_matrix(compat.form(a))
        M.assemble()
        ai, aj, av = M.getValuesCSR()
        M.destroy()
        n = self.nr if self.is_last else 0  # the reals' rows, on the last rank: identity
        ai = np.concatenate([ai, ai[-1] + np.arange(1, n + 1)]).astype(PETSc.IntType)
        aj = np.concatenate([aj, self.real_rows[:n]]).astype(PETSc.IntType)
        av = np.concatenate([av, np.ones(n)])
        sizes = ((self.n_local, self.n_global),) * 2
        return PETSc.Mat().createAIJ(sizes, csr=(ai, aj, av), comm=self.comm)

    def norm(self, X):
        """sqrt(<X, X>)."""
        return math.sqrt(max(self.inner(X, X), 0.0))

    def functionals(self):
        """The scalars of the current state, in the scene's units: the reals, area,
        volume, reduced volume, bending energy, the model's energy, moment of inertia,
        angular momentum and the reduced area difference M / (8 pi R)."""
        out = dict(self.reals)
        area, volume = self.area_volume()
        out.update(area=area, volume=volume,
                   reduced_volume=3 * volume / (4 * math.pi * (area / (4 * math.pi)) ** 1.5)
                   if area > 0 else math.nan,
                   bending_energy=self.bending_energy(), moment_of_inertia=self.moment_of_inertia(),
                   energy=self.energy())
        out["reduced_area_difference"] = self.area_difference() / (8 * math.pi * math.sqrt(
            area / (4 * math.pi))) if area > 0 else math.nan
        out["angular_momentum"] = out["w"] * out["moment_of_inertia"]
        return out

    def newton(self, max_it=None):
        """Newton (SNES) from the current state at the current parameters; returns
        (converged, reason, iterations, seconds). max_it: at most so many iterations
        (below SNES's own limit; None: that limit)."""
        if max_it is None:
            return self.solve()
        rtol, atol, stol, limit = self.snes.getTolerances()
        self.snes.setTolerances(max_it=min(max_it, limit))
        try:
            return self.solve()
        finally:
            self.snes.setTolerances(max_it=limit)

    def _residual(self, snes, X, F):
        self._set_from(X)
        f = F.getArray()
        f[: self.n_owned] = self._assemble_owned(self.F_form)
        x = X.getArray(readonly=True)
        f[self.bc_local] = x[self.bc_local]
        g = self.constraint_values()
        if self.is_last:
            f[self.n_owned:] = g

    def _assemble_field_block(self):
        self.A00.zeroEntries()
        fem.petsc.assemble_matrix(self.A00, self.J_form)
        self.A00.assemble()
        self.A00.zeroRows(self._bc_global, diag=1.0)

    def _assemble_border(self):
        """A00 (unit rows for the strong conditions) and the border B, C, D."""
        self._assemble_field_block()
        bd = self._border
        for j, f in enumerate(self.F_cols):
            bd.B[j] = 0.0 if f is None else self._assemble_owned(f)
        bd.B[:, self.bc_local] = 0.0
        _, bd.C[:], bd.D[:] = self._constraints(rows=True)

    def _fill_full(self, P):
        """Copy A00 and the border into the bordered AIJ matrix P (= self.J)."""
        bd = self._border
        vals = self._vals
        vals[self._pos_a] = self.A00.getValuesCSR()[2]
        pos, ri, rj = self._pos_c
        vals[pos] = bd.B[rj, ri]
        P.setValuesCSR(self._csr_ptr, self._cols, vals, addv=PETSc.InsertMode.INSERT)
        for i in range(self.nr):
            cols = self._row_pattern[i]
            if len(cols):
                P.setValues(self.real_rows[i:i + 1], self.owned_cols[cols], bd.C[i, cols],
                            addv=PETSc.InsertMode.INSERT)
        if self.is_last:
            P.setValues(self.real_rows, self.real_rows, bd.D, addv=PETSc.InsertMode.INSERT)
        P.assemble()

    def _jacobian(self, snes, X, J, P):
        self._set_from(X)
        self._assemble_border()
        if P.getType() == "python":  # the bordered shell: Keller's bordering factors A00
            self._keller.stale = True
            self._full_stale = True
            P.assemble()
        else:
            self._fill_full(P)
        if J != P:
            J.assemble()

    def _full_solve(self, F, Y):
        """The bordered step by the LU of the whole bordered matrix (the fallback)."""
        if self._full_ksp is None:
            ksp = self._full_ksp = PETSc.KSP().create(self.comm)
            ksp.setOptionsPrefix(self.prefix + "membrane_full_")
            ksp.setType("preonly")
            ksp.getPC().setType("lu")
            ksp.getPC().setFactorSolverType(newton.lu_package(self.comm))
            newton.mumps_defaults(self.prefix + "membrane_full_")
            ksp.setFromOptions()
        if self._full_stale:
            self._fill_full(self.J)
            self._full_ksp.setOperators(self.J)
            self._full_stale = False
        self._full_ksp.solve(F, Y)

    # -- SNES -------------------------------------------------------------------------

    def residual_tolerances(self):
        """(atol, floor) of the residual norm at the current state: ATOL and the round-off
        floor ROUNDOFF n^1.5, both scaled by the size of the residual's terms."""
        L, p0, p_ext, w = (abs(float(k.value)) for k in self._real_consts[:NR])
        mu = abs(float(self._real_consts[I_MU].value)) if self.nr > NR else 0.0
        scale = max(1.0, p0, p_ext, self.unit.rho * w**2, self.unit.c_kappa, mu)
        return newton.ATOL * scale, newton.ROUNDOFF * self.n_global**1.5 * scale

    def solve(self):
        """Newton from the current state. Returns (converged, reason, iterations, seconds)."""
        compat.collect_garbage(self.comm)  # (the copies dropped since the last solve)
        if self.serial and self.ranks_comm.rank > 0:
            return self._share()  # rank 0 solves (see ranks.SERIAL_BELOW)
        try:
            self._get_into(self.X)
            if self._scaled_atol:
                atol, self._floor = self.residual_tolerances()
                self.snes.setTolerances(atol=atol)
            self.comm.Barrier()
            t0 = time.perf_counter()
            self.snes.solve(None, self.X)
        except BaseException as e:
            if self.serial:  # the waiting ranks raise too (_share)
                self._share(failed=True)
            from . import interrupt
            if isinstance(e, PETSc.Error) and interrupt.pending:
                # Ctrl-C inside a callback, turned into a PETSc error
                raise KeyboardInterrupt from None
            raise
        seconds = self.comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
        reason, its = self.snes.getConvergedReason(), self.snes.getIterationNumber()
        if self.serial:
            return self._share(reason, its, seconds)
        self._set_from(self.X)
        return reason > 0, newton.reason_name(reason), its, seconds

    def _share(self, reason=0, its=0, seconds=0.0, failed=False):
        """A serial solve on several ranks: rank 0's answer to every rank (ranks.share)."""
        shared = ranks.share(self.ranks_comm, self.X, reason, its, seconds, failed)
        if shared is None:
            return None
        self._set_from(self.X)
        reason, its, seconds = shared
        return reason > 0, newton.reason_name(reason), its, seconds

    # -- diagnostics ------------------------------------------------------------------

    def closure_residual(self):
        """The one condition left free: the r relation (E2) tested at the far pole.

        psi(L) = pi and r(L) = 0 are imposed, and the first integral makes this row
        redundant: on a converged solution it sits at round-off (unit scale, A = 4 pi).
        It checks consistency; it is not an error estimate.
        """
        f = self._assemble_owned(self.F_form)[self.end_r]
        return float(bordering.sum_all(self.comm, [float(f[0]) if len(f) else 0.0])[0])

    def bending_energy(self):
        """H = c_kappa/2 int (kappa - c0)^2 dA, which does not depend on the scale."""
        return self.K * self._scalar(self.energy_form)

    def area_difference(self):
        """M = int kappa dA in the scene's units (8 pi R on a sphere; the leaflets' area
        difference over their distance)."""
        return self.R * self._scalar(self.M_form)

    def energy(self, M=None):
        """The model's energy: the bending energy, plus in ADE the penalty
        alpha pi c_kappa / (8 A) (M - M0)^2 (scene units; M: area_difference()).

        At an equilibrium the penalty is also mu^2 / (2 k) (the ADE row: mu = -k (M - M0),
        k = ade_stiffness()). Where k > 1 the row fixes M - M0 only to the residual's
        tolerance, which k^2 amplifies, while mu (the BC multiplier as k grows) is
        accurate: there the penalty is mu^2 / (2 k), which tends to 0 and the energy to
        the BC one as alpha grows."""
        E, s = self.bending_energy(), self.scene
        if s.model == "ADE":
            k = self.ade_stiffness()
            if k > 1:
                mu = float(self._real_consts[I_MU].value)
                return E + self.K * mu**2 / (2 * k)
            M = self.area_difference() if M is None else M
            E += s.alpha * math.pi * s.c_kappa / (8 * s.area) * \
                (M - 8 * math.pi * s.radius * s.reduced_area_difference) ** 2
        return E

    def moment_of_inertia(self):
        """I = rho int r^2 dA in the scene's units."""
        return self.K * self.R**4 * self._scalar(self.inertia_form)

    def area_volume(self):
        """The area and volume of the current shape, in the scene's units."""
        area, volume = self._scalars(self.g_forms[G_AREA:G_VOLUME + 1])
        return area * self.R**2, volume * self.R**3

    def profile(self):
        """The profile at the P_k nodes, gathered on every rank, sorted by arc length.

        Returns {s, r, z, psi, kappa}; z(s) = int_0^s sin psi, shifted so that the
        poles sit at -z(L)/2 and z(L)/2.
        """
        out = {}
        for i, key in ((PSI, "psi"), (KAPPA, "kappa"), (R, "r")):
            V, dofs = self.W.sub(i).collapse()
            n = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
            t = V.tabulate_dof_coordinates()[:n, 0]
            v = self.u.x.array[np.asarray(dofs)[:n]]
            t = np.concatenate(self.comm.allgather(t))
            v = np.concatenate(self.comm.allgather(v))
            order = np.argsort(t, kind="stable")
            out["t"], out[key] = t[order], v[order]
        out["s"] = out.pop("t") * self.reals["L"]
        out["r"] = out["r"] * self.R
        out["kappa"] = out["kappa"] / self.R
        out["z"] = self._height(out)
        return out

    def _height(self, prof):
        """z(s) = int_0^s sin psi ds at the nodes: exact for P_k psi up to quadrature.

        Gauss-Legendre on each node interval, psi interpolated by the local
        polynomial through the cell's nodes (k + 1 of them).
        """
        k = self.scene.degree
        s, psi = np.asarray(prof["s"], dtype=float), np.asarray(prof["psi"], dtype=float)
        gx, gw = np.polynomial.legendre.leggauss(2 * k + 4)
        # all cells at once: each cell's interpolating polynomial in the local coordinate
        # t in [0, 1] (a batched Vandermonde solve), integrated over its k node intervals
        idx = np.arange(self.scene.cells)[:, None] * k + np.arange(k + 1)
        a, h = s[idx[:, 0]], s[idx[:, -1]] - s[idx[:, 0]]
        t = (s[idx] - a[:, None]) / h[:, None]
        powers = np.arange(k + 1)
        coef = np.linalg.solve(t[:, :, None] ** powers, psi[idx][..., None])[..., 0]
        lo, hi = t[:, :-1], t[:, 1:]
        tq = lo[..., None] + (hi - lo)[..., None] * (gx + 1) / 2  # (cells, k, points)
        psi_q = (tq[..., None] ** powers) @ coef[:, None, :, None]
        seg = (hi - lo) * h[:, None] / 2 * (np.sin(psi_q[..., 0]) @ gw)  # (cells, k)
        z = np.concatenate([[0.0], np.cumsum(seg.ravel())])
        return z - z[-1] / 2

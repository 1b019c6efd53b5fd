"""Keller's bordering: the bordered Newton step at the cost of the field block's LU.

The Jacobian of fenics_membrane/core/solver.py is bordered by the reals theta (L, p0, p_ext,
w; solver.REALS, and mu in the BC and ADE models: NR = solver.nr, 4 or 5):

    M = [ A  B ]     A: the field block dF/du as dolfinx assembles it (the strong
        [ C  D ]        conditions made unit rows), n x n, banded (a 1D mesh)
                     B: the NR columns dF/dtheta, C: the NR rows dg/du, D: NR x NR.

M [x; y] = [f; g] is solved by factoring A alone (a pivoting sparse LU):

    A Z = B,  A v = f,  S = D - C Z,  S y = g - C v,  x = v - Z y,

then one step of iterative refinement with the residual of M (which removes the loss
of digits the block elimination can cause when A is ill conditioned). A is never
copied into a bordered matrix; S is NR x NR and held on every rank. If the field
LU fails or the refined step still has a residual far above round-off (A singular
or nearly so while M is not, e.g. at a fold), the step falls back to the LU of the
whole bordered matrix (ShapeSolver.J), so a bad step is never returned silently.

BorderedShell is the MatPython context of M (SNES's line search multiplies by it),
KellerPC the PCPython context that SNES's KSP (preonly) applies.
"""

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

# The refined step z = [x; y] is accepted when its normwise backward error
# ||M z - b|| / (||M|| ||z|| + ||b||) (infinity norms) is below BACKWARD_TOL: a pivoting LU
# gives round-off there (1e-17 .. 1e-16 measured, benchmarks/performance/cost.py), a singular field
# block garbage. The relative residual ||M z - b|| / ||b|| is no test: the field block's
# condition number is 1e9 at 16000 P2 cells, and random right-hand sides leave 1e-6.
BACKWARD_TOL = 1e-12


def sum_all(comm, a, op=MPI.SUM):
    """The elementwise sum (or op) over the ranks of a float array, by MPI_Allreduce on
    the buffer. mpi4py's lower-case allreduce pickles its argument: about 60 us a call on
    two ranks against a few for the buffer, and a Newton iteration makes a dozen of them
    (two ranks were slower than one at the default mesh)."""
    a = np.ascontiguousarray(a, dtype=float)
    if comm.size == 1:
        return a
    out = np.empty_like(a)
    comm.Allreduce(a, out, op=op)
    return out


def bcast_last(comm, a, n):
    """The n values a (a float array on the last rank, ignored elsewhere) on every rank,
    by MPI_Bcast on the buffer (see sum_all)."""
    if comm.size == 1:
        return np.array(a, dtype=float)
    buf = np.array(a, dtype=float) if comm.rank == comm.size - 1 else np.empty(n)
    comm.Bcast(buf, root=comm.size - 1)
    return buf


def field_packages():
    """The field block's LU, in the order tried: PETSc's own (RCM ordering, no
    pivoting: fastest on the banded block, and guarded by the backward-error check),
    then a pivoting one, KLU (SuiteSparse) or MUMPS.

    Measured on the field block at 16000 P2 cells (benchmarks/performance/cost.py, CPU seconds):
    PETSc LU (RCM) refactors in 8 ms and solves in 2.6 ms; KLU 39 ms and 4.4 ms; MUMPS
    with QAMD, its best ordering, 84 ms and 12.5 ms (AMD 107 ms, SCOTCH 149 ms, PORD
    120 ms); UMFPACK 84 ms and 3.5 ms; all with the same residual.
    """
    pivoting = [p for p, ext in (("klu", "suitesparse"), ("mumps", "mumps"))
                if PETSc.Sys.hasExternalPackage(ext)]
    return ["petsc"] + pivoting[:1]


def field_ksp(A, comm, prefix, lu_package):
    """A direct solver (LU by lu_package) for the field block A, with options prefix.

    One rank: the LU itself. Several ranks: PCREDUNDANT, every rank factors the whole
    field block sequentially: the 1D mesh's elimination tree is a chain, so a
    distributed LU has nothing to do in parallel, and MUMPS's parallel analysis of
    such a tree overflows the stack at 1e5 cells.
    """
    opts = PETSc.Options()
    pre = prefix
    ksp = PETSc.KSP().create(comm)
    ksp.setOptionsPrefix(pre)
    ksp.setOperators(A)
    ksp.setType("preonly")
    pc = ksp.getPC()
    inner = pre
    if comm.size > 1:
        pc.setType("redundant")
        inner = pre + "redundant_"
        for key, val in (("pc_type", "lu"), ("pc_factor_mat_solver_type", lu_package)):
            if not opts.hasName(inner + key):
                opts[inner + key] = val
    else:
        pc.setType("lu")
        pc.setFactorSolverType(lu_package)
    if lu_package == "petsc":
        # a band: RCM keeps it narrow (nested dissection measured 40% slower)
        if not opts.hasName(inner + "pc_factor_mat_ordering_type"):
            opts[inner + "pc_factor_mat_ordering_type"] = "rcm"
    if lu_package == "mumps":
        # ordering: ICNTL(7) = 6 (QAMD); the field block has no dense rows, so every
        # ordering gives a banded factor (benchmarks/performance/cost.py measures them)
        for key, val in (("mat_mumps_icntl_7", 6),):
            if not opts.hasName(inner + key):
                opts[inner + key] = val
    ksp.setFromOptions()
    return ksp


class Border:
    """The border of M on this rank: B (NR x n_owned, rows are columns of M), C (NR x
    n_owned), D (NR x NR, the same on every rank), and the layout (the reals on the
    last rank, after its owned field entries)."""

    def __init__(self, comm, n_owned, nr, is_last):
        self.comm, self.n, self.nr, self.is_last = comm, n_owned, nr, is_last
        self.B = np.zeros((nr, n_owned))
        self.C = np.zeros((nr, n_owned))
        self.D = np.zeros((nr, nr))

    def own_reals(self, X):
        """The reals of a bordered vector on the last rank, zeros elsewhere."""
        return X.getArray(readonly=True)[self.n:] if self.is_last else np.zeros(self.nr)

    def with_reals(self, X, local):
        """(the reals of X, the sum over the ranks of local): one allreduce for both, the
        reals summed from the last rank's values and zeros (exact). On two ranks at the
        default mesh the collectives, not the arithmetic, set a Newton step's cost."""
        tot = sum_all(self.comm, np.concatenate([self.own_reals(X), local]))
        return tot[: self.nr], tot[self.nr:]


class BorderedShell:
    """MatPython context of M = [A B; C D] (mult and multTranspose)."""

    def __init__(self, A, border):
        self.A, self.bd = A, border
        self.xf, self.yf = A.createVecRight(), A.createVecLeft()

    def mult(self, mat, X, Y):
        bd = self.bd
        x = X.getArray(readonly=True)
        xr, cx = bd.with_reals(X, bd.C @ x[: bd.n])
        self.xf.getArray()[:] = x[: bd.n]
        self.A.mult(self.xf, self.yf)
        y = Y.getArray()
        y[: bd.n] = self.yf.getArray(readonly=True) + xr @ bd.B
        if bd.is_last:
            y[bd.n:] = cx + bd.D @ xr

    def multTranspose(self, mat, X, Y):
        bd = self.bd
        x = X.getArray(readonly=True)
        xr, bx = bd.with_reals(X, bd.B @ x[: bd.n])
        self.xf.getArray()[:] = x[: bd.n]
        self.A.multTranspose(self.xf, self.yf)
        y = Y.getArray()
        y[: bd.n] = self.yf.getArray(readonly=True) + xr @ bd.C
        if bd.is_last:
            y[bd.n:] = bx + bd.D.T @ xr


class KellerPC:
    """PCPython context: the exact inverse of M by Keller's bordering (see the module).

    factor() is called once per Jacobian (ShapeSolver marks it stale). make_ksp(level)
    returns the field block's direct solver of that level (0: fast, 1: pivoting); a
    step that fails the check on one level is redone on the next, and after the last
    by fallback, a callable (F, X) -> None solving with the LU of the whole bordered
    matrix. A solver that needed a level keeps it.
    """

    def __init__(self, A, border, make_ksp, levels, mult, fallback):
        self.A, self.bd, self.mult, self.fallback = A, border, mult, fallback
        self.make_ksp, self.levels, self.level = make_ksp, levels, 0
        self.ksp = make_ksp(0)
        self.stale = True
        self.fallbacks = 0
        self.backward_error = None
        self.rhs, self.sol = A.createVecLeft(), A.createVecRight()

    def factor(self):
        bd = self.bd
        self.ok = True
        try:
            self.ksp.setOperators(self.A)
            self.ksp.setUp()
        except PETSc.Error:
            self.ok = False
        self.Z = np.zeros((bd.nr, bd.n))
        # per column max |B_j| (zero: not a column to solve for, w at a given w) and the
        # largest row sum of |B| (for ||M||), in one reduction
        big = sum_all(bd.comm, np.concatenate([np.abs(bd.B).max(axis=1, initial=0.0),
                                               [np.abs(bd.B).sum(axis=0).max(initial=0.0)]]),
                      MPI.MAX)
        for j in range(bd.nr):
            if big[j] != 0:  # (NaN too: solved, and the step's check fails)
                self.Z[j] = self._solve_a(bd.B[j])
        self.stale = False
        # one reduction for the failure flags, C Z and the real rows' norms, one for the
        # border columns' norm (the collectives dominate on two ranks at small sizes)
        nr = bd.nr
        with np.errstate(invalid="ignore", over="ignore"):  # Z is garbage if a solve failed
            CZ = (bd.C @ self.Z.T).ravel()
        tot = sum_all(bd.comm, np.concatenate([[0.0 if self.ok else 1.0], CZ,
                                               np.abs(bd.C).sum(axis=1)]))
        if tot[0] > 0:
            self.ok = False
            return
        S = bd.D - tot[1:1 + nr * nr].reshape(nr, nr)
        # ||M|| (infinity norm, bounded above by the blocks' norms) for the backward error
        real_rows = tot[1 + nr * nr:] + np.abs(bd.D).sum(axis=1)
        field = self.A.norm(PETSc.NormType.INFINITY) + big[bd.nr]
        self.norm = max(field, real_rows.max())
        self.ok = bool(np.all(np.isfinite(S)) and np.linalg.cond(S) < 1e15)
        self.S = S

    def _solve_a(self, f):
        self.rhs.getArray()[:] = f
        if self.ok:
            try:
                self.ksp.solve(self.rhs, self.sol)
            except PETSc.Error:
                self.ok = False
            self.ok = self.ok and self.ksp.getConvergedReason() >= 0
        return self.sol.getArray(readonly=True).copy()

    def _block_solve(self, F):
        """x, y from M [x; y] = F (a bordered vector: F = [f; g]) by block elimination;
        the reals g come with C v in one allreduce."""
        bd = self.bd
        v = self._solve_a(F.getArray(readonly=True)[: bd.n])
        g, cv = bd.with_reals(F, bd.C @ v)
        y = np.linalg.solve(self.S, g - cv)
        return v - y @ self.Z, y

    def apply(self, pc, F, X):
        while True:
            if self.stale:
                self.factor()
            if self.ok and self._apply(F, X):
                return
            if self.level + 1 >= self.levels:
                break
            self.level += 1  # the next, pivoting LU of the field block
            self.ksp = self.make_ksp(self.level)
            self.stale = True
        self.fallbacks += 1
        self.fallback(F, X)

    def _apply(self, F, X):
        """The bordered solve with one refinement; True if its backward error passes."""
        bd = self.bd
        x, y = self._block_solve(F)
        self._put(X, x, y)
        # one step of iterative refinement with the residual of M (block elimination is
        # not backward stable by itself: 3e-10 measured at 16000 P2 cells, 7e-17 after)
        R = F.duplicate()
        self.mult(None, X, R)
        R.aypx(-1.0, F)
        x2, y2 = self._block_solve(R)
        self._put(X, x + x2, y + y2)
        self.mult(None, X, R)
        R.aypx(-1.0, F)
        rzb = np.array([np.abs(V.getArray(readonly=True)).max(initial=0.0) for V in (R, X, F)])
        bd.comm.Allreduce(MPI.IN_PLACE, rzb, op=MPI.MAX)
        r, z, b = rzb
        self.backward_error = r / (self.norm * z + b)
        return self.ok and self.backward_error <= BACKWARD_TOL

    def _put(self, X, x, y):
        a = X.getArray()
        a[: self.bd.n] = x
        if self.bd.is_last:
            a[self.bd.n:] = y

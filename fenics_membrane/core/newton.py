"""Newton's method for the shape problem: PETSc SNES (newtonls, its line search) with
the solver's bordered linear solve, the tolerances scaled to the residual's terms and a
convergence test that stops at the round-off floor only after a small step.

Every default here is set before setFromOptions: anything in the PETSc options database
(the command line, PETSc.Options() in Python) wins.
"""

import math

import numpy as np
from petsc4py import PETSc

from . import bordering

# Defaults, set on each solver's objects before setFromOptions: anything in the PETSc
# options database (command line, PETSc.Options() in Python) wins.
RTOL, STOL, MAX_IT = 1e-12, 1e-16, 50


# Absolute tolerance of the residual, relative to the size of its terms: the tension
# and centrifugal terms scale with |p0| and w^2 (at the unit scale), and at w = 128
# (p0 = -16775) round-off alone leaves residuals of 1e-11. -snes_atol, when given,
# is used as it is.
ATOL = 1e-11
# The round-off floor of the residual norm: entries of the fourth-order term are of size
# 1/h, so the norm of their round-off grows as n^1.5 with the number of unknowns n (at
# 16000 P2 cells, 1e-10: Newton's line search then fails above the floor).
ROUNDOFF = 2e-16
# A residual below the floor (or below rtol times the first) ends Newton only after a step
# smaller than STEP_RTOL relative to the unknowns: the error after a Newton step is of the
# order of the step squared (at 1e5 P2 cells the floor alone stopped one iteration early,
# p0 3.8e-10 off).
STEP_RTOL = 1e-7


def lu_package(comm):
    """The direct solver of the whole bordered matrix (-membrane_bordering full, and
    the fallback of Keller's bordering): MUMPS (with partial pivoting) where present,
    else SuperLU_dist.

    Measured on the bordered matrix (P2, one rank): at 16000 cells MUMPS takes 1.8 s per
    factorisation with its default ordering and 0.7 s with AMD; PETSc's own LU 0.14 s,
    but it does not pivot and met a zero pivot at 64000 cells. At 1e5 cells QAMD
    (ICNTL(7) = 6, our default) takes 2.0 s per Newton iteration against AMD's 20.8.
    The default path, Keller's bordering (fenics_membrane/core/bordering.py), factors
    only the field block.
    """
    for pkg in ("mumps", "superlu_dist"):
        if PETSc.Sys.hasExternalPackage(pkg):
            return pkg
    return "petsc"


def reason_name(reason):
    for name, value in vars(PETSc.SNES.ConvergedReason).items():
        if value == reason and not name.startswith("_"):
            return name
    return str(reason)


def build_snes(self):
    """The SNES of a ShapeSolver (self): newtonls with the convergence test below, and
    its linear solve: Keller's bordering on the field block's LU (a PCPYTHON), or the LU of
    the whole bordered matrix (-membrane_bordering full)."""
    opts = PETSc.Options()
    self._scaled_atol = not opts.hasName(self.prefix + "snes_atol")
    # -membrane_bordering keller (default): Keller's bordering on the field block's LU;
    # full: the LU of the whole bordered matrix (the former default, for comparison).
    self.bordering = opts.getString(self.prefix + "membrane_bordering", "keller")
    if self.bordering not in ("keller", "full"):
        raise ValueError(f"-membrane_bordering {self.bordering}: use keller or full")
    snes = self.snes = PETSc.SNES().create(self.comm)
    snes.setOptionsPrefix(self.prefix)
    snes.setType("newtonls")
    # newtonls: its default line search is bt (backtracking)
    snes.setTolerances(rtol=RTOL, atol=ATOL, stol=STOL, max_it=MAX_IT)
    snes.setConvergenceTest(lambda snes, it, norms: converged(self, snes, it, norms))
    self._floor = 0.0
    ksp = snes.getKSP()
    ksp.setType("preonly")
    pc = ksp.getPC()
    pkg = lu_package(self.comm)
    self._full_ksp, self._full_stale = None, True
    if self.bordering == "keller":
        shell = bordering.BorderedShell(self.A00, self._border)
        self._M = PETSc.Mat().createPython(
            ((self.n_local, self.n_global), (self.n_local, self.n_global)), shell, comm=self.comm)
        self._M.setUp()
        packages = bordering.field_packages()
        self._keller = bordering.KellerPC(
            self.A00, self._border,
            lambda level: bordering.field_ksp(
                self.A00, self.comm, self.prefix + ("field_", "field_pivoting_")[level],
                packages[level]),
            len(packages), shell.mult, self._full_solve)
        pc.setType("python")
        pc.setPythonContext(self._keller)
        snes.setJacobian(self._jacobian, self._M)
    else:
        pc.setType("lu")
        pc.setFactorSolverType(pkg)
        if pkg == "petsc":
            # no pivoting in PETSc's LU: reorder away the zero diagonal of the reals' block
            pc.setFactorOrdering("nd", nzdiag=1e-12)
        elif pkg == "mumps":
            mumps_defaults(self.prefix)
        snes.setJacobian(self._jacobian, self.J)
    snes.setFunction(self._residual, self.Fvec)
    snes.setFromOptions()
    if self.bordering == "full":
        # The two blocks, named for -pc_type fieldsplit (ignored by other
        # preconditioners): "u", the fields, and "reals", the reals on the last rank.
        mine = np.arange(self.first, self.first + self.n_owned, dtype=PETSc.IntType)
        reals = self.real_rows if self.is_last else np.zeros(0, PETSc.IntType)
        pc.setFieldSplitIS(("u", PETSc.IS().createGeneral(mine, comm=self.comm)),
                           ("reals", PETSc.IS().createGeneral(reals, comm=self.comm)))


def mumps_defaults(prefix):
    """MUMPS on the whole bordered matrix: QAMD ordering (ICNTL(7) = 6; AMD degrades
    to N^2 on the dense border rows), and more workspace: with pivoting on
    the dense rows MUMPS underestimates it (at 64000 cells on two ranks the
    factorisation failed with the default 20%)."""
    opts = PETSc.Options()
    for key, val in (("mat_mumps_icntl_7", 6), ("mat_mumps_icntl_14", 100)):
        if not opts.hasName(prefix + key):
            opts[prefix + key] = val


def converged(self, snes, it, norms):
    """The convergence test of a ShapeSolver's (self) SNES: SNES's default test, except
    that a residual at the round-off floor (or rtol) only ends Newton once the last step
    was small (STEP_RTOL relative): on a large mesh the floor is reached while the
    unknowns are still 1e-10 off."""
    xnorm, snorm, fnorm = norms
    rtol, atol, stol, _ = snes.getTolerances()
    C = PETSc.SNES.ConvergedReason
    if it == 0:
        self._f0 = fnorm
    if not math.isfinite(fnorm):
        return C.DIVERGED_FNORM_NAN
    if fnorm < atol:
        return C.CONVERGED_FNORM_ABS
    if it == 0:
        return C.ITERATING
    small_step = snorm <= STEP_RTOL * xnorm
    if fnorm <= rtol * self._f0 and small_step:
        return C.CONVERGED_FNORM_RELATIVE
    if fnorm < self._floor and small_step:
        return C.CONVERGED_FNORM_ABS
    if snorm < stol * xnorm:
        return C.CONVERGED_SNORM_RELATIVE
    return C.ITERATING

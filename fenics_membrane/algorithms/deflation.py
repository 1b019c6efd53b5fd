"""Deflation (Farrell, Birkisson and Funke 2015): distinct solutions from the same guesses.

Once solutions x_1, ..., x_m are known, Newton's method is applied to the deflated
residual G(x) = M(x) F(x), M(x) = prod_i (||x - x_i||^-p + shift), which keeps F's
other roots and pushes Newton away from the known ones. The Newton step of G is the
step d of F scaled (Sherman-Morrison on the rank-one term F grad(M)^T):

    d_G = d / (1 - grad(M) . d / M),   grad(M)/M = sum_i -p (x - x_i) / (||x - x_i||^(p+2) m_i)

so the bordered Jacobian and its LU are the problem's own. Distances are measured in the
problem's inner product (fenics_membrane/core/problem.py), the one continuation uses.
"""

import math
import time

import numpy as np
from petsc4py import PETSc

from ..io.results import result_of
from ..core import compat


class Deflation:
    """Newton with deflation on a problem (fenics_membrane/core/problem.py): its residual,
    Jacobian solve, tolerances and inner product, nothing of its layout.

    SNES's line search measures the undeflated residual, which deflation must be free to
    increase on its way from a known root; so the backtracking here is on the deflated
    merit ||G|| = M ||F||, and each step is the problem's own bordered solve scaled by the
    Sherman-Morrison factor (see the module). plain_snes: the plain (undeflated) solve
    from a start is first the problem's own Newton (SNES), then the damped Newton here
    where that fails (solve); False: only the latter.
    """

    def __init__(self, problem, power=2.0, shift=1.0, plain_snes=True):
        self.problem, self.power, self.shift = problem, power, shift
        self.plain_snes = plain_snes
        self.known = []
        self._e = None  # _offsets' work vector

    def factor(self, X, d):
        """1 / (1 - grad(M) . d / M) at X for the step d (1 when nothing is known)."""
        if not self.known:
            return 1.0
        s = 0.0
        for e in self._offsets(X):
            n = self.problem.norm(e)
            if n == 0.0:  # X is a known root: M is infinite there, and no step leaves it
                return 0.0
            m = n ** -self.power + self.shift
            s += -self.power * self.problem.inner(e, d) / (n ** (self.power + 2) * m)
        return 1.0 / (1.0 - s)

    def merit(self, X, F):
        """||G(X)|| = M(X) ||F(X)||."""
        M = 1.0
        for e in self._offsets(X):
            n = self.problem.norm(e)
            if n == 0.0:  # a known root: the deflated residual is infinite there
                return math.inf
            M *= n ** -self.power + self.shift
        return M * F.norm()

    def solve(self, max_it=60, deflate=True):
        """Deflated Newton from the problem's current state. Returns (converged, its, seconds):
        converged to a root not known. deflate=False: plain Newton, the problem's own
        (problem.newton, at most max_it iterations) and where it fails the same damping
        here on ||F||, whose root may then be a known one (and is not counted)."""
        pb = self.problem
        X = pb.state()
        F, d = X.duplicate(), X.duplicate()
        t0 = time.perf_counter()
        if self.is_known(X):  # the Newton step from a known root is zero: nothing new
            return False, 0, 0.0
        known = self.known
        snes_its = 0
        if not deflate and self.plain_snes:
            # the problem's own Newton first (SNES with its line search, as `solve` runs
            # it), then, where that fails, the damped Newton here: their basins differ
            # (at w = 64, Vhat = 0.6 only SNES reaches the oblate from the oblate spheroid;
            # at w = 4, Vhat = 0.48 only this one the chain of p0 = 4.72)
            ok, _, snes_its, _ = pb.newton(max_it)
            if ok:
                return not self.is_known(pb.state()), snes_its, time.perf_counter() - t0
            pb.set_state(X)
        if not deflate:
            self.known = []
        compat.collect_garbage(X.getComm())  # (the copies of earlier solves; SNES's does too)
        try:
            ok, its = self._newton(pb, X, F, d, max_it)
        finally:
            self.known = known
        # deflation keeps Newton off the known roots; should it land on one anyway, that
        # is no new solution
        return ok and not self.is_known(pb.state()), snes_its + its, time.perf_counter() - t0

    def _newton(self, pb, X, F, d, max_it):
        """Damped Newton on the merit ||G||; leaves the last iterate in the problem.
        Returns (converged, iterations)."""
        pb.residual(X, F)
        for it in range(1, max_it + 1):
            pb.jacobian(X)
            try:
                pb.solve_linear(F, d)
            except PETSc.Error:
                break
            d.scale(-1.0)
            tau = self.factor(X, d)
            merit, lam = self.merit(X, F), 1.0
            while lam > 1e-4:
                Xn = X.copy()
                Xn.axpy(lam * tau, d)
                pb.residual(Xn, F)
                if self.merit(Xn, F) < (1 - 1e-4 * lam) * merit or F.norm() < pb.residual_tolerances()[0]:
                    break
                lam /= 2
            X = Xn
            if F.norm() < pb.residual_tolerances()[0]:
                pb.set_state(X)
                return True, it
        pb.set_state(X)
        return False, max_it

    def _offsets(self, X):
        """X - Y for each known solution Y, in turn in one work vector."""
        if self.known and (self._e is None or self._e.getSizes() != X.getSizes()):
            self._e = X.duplicate()
        for Y in self.known:
            self._e.waxpy(-1.0, Y, X)
            yield self._e

    def is_known(self, X, rtol=1e-6):
        """X coincides with a deflated solution (to rtol of its norm, the problem's)."""
        return any(self.problem.norm(e) <= rtol * max(1.0, self.problem.norm(Y))
                   for e, Y in zip(self._offsets(X), self.known))

    def add(self, X):
        self.known.append(X.copy())


def valid(res, scene):
    """A deflated solution counts: its own checks passed (converged) and it has the scene's
    area and reduced volume (or pressure)."""
    volume_ok = (abs(res.reduced_volume - scene.reduced_volume) < 1e-8 if scene.p_ext is None
                 else abs(res.p_ext - scene.p_ext) <= 1e-8 * max(1.0, abs(scene.p_ext)))
    return bool(res.converged and abs(res.area / scene.area - 1) < 1e-8 and volume_ok)


def same_solution(a, b, rtol=1e-6):
    """Two Results of one scene are the same solution: reals and profile agree to rtol."""
    scale = max(1.0, abs(a.p0), abs(b.p0), abs(a.p_ext), abs(b.p_ext))
    if any(abs(getattr(a, k) - getattr(b, k)) > rtol * scale for k in ("p0", "p_ext", "w")):
        return False
    if abs(a.length - b.length) > rtol * max(a.length, b.length):
        return False
    pa, pb = a.profile, b.profile
    return all(len(pa[k]) == len(pb[k]) and
               np.allclose(pa[k], pb[k], rtol=0, atol=rtol * max(1.0, a.length))
               for k in ("r", "z", "psi"))


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in discover: .found holds the solutions found so far."""

    def __init__(self, found):
        super().__init__()
        self.found = found


def search(solver, engine, starts, per_start, limit, accept, tag="the start", plain=False,
           max_it=60, plain_max_it=30):
    """Newton from each start in turn (label, guess dict or state vector): first plain
    (undeflated; only with plain, discover's default), then, unless it failed, deflated up
    to per_start times, deflating all found so far (spurious ones too); accept(res, X,
    label) gets each valid new solution and returns whether it counts. Stops after `limit`
    counted solutions; returns how many were counted. max_it: the iterations of each
    Newton solve; the plain one at most plain_max_it (most generic starts lead nowhere, and
    a failed solve costs its iterations with their backtracking).

    The plain solve first: with many solutions deflated, M(x) distorts the residual far
    from them too, and deflated Newton from a start then fails where plain Newton
    converges to a solution not yet known (measured at w = 4, Vhat = 0.48: benchmarks/
    completeness.py)."""
    counted = 0
    scene = solver.scene
    for label, g in starts:
        for attempt in range(per_start + bool(plain)):
            if counted >= limit:
                return counted
            solver.set_parameters(scene)
            if isinstance(g, dict):
                solver.set_guess(g)
            else:
                solver.set_state(g)
            first = plain and attempt == 0
            ok, its, seconds = engine.solve(min(plain_max_it, max_it) if first else max_it,
                                            deflate=not first)
            X = solver.state()
            if not ok and not (first and its and engine.is_known(X)):
                break  # no new root, and plain Newton found no known one to deflate from
            if not ok:
                continue
            res = result_of(solver, True, "CONVERGED_DEFLATED_NEWTON", its, seconds,
                                [f"found from {tag} '{label}' " + ("by plain Newton" if first else
                                 f"with {len(engine.known)} deflated")])
            engine.add(X)  # deflate spurious solutions too, then skip them
            if valid(res, scene) and accept(res, X, label):
                counted += 1
    return counted


# The displacement along an eigenmode for the starts of the next round (times R; the mode
# has max |u| = 1), both signs; and how many of the lowest m = 0 modes are tried.

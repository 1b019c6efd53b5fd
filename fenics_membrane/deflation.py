"""Deflation (Farrell, Birkisson and Funke 2015): distinct solutions from the same guesses.

Once solutions x_1, ..., x_m are known, Newton's method is applied to the deflated
residual G(x) = M(x) F(x), M(x) = prod_i (||x - x_i||^-p + shift), which keeps F's
other roots and pushes Newton away from the known ones. The Newton step of G is the
step d of F scaled (Sherman-Morrison on the rank-one term F grad(M)^T):

    d_G = d / (1 - grad(M) . d / M),   grad(M)/M = sum_i -p (x - x_i) / (||x - x_i||^(p+2) m_i)

so the bordered Jacobian and its LU are the problem's own. Distances are measured in the
problem's inner product (fenics_membrane/problem.py), the one continuation uses.
"""

import math
import time

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from . import api, compat, guesses, limit
from .scene import DISCOVER_PASSES, Scene, discover_passes
from .solver import ShapeSolver


# The plain (undeflated) solve from a start is first the problem's own Newton (SNES),
# then this module's damped Newton where that fails (Deflation.solve); False: only the latter
PLAIN_SNES = True


class Deflation:
    """Newton with deflation on a problem (fenics_membrane/problem.py): its residual,
    Jacobian solve, tolerances and inner product, nothing of its layout.

    SNES's line search measures the undeflated residual, which deflation must be free to
    increase on its way from a known root; so the backtracking here is on the deflated
    merit ||G|| = M ||F||, and each step is the problem's own bordered solve scaled by the
    Sherman-Morrison factor (see the module).
    """

    def __init__(self, problem, power=2.0, shift=1.0):
        self.problem, self.power, self.shift = problem, power, shift
        self.known = []
        self._e = None  # _offsets' work vector

    def factor(self, X, d):
        """1 / (1 - grad(M) . d / M) at X for the step d (1 when nothing is known)."""
        if not self.known:
            return 1.0
        s = 0.0
        for e in self._offsets(X):
            n = self.problem.norm(e)
            m = n ** -self.power + self.shift
            s += -self.power * self.problem.inner(e, d) / (n ** (self.power + 2) * m)
        return 1.0 / (1.0 - s)

    def merit(self, X, F):
        """||G(X)|| = M(X) ||F(X)||."""
        M = 1.0
        for e in self._offsets(X):
            M *= self.problem.norm(e) ** -self.power + self.shift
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
        if not deflate and PLAIN_SNES:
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


# The generic starts of default_guesses: bead chains of 2 .. 6 bulbs at these stretches,
# waves of the tangent angle k = 1 .. 4 of both signs, and the starting tensions p0 R^2 /
# c_kappa (None: the solver's own, 6) each is tried with.
CHAIN_BULBS = (2, 3, 4, 5, 6)
CHAIN_STRETCH = (0.0, 0.3, 0.6)
WAVES = (1, 2, 3, 4)
TENSIONS = (None, 15.0, 30.0)
# sand watches: prolates with a wave k = 2 of psi of these amplitudes (the waist), alone
# or with one more wave, at these tensions
SAND_WATCH = (-0.6, -0.8, -1.0, -1.2)
SAND_WATCH_EXTRA = ({}, {3: 0.25}, {3: -0.25}, {4: 0.3}, {4: -0.3})
SAND_WATCH_TENSIONS = (None, 15.0, 30.0, 45.0)
# and rippled prolates (guesses.random_ripples), each with the tension of its wave
# number: (draws, modes 2 .. K, amplitudes up to, seed) for each set
RIPPLES = ((100, 8, 0.4, 0), (100, 10, 0.5, 1))


def default_guesses(scene, generic=False):
    """Named starts, each a (name, guess) pair: spheroids, the sphere plus S2 of both
    signs, up-down asymmetric ones (S3, S2 + S3), S4; and with generic (discover's
    default) the families of guesses.py at the scene's area and reduced volume: bead
    chains of n bulbs and waves of the tangent angle, each with several starting
    tensions, and the seeded rippled prolates (RIPPLES)."""
    A = scene.area
    out = [("oblate spheroid", guesses.make("oblate", scene)),
           ("prolate spheroid", guesses.make("prolate", scene))]
    for a in (-0.3, -0.1, 0.1, 0.3, 0.6):
        out.append((f"sphere + {a:g} S2", guesses.sphere_harmonics({2: a}, A)))
    for a2, a3 in ((0.0, 0.2), (0.3, 0.2), (-0.2, 0.2), (0.5, 0.3)):
        out.append((f"sphere + {a2:g} S2 + {a3:g} S3", guesses.sphere_harmonics({2: a2, 3: a3}, A)))
    for a2, a4 in ((0.0, -0.3), (0.0, 0.3), (0.4, -0.3), (-0.3, 0.3)):
        out.append((f"sphere + {a2:g} S2 + {a4:g} S4", guesses.sphere_harmonics({2: a2, 4: a4}, A)))
    if not generic or scene.reduced_volume >= 1:
        return out
    family = []
    for n in CHAIN_BULBS:
        for b in CHAIN_STRETCH:
            family.append((f"chain of {n} bulbs, stretch {b:g}",
                           guesses.bead_chain(n, scene.reduced_volume, A, b)))
    for k in WAVES:
        for sign in (1, -1):
            family.append((f"{sign * k:+d} waves of psi", guesses.wave(k, sign, scene.reduced_volume, A)))
    R2 = scene.area / (4 * math.pi)
    for name, g in family:
        if g is None:
            continue
        for p0 in TENSIONS:
            if p0 is None:
                out.append((name, g))
            else:
                out.append((f"{name}, p0 = {p0:g}",
                            guesses.with_multipliers(g, p0 * scene.c_kappa / R2, scene.w,
                                                     scene.rho)))
    for a in SAND_WATCH:
        for extra in SAND_WATCH_EXTRA:
            rip = {2: a}
            rip.update(extra)
            g = guesses.at_reduced_volume(lambda x, rip=rip: guesses.ripple_psi(1.5 * x, rip),
                                          scene.reduced_volume, A)
            if g is None:
                continue
            name = "sand watch " + " + ".join(f"{v:g} w{k}" for k, v in rip.items())
            for p0 in SAND_WATCH_TENSIONS:
                out.append((name, g) if p0 is None else
                           (f"{name}, p0 = {p0:g}",
                            guesses.with_multipliers(g, p0 * scene.c_kappa / R2, scene.w,
                                                     scene.rho)))
    for count, modes, amplitude, seed in RIPPLES:
        for i, (_, g) in enumerate(guesses.random_ripples(
                count, scene.reduced_volume, A, modes, amplitude, scene.c_kappa, scene.w,
                scene.rho, seed)):
            out.append((f"rippled prolate {i} (modes to {modes}, seed {seed})", g))
    return out


def discover(scene: Scene, starts=None, max_solutions=40, per_start=4, comm=MPI.COMM_WORLD,
             progress=None, passes=None):
    """Distinct converged solutions at one scene, by deflated Newton from each start.

    From each start Newton is run again after every new solution (deflating all found
    so far) until it fails or per_start solutions came from it; then the passes named in
    `passes` (names, or one comma-separated string as discover --passes takes; None: all
    of DISCOVER_PASSES, in that order; () or "none": the starts only): the
    eigenmode rounds, the rest pass (rest_starts, w > 0), the rotation pass
    (rotation_starts, w > 0), the limit pass (limit.starts: the scene's limit shapes,
    closed components touching at the axis, their necks opened) and the fold pass
    (fold_starts). The rotation pass costs the most (at w = 4, Vhat = 0.85, P2/64, 25 of
    54 s) and finds what no start at the scene reaches (at Vhat = 0.48 two bead chains:
    README); the limit pass is the only one to reach the scan's near-pinched p0 = 31.704
    there (README, "Completeness").
    Returns the Results,
    each with a note naming its start (embedded or not: see self_intersecting and
    crosses_axis). Ctrl-C raises Interrupted, holding the solutions found so far.
    """
    found = []
    passes = discover_passes(passes)
    try:
        if comm.size == 1:
            return _discover(scene, starts, max_solutions, per_start, comm, progress, found,
                             passes, rotation_from=starts)
        return _spread(scene, starts, max_solutions, per_start, comm, progress, found, passes)
    except KeyboardInterrupt:
        raise Interrupted(found) from None


def _spread(scene, starts, max_solutions, per_start, comm, progress, found, passes):
    """On several ranks, as sweep does: each rank runs deflation from its share of the
    starts on its own communicator (on this small 1D problem a solve on one rank is
    faster than on two: discover at Vhat = 0.85, w = 4 took 64 s on 2 ranks against 9 s
    serial), then the solutions are gathered in the order of the starts and those
    found on two ranks are kept once (same_solution)."""
    given = starts
    starts = list(starts or default_guesses(scene, generic=True))
    mine = [starts[i] for i in range(comm.rank, len(starts), comm.size)]
    # the rotation pass: this rank's share of the starts given, or of the generic ones at
    # the faster rotation (as serially)
    _discover(scene, mine, max_solutions, per_start, MPI.COMM_SELF,
              progress if comm.rank == 0 else None, found, passes,
              share=(comm.rank, comm.size), rotation_from=given)
    index = {}
    for i, (name, _) in enumerate(starts):
        index.setdefault(name, i)

    def start_of(res):  # a pass's solution (no start named) after every start's, as serially
        return next((index[n] for n in index if f"the start '{n}'" in " ".join(res.notes)),
                    len(starts))

    mine = [(start_of(r), k, r.as_dict()) for k, r in enumerate(found)]
    gathered = sorted((t for part in comm.allgather(mine) for t in part),
                      key=lambda t: (t[0], t[1]))
    out = []
    for _, _, d in gathered:
        res = api.Result.from_dict(d)
        if not any(same_solution(res, other) for other in out):
            out.append(res)
    found[:] = out[:max_solutions]
    return found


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


# Newton iterations of the plain solve from each start (most of the generic starts lead
# nowhere, and a failed solve costs its iterations with their backtracking)
PLAIN_MAX_IT = 30


def search(solver, engine, starts, per_start, limit, accept, tag="the start", plain=False,
           max_it=60):
    """Newton from each start in turn (label, guess dict or state vector): first plain
    (undeflated; only with plain, discover's default), then, unless it failed, deflated up to per_start
    times, deflating all
    found so far (spurious ones too); accept(res, X, label) gets each valid new solution
    and returns whether it counts. Stops after `limit` counted solutions; returns how
    many were counted. max_it: the iterations of each Newton solve (the plain one: at most
    PLAIN_MAX_IT).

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
            ok, its, seconds = engine.solve(min(PLAIN_MAX_IT, max_it) if first else max_it,
                                            deflate=not first)
            X = solver.state()
            if not ok and not (first and its and engine.is_known(X)):
                break  # no new root, and plain Newton found no known one to deflate from
            if not ok:
                continue
            res = api.result_of(solver, True, "CONVERGED_DEFLATED_NEWTON", its, seconds,
                                [f"found from {tag} '{label}' " + ("by plain Newton" if first else
                                 f"with {len(engine.known)} deflated")])
            engine.add(X)  # deflate spurious solutions too, then skip them
            if valid(res, scene) and accept(res, X, label):
                counted += 1
    return counted


# The displacement along an eigenmode for the starts of the next round (times R; the mode
# has max |u| = 1), both signs; and how many of the lowest m = 0 modes are tried.
EIGENMODE_EPS = (0.1, -0.1)
EIGENMODES = 1


def eigenmode_starts(solver, results, eps=EIGENMODE_EPS, modes=EIGENMODES):
    """(label, guess) pairs: each result displaced along each of its `modes` lowest m = 0
    eigenmodes at fixed w where that mode is unstable (a negative eigenvalue): the
    directions in which the energy falls, where another solution of the same scene may
    lie."""
    from . import bifurcation
    from .stability import MIN_NODES, Stability, release
    scene = solver.scene
    if scene.cells * scene.degree < MIN_NODES or scene.c_kappa == 0:
        return []
    st, out = None, []
    for res in results:
        if not res.converged:
            continue
        solver.set_parameters(scene)
        solver.set_guess(res.guess())
        if not solver.newton()[0]:
            continue
        if st is None:
            st = Stability(solver)
        else:
            st.update()
        for nth in range(modes):
            try:
                mode = st.lowest_mode(0, "w", nth=nth)
            except Exception:  # a failed factorisation or eigensolve: no start from it
                break
            release(solver.comm)
            if mode["eigenvalue"] >= 0:
                break
            for e in eps:
                out.append((f"{res.klass} p0={res.p0:.6g} + {e:g} R x its unstable m=0 mode"
                            + (f" {nth + 1}" if nth else ""),
                            bifurcation.perturbed_guess(res, mode["s"], mode["u"],
                                                        e * scene.radius)))
    return out


# discover repeats its search from the eigenmodes of what it found at most this often
ROUNDS = 3
# The fold pass: each embedded solution followed by pseudo-arclength in Vhat within this
# window about the scene's (0: no fold pass), in FOLD_STEPS steps to its edge at first.
FOLD_WINDOW = 0.05
FOLD_STEPS = 8
FOLD_MAX_POINTS = 60
# the passes follow the self-intersecting solutions too (not only the embedded ones)
PASS_SELF_INTERSECTING = False


def followed(res):
    """Whether the fold and rotation passes follow res: converged and embedded, or (with
    PASS_SELF_INTERSECTING) converged and only self-intersecting: through a neck pinch a
    branch of self-intersecting shapes runs on into embedded ones (at w = 9, Vhat = 0.48
    the branch of the scan's p0 = 31.704 does so at Vhat = 0.382: benchmarks/
    missed_branch.py, trace)."""
    if not res.converged or res.crosses_axis:
        return False
    return PASS_SELF_INTERSECTING or not res.self_intersecting


def fold_starts(scene, results, window=None, comm=MPI.COMM_SELF):
    """(label, guess) pairs: each embedded result continued in Vhat (continuation.arclength,
    from the scene's Vhat toward Vhat + window and toward Vhat - window, within that
    window); where its branch turns at a fold and crosses the scene's Vhat again, the
    point of the branch nearest the crossing. Newton at the scene from it finds the fold's
    other half there: a solution of the scene joined to a known one through a fold (at
    w = 0, Vhat = 0.6 the three sand watches of p0 = 12.38, 13.79 and 16.41 are so joined,
    by the folds at Vhat = 0.589 and 0.620). window: None for FOLD_WINDOW."""
    window = FOLD_WINDOW if window is None else window
    v0 = scene.reduced_volume
    if not window > 0 or scene.p_ext is not None or v0 >= 1:
        return []
    lo, hi = max(v0 - window, 1e-3), min(v0 + window, 1 - 1e-3)
    out = []
    for res in results:
        for br in _branches(scene, res, "reduced_volume", (hi, lo), window / FOLD_STEPS,
                            FOLD_MAX_POINTS, (lo, hi), comm):
            located = [f["index"] for f in br.folds if f.get("located")]
            if located:
                out += [(f"{res.klass} p0={res.p0:.6g} through its fold at Vhat = "
                         f"{br.folds[0]['reduced_volume']:.6g}", near.guess())
                        for near in crossings(br, "reduced_volume", v0, after=located[0])]
    return out


def _branches(scene, res, name, stops, ds, max_points, bounds, comm):
    """The branches of res in the scene parameter `name` (pseudo-arclength from the scene's
    value toward each of stops, within bounds) that could start; none if the passes do not
    follow res (followed)."""
    if not followed(res):
        return
    for stop in stops:
        try:
            yield api.arclength(scene, name, getattr(scene, name), stop, ds, res, comm=comm,
                                max_points=max_points, bounds=bounds)
        except Exception:  # a branch that cannot start (InputError, a failed solve)
            continue


# The rotation pass (scenes with w > 0 and w given): discover's search (its starts, plain
# Newton then deflation, without its own passes) at each of these multiples of the scene's
# w; each embedded solution found there followed by pseudo-arclength in w (steps of
# ROTATION_DS times that w, within [w / 2, ROTATION_REACH times that w]) and, where its
# branch crosses the scene's w (directly or past folds), Newton there from the nearest
# point. () or 0: no rotation pass.
ROTATION_FACTORS = (2.0,)
ROTATION_REACH = 2.0
ROTATION_DS = 0.025
ROTATION_MAX_POINTS = 80


def crossings(br, name, value, after=1):
    """The points of a Branch nearest each place where it crosses name = value (a point on
    value counts), from its point `after` on; in branch order."""
    pts = [p for p in br.points[after:] if p.converged]
    out = []
    for a, b in zip(pts, pts[1:]):
        da, db = getattr(a, name) - value, getattr(b, name) - value
        if da * db <= 0 and (da or db):
            near = a if abs(da) <= abs(db) else b
            if not out or out[-1] is not near:
                out.append(near)
    if pts and getattr(pts[-1], name) == value and (not out or out[-1] is not pts[-1]):
        out.append(pts[-1])
    return out


def rotation_starts(scene, starts=None, factors=None, comm=MPI.COMM_SELF, share=(0, 1),
                    per_start=4, max_solutions=40):
    """(label, guess) pairs at the scene from scenes of faster rotation: discover's search
    at w' = f w for each f of factors (None: ROTATION_FACTORS), from `starts` (None: the
    generic ones at w'; share = (rank, size): this rank's share of them), and each embedded
    solution found there continued in w toward the scene's w and away from it (past a fold
    its branch comes back); where a branch crosses the scene's w, its point nearest there.
    Rotation opens the necks of the bead chains (at w = 4, Vhat = 0.48 the crinkled
    three-neck chains of p0 = 44.316 and 61.280 are one branch in w, folding at w = 15.21,
    whose necks are 0.085 R at w = 8, where the rippled starts find it, against 0.055 R
    at w = 4: benchmarks/trace_missed.py)."""
    factors = ROTATION_FACTORS if factors is None else factors
    w0 = scene.w
    if not factors or not w0 > 0 or scene.angular_momentum is not None:
        return []
    out = []
    for f in factors:
        w1 = f * w0
        other = scene.with_(w=w1)
        mine = list(starts or default_guesses(other, generic=True))[share[0]::share[1]]
        bounds = (0.5 * w0, ROTATION_REACH * w1)
        out += _carried_in_w(w0, other, mine, bounds, ROTATION_DS * w1, ROTATION_MAX_POINTS,
                             bounds, f"at w = {w1:g}", comm, per_start, max_solutions)
    return out


def _carried_in_w(w0, other, starts, stops, ds, max_points, bounds, where, comm, per_start,
                  max_solutions):
    """(label, guess) pairs at w = w0 from another scene (the rotation and rest passes):
    discover's search there from starts (without its passes), each solution the passes
    follow continued in w toward each of stops (within bounds), and the point of each
    branch nearest where it crosses w0."""
    found = []
    _discover(other, starts, max_solutions, per_start, comm, None, found, passes=())
    return [(f"{res.klass} p0={res.p0:.6g} {where}, continued in w", near.guess())
            for res in found
            for br in _branches(other, res, "w", stops, ds, max_points, bounds, comm)
            for near in crossings(br, "w", w0)]


# The rest pass (scenes with w > 0 and w given): the named starts (default_guesses without
# the generic families) solved at rest, w = 0, at the scene's reduced volume, and each
# embedded solution followed in w by pseudo-arclength up to the scene's w (steps of
# ROTATION_DS times it, at most REST_MAX_POINTS points); Newton at the scene from each
# point where its branch crosses the scene's w (discover's passes: "rest").
REST_MAX_POINTS = 400


def rest_starts(scene, comm=MPI.COMM_SELF, share=(0, 1), per_start=4, max_solutions=40):
    """(label, guess) pairs at the scene from the resting membrane: the paper's way to its
    fast rotations (Fig. 4: the biconcave disc at Vhat = 0.51 spun up to w = 128), which
    no start at the scene reaches (at w = 64, Vhat = 0.51 neither plain Newton from the
    oblate spheroid nor deflation finds that disc, p0 = -4183; followed from rest it is
    337 points, 5 s). share = (rank, size): this rank's share of the named starts."""
    w0 = scene.w
    if not w0 > 0 or scene.angular_momentum is not None:
        return []
    rest = scene.with_(w=0.0)
    mine = default_guesses(rest, generic=False)[share[0]::share[1]]
    return _carried_in_w(w0, rest, mine, (w0,), ROTATION_DS * w0, REST_MAX_POINTS,
                         (0.0, ROTATION_REACH * w0), "at rest", comm, per_start,
                         max_solutions)


def _discover(scene, starts, max_solutions, per_start, comm, progress, found,
              passes=DISCOVER_PASSES, share=(0, 1), rotation_from=None):
    """Deflation from each start in turn, deflating all found so far; then, of passes
    (names of DISCOVER_PASSES), rounds from the unstable m = 0 eigenmodes of the new
    solutions, until a round finds nothing new; the rest pass (rest_starts), the rotation
    pass (rotation_starts), the limit pass (limit.starts; each rank its share) and the fold
    pass (fold_starts) from every embedded solution, each with rounds from what it finds;
    found fills up.
    rotation_from: the starts discover was given (None: the generic ones), which the
    rotation pass takes at its faster rotation; share: on several ranks (_spread), this
    rank's (rank, size), by which it shares them out as the starts are shared out here."""
    solver = ShapeSolver(scene, comm)
    engine = Deflation(solver)

    def accept(res, X, label):
        found.append(res)
        if progress:
            progress(len(found), label, res)
        return True

    def rounds(new):
        for _ in range(ROUNDS if "eigenmodes" in passes else 0):
            if not new or len(found) >= max_solutions:
                break
            more = eigenmode_starts(solver, found[-new:])
            new = search(solver, engine, more, per_start, max_solutions - len(found), accept,
                         "the eigenmode start", plain=True)

    rounds(search(solver, engine, starts or default_guesses(scene, generic=True), per_start,
                  max_solutions - len(found), accept, plain=True))
    if "rest" in passes and len(found) < max_solutions:
        more = rest_starts(scene, comm, share, per_start)
        rounds(search(solver, engine, more, per_start, max_solutions - len(found), accept,
                      "the rest start", plain=True))
    if ROTATION_FACTORS and "rotation" in passes and len(found) < max_solutions:
        more = rotation_starts(scene, rotation_from, ROTATION_FACTORS, comm, share, per_start)
        rounds(search(solver, engine, more, per_start, max_solutions - len(found), accept,
                      "the rotation start", plain=True))
    if "limit" in passes and len(found) < max_solutions:
        more = limit.starts(scene)[share[0]::share[1]]
        rounds(search(solver, engine, more, per_start, max_solutions - len(found), accept,
                      "the limit start", plain=True))
    if FOLD_WINDOW and "fold" in passes and len(found) < max_solutions:
        more = fold_starts(scene, list(found), FOLD_WINDOW, comm)
        rounds(search(solver, engine, more, per_start, max_solutions - len(found), accept,
                      "the fold start", plain=True))
    return found

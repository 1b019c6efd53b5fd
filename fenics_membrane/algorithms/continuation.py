"""Natural and pseudo-arclength continuation in any named parameter, with fold location.

Everything here works through the problem interface (fenics_membrane/core/problem.py): the
parameter is set by name, Newton at a fixed parameter is the problem's own (SNES), and
the pseudo-arclength corrector is Newton on the extended system

    F(X; lam) = 0,    <t, (X, lam) - (X_p, lam_p)> = 0

whose row and column the algorithm adds itself: each step solves with the problem's
Jacobian twice (J z1 = F, J z2 = dF/dlam) and eliminates the scalar (Keller's bordering,
as in pacopy). <., .> is the problem's inner product on X plus lam mu on the parameter.

A point is a pair (X, lam). make_result(converged, reason, its, seconds) turns the
problem's current state into a Result (fenics_membrane/io/results.py: result_of).
"""

import math
import time

import numpy as np

from ..io.results import Branch
from ..core.scene import InputError

# The corrector: at most this many Newton iterations (more means it wandered off, and the
# step is halved), and the step criterion beside the residual floor (as ShapeSolver's
# SNES test: the error after a Newton step is of the order of the step squared).
MAX_CORRECTOR_IT = 10
STEP_RTOL = 1e-7


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a branch: .partial is a Branch (completed = False) of the converged points."""

    def __init__(self, partial):
        super().__init__()
        self.partial = partial


# -- points (X, lam) -----------------------------------------------------------------------

def _dot(problem, a, b):
    return problem.inner(a[0], b[0]) + a[1] * b[1]


def _comb(a, alpha, b):
    """a + alpha b for points."""
    X = a[0].copy()
    X.axpy(alpha, b[0])
    return X, a[1] + alpha * b[1]


def _unit(problem, a):
    n = math.sqrt(_dot(problem, a, a))
    X = a[0].copy()
    X.scale(1.0 / n)
    return X, a[1] / n


def correct(problem, name, tangent, predictor, start=None, max_it=MAX_CORRECTOR_IT):
    """Newton on the extended system from start (default: the predictor).

    Returns (converged, reason, iterations, seconds, point); on convergence the problem's
    state and parameter are the point's."""
    X, lam = (start or predictor)[0].copy(), (start or predictor)[1]
    t, tl = tangent
    F, z1, z2, D = X.duplicate(), X.duplicate(), X.duplicate(), X.duplicate()
    small_step = False
    t0 = time.perf_counter()
    for it in range(max_it + 1):
        try:
            problem.set_parameter(name, lam)
        except InputError as e:
            return False, f"the corrector left the admissible range ({e})", it, \
                time.perf_counter() - t0, None
        problem.residual(X, F)
        diff = X.copy()
        diff.axpy(-1.0, predictor[0])
        n = problem.inner(t, diff) + tl * (lam - predictor[1])
        fnorm = math.hypot(F.norm(), n)
        if not math.isfinite(fnorm):
            return False, "DIVERGED_FNORM_NAN", it, time.perf_counter() - t0, None
        atol, floor = problem.residual_tolerances()
        if fnorm < atol or (fnorm < floor and small_step):
            return True, "CONVERGED_FNORM_ABS", it, time.perf_counter() - t0, (X, lam)
        if it == max_it:
            break
        problem.jacobian(X)
        problem.solve_linear(F, z1)
        problem.solve_linear(problem.derivative(name, D), z2)
        dl = (problem.inner(t, z1) - n) / (tl - problem.inner(t, z2))
        z1.axpy(dl, z2)  # the step is -(z1 + dl z2)
        X.axpy(-1.0, z1)
        lam += dl
        small_step = math.hypot(z1.norm(), dl) <= STEP_RTOL * math.hypot(X.norm(), lam)
    return False, f"DIVERGED_MAX_IT ({max_it} corrector iterations)", max_it, \
        time.perf_counter() - t0, None


# -- natural continuation ------------------------------------------------------------------

def natural(problem, name, values, first, make_result, min_step, progress=None, points=None,
            special=None):
    """Natural continuation through `values` (values[0] is `first`, the problem's state).

    Each point is solved by problem.newton() from the previous solution; a failed step is
    halved until it falls below min_step, then the branch stops (completed = False).
    special = (is_special(value), solve_special(value), restart(value)) handles points
    Newton need not solve (the sphere): solve_special returns their Result, and the next
    step starts from restart(value), which sets a guess. A point that crosses the axis
    ends the branch (a neck pinched off).
    """
    points = [] if points is None else points
    if progress:
        progress(0, len(values), first)
    if not first.converged:
        return Branch(parameter=name, completed=False, points=[first])
    points.append(first)
    is_special, solve_special, restart = special or (lambda v: False, None, None)
    current = values[0]
    state = None if is_special(current) else problem.state()
    for i, target in enumerate(values[1:], 1):
        h = target - current
        while True:
            trial = current + h
            if is_special(trial):
                res = solve_special(trial)
            else:
                if state is None:
                    problem.set_parameter(name, trial)
                    restart(trial)
                else:
                    problem.set_state(state)
                    problem.set_parameter(name, trial)
                res = make_result(*problem.newton())
            if res.converged and res.crosses_axis:
                return pinched(name, points, res)
            if res.converged:
                points.append(res)
                current = trial
                state = None if is_special(current) else problem.state()
                if abs(current - target) <= 1e-12 * max(1.0, abs(target)):
                    current = target
                    break
                h = target - current  # try the rest of the way again
            else:
                h /= 2
                if abs(h) < min_step:
                    res.notes.insert(0, (
                        f"continuation stopped: no solution within {abs(2 * h):.3g} of "
                        f"{name} = {current:.10g} (the last converged point): a fold where "
                        f"the branch turns back, the end of the branch, or a shape the mesh "
                        f"no longer resolves (try more cells or a higher degree)"))
                    points.append(res)
                    return Branch(parameter=name, completed=False, points=points)
        if progress:
            progress(i, len(values), points[-1])
    return Branch(parameter=name, completed=True, points=points)


def pinched(name, points, res, folds=()):
    """End a branch at a neck that closed: res, past the pinch, crosses the axis."""
    res.notes.insert(0, f"branch ends: a neck pinched off between {name} = "
                        f"{getattr(points[-1], name):.6g} and {getattr(res, name):.6g} "
                        f"(this last point crosses the axis and is no surface)")
    return Branch(parameter=name, completed=False, points=points + [res], folds=list(folds))


# -- pseudo-arclength ----------------------------------------------------------------------

def arclength(problem, name, start, stop, ds, first, make_result, max_points=400, min_ds=None,
              max_ds=None, bounds=None, progress=None, points=None, folds=None, before=None):
    """Pseudo-arclength continuation of `name` from the problem's current solution
    (`first`, its Result, at name = start) toward stop.

    The first step is natural (to start +- ds); then the secant of the last two points is
    the tangent, the predictor is the last point plus step along it, and `correct` solves
    the extended system. ds is the arclength step in the parameter's units near the
    start, halved on failure (down to min_ds, default ds / 256) and grown by 1.5 after
    easy steps (up to max_ds, default 4 ds). The branch ends when the parameter reaches
    stop (a last point sits on stop), leaves bounds (default: between start and stop;
    past a fold it runs back), or after max_points. Folds are located (locate_fold).
    before: a point (X, lam) of the branch just before the start; the secant from it is
    then the first tangent, in place of the natural first step (to continue a branch that
    natural continuation could not take further, e.g. just before a fold).
    """
    points = [] if points is None else points
    folds = [] if folds is None else folds
    if not (ds > 0 and math.isfinite(ds)):
        raise InputError(f"ds must be a positive number, got {ds!r}")
    min_ds, max_ds = min_ds or ds / 256, max_ds or 4 * ds
    sign = 1.0 if stop >= start else -1.0
    if not first.converged:
        return Branch(parameter=name, completed=False, points=[first])
    points.append(first)
    if before is not None:
        P0, P1 = before, (problem.state(), start)
        chord = abs(start - before[1])
    else:
        P0 = (problem.state(), start)
        try:
            problem.set_parameter(name, start + sign * ds)
        except InputError as e:
            raise InputError(f"ds {ds!r}: the first step, to {name} = {start + sign * ds:.6g}, "
                             f"leaves the admissible range ({e})") from None
        res = make_result(*problem.newton())
        if not res.converged:
            return Branch(parameter=name, completed=False, points=points + [res])
        points.append(res)
        P1 = (problem.state(), start + sign * ds)
        chord = ds
    # the arclength of the problem's norm, scaled so that a step is in the parameter's
    # units at the start
    per_unit = math.sqrt(_dot(problem, *(2 * [_comb(P1, -1.0, P0)]))) / chord
    if not (per_unit > 0 and math.isfinite(per_unit)):
        raise InputError(f"ds {ds!r} is too small: the first step does not move the solution")
    step = ds
    lo, hi = bounds if bounds is not None else sorted((start, stop))
    completed = False
    while len(points) < max_points:
        t = _unit(problem, _comb(P1, -1.0, P0))
        pred = _comb(P1, step * per_unit, t)
        ok, reason, its, seconds, P2 = correct(problem, name, t, pred)
        if ok:
            # a corrector that wandered far from the predictor may have jumped branches
            jump = _comb(P2, -1.0, P1)
            if math.sqrt(_dot(problem, jump, jump)) > 2 * step * per_unit:
                ok, reason = False, f"corrector left the step ({its} its)"
        if ok:
            res = make_result(ok, reason, its, seconds)  # checked as posed
            ok, reason = res.converged, res.reason
        if not ok:
            step /= 2
            if step < min_ds:
                problem.set_parameter(name, P1[1])
                problem.set_state(P1[0])
                points[-1].notes.append(f"arclength continuation stopped: no solution within "
                                        f"{2 * step:.3g} of this point ({reason})")
                break
            continue
        if res.crosses_axis:
            return pinched(name, points, res, folds)
        v0, v1, v2 = P0[1], P1[1], P2[1]
        if (v1 - v0) * (v2 - v1) < 0:  # the parameter turned back
            fold = locate_fold(problem, name, [P0, P1, P2], make_result)
            if fold is None:  # the refinement failed: the sampled extreme, said so
                folds.append({"index": len(points) - 1, name: v1, "located": False,
                              "note": f"fold: the branch turns near {name} = {v1:.6g} "
                                      f"(the sampled point; locating it failed)"})
            else:
                at, fres, fval = fold
                k = len(points) - 1 + (at > 1)  # the fold lies between the samples
                points.insert(k, fres)
                folds.append({"index": k, name: fval, "located": True,
                              "note": f"fold: the branch turns at {name} = {fval:.8g}"})
            problem.set_parameter(name, v2)
            problem.set_state(P2[0])
        reached = (v2 - stop) * sign >= 0 and (v2 - v1) * sign > 0
        if reached or not (lo - 1e-12 <= v2 <= hi + 1e-12):
            if reached:  # the last point on stop, by natural continuation
                problem.set_state(P1[0])
                problem.set_parameter(name, stop)
                end = make_result(*problem.newton())
                points.append(end)
                completed = end.converged
            else:
                points[-1].notes.append(
                    f"arclength continuation stopped: the branch left [{lo:.6g}, {hi:.6g}] at "
                    f"{name} = {v2:.6g} (past a fold it runs back), so --to was not reached")
            break
        points.append(res)
        if progress:
            progress(len(points), max_points, res)
        P0, P1 = P1, P2
        step = min(max_ds, step * 1.5) if its <= 4 else step
    return Branch(parameter=name, completed=completed, points=points, folds=folds)


def _quadratic_extremum(x, y):
    """The vertex (x*, y*) of the parabola through three points (x, y), or None."""
    c2, c1, c0 = np.polyfit(np.asarray(x) - x[1], y, 2)
    if not (c2 != 0 and math.isfinite(c2)):
        return None
    xs = -c1 / (2 * c2)
    return x[1] + xs, c0 + c1 * xs + c2 * xs**2


def locate_fold(problem, name, samples, make_result, refinements=(8.0, 64.0)):
    """The fold between three points (X, lam) whose parameter turns back.

    The branch near the fold is parameterised by sigma = <t, P - P_a>, t the unit chord
    from the first to the last point (transversal to the branch there), and lam(sigma) is
    smooth with its extremum at the fold. The vertex of the parabola through the three
    samples is refined by corrector solves at sigma* and sigma* +- delta (delta = the
    samples' spread / 8, then / 64): the error of the vertex falls as delta^4, so the fold
    is located to round-off of the parameter. Samples too far apart for the parabola can
    put its vertex outside the bracket of the trial points: it is then re-centred there at
    the same delta until it falls inside, and the fold is accepted only if no value
    evaluated on the way is beyond it. Returns (where, Result, value) with where in {1, 2} (before
    or after the middle sample), or None if a solve failed or the fold was not pinned down
    (the branch then reports it unlocated).
    """
    Pa = samples[0]
    t = _unit(problem, _comb(samples[2], -1.0, Pa))
    sig = [_dot(problem, t, _comb(P, -1.0, Pa)) for P in samples]
    if not sig[0] < sig[1] < sig[2]:
        return None
    est = _quadratic_extremum(sig, [P[1] for P in samples])
    spread = sig[2] - sig[0]

    def at(sigma):
        near = min(range(3), key=lambda i: abs(sig[i] - sigma))
        ok, reason, its, seconds, P = correct(problem, name, t, _comb(Pa, sigma, t),
                                              start=samples[near])
        if not ok:
            return None
        res = make_result(ok, reason, its, seconds)
        return (res, P[1]) if res.converged else None

    # the turn is a maximum of lam if the middle sample is above the outer ones
    sign = 1.0 if samples[1][1] > samples[0][1] else -1.0
    seen = [(sig[i], samples[i][1]) for i in range(3)]
    if est is None:
        return None
    center, d = est[0], spread / refinements[0]
    for _ in range(4 * len(refinements)):
        if not sig[0] < center < sig[2]:
            return None
        trial = [at(center + k * d) for k in (-1, 0, 1)]
        if any(r is None for r in trial):
            return None
        seen += [(center + k * d, r[1]) for k, r in zip((-1, 0, 1), trial)]
        new = _quadratic_extremum([center - d, center, center + d], [r[1] for r in trial])
        if new is None:
            return None
        inside = abs(new[0] - center) <= d  # the vertex within the trial bracket
        center, est = new[0], new
        if inside:
            if d <= spread / refinements[-1] * (1 + 1e-12):
                break
            d /= refinements[-1] / refinements[0]
    else:
        return None  # the vertex kept moving: not pinned down
    if not sig[0] < center < sig[2]:
        return None
    found = at(center)
    if found is None:
        return None
    best = max(seen, key=lambda q: sign * q[1])
    if sign * (found[1] - best[1]) < -1e-12 * max(1.0, abs(best[1])):
        return None  # a value already evaluated is beyond the vertex: not the fold
    fres, value = found
    fres.notes.append(f"the fold of the branch, located (sigma = {est[0]:.6g} along the "
                      f"chord; parabola vertex {name} = {est[1]:.10g})")
    return (1 if est[0] < sig[1] else 2), fres, value

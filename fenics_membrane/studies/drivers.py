"""The Python API: solve one scene, or follow a branch by natural-parameter continuation.

    from .. import Scene, solve, branch
    res = solve(Scene(reduced_volume=0.75), guess="oblate")
    print(res.p0, res.p_ext, res.converged)
    br = branch(Scene(reduced_volume=0.95), "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
"""

import math

from mpi4py import MPI

from . import arguments
from ..algorithms import continuation
from ..geometry import guesses
from ..algorithms.continuation import Interrupted
from ..io.results import Branch, Result, rescaled, result_of
from ..core.scene import InputError, Scene
from ..core.solver import ALL_TERMS, ShapeSolver, not_continuable
from ..core.solver import PARAMETERS as solver_parameters

# continuation parameters by their CLI spelling (reduced-volume) and their field name
PARAMETERS = {**{n.replace("_", "-"): n for n in solver_parameters},
              **{n: n for n in solver_parameters}}


def initial_guess(scene, guess="oblate", amplitude=0.1):
    """A guess dict: the name of a geometric guess, a Result, or a guess dict itself."""
    if isinstance(guess, Result):
        g = rescaled(guess, scene.area).guess()
        if guess.c_kappa > 0 and scene.c_kappa > 0 and guess.c_kappa != scene.c_kappa:
            # the multipliers scale with c_kappa (exactly at w = 0)
            g["p0"] *= scene.c_kappa / guess.c_kappa
            g["p_ext"] *= scene.c_kappa / guess.c_kappa
            if "mu" in g:
                g["mu"] *= scene.c_kappa / guess.c_kappa
        return g
    if isinstance(guess, dict):
        return guess
    return guesses.make(guess, scene, amplitude)


CHECKED = ("p0", "p_ext", "length", "bending_energy")


# The cheap error estimate (solve(estimate=True)) warns above this relative error of p0
# (and of p_ext): P2 on 256 cells gives about 1e-8 on moderate shapes.
ESTIMATE_TOL = 1e-6
# the fewest cells of the half mesh for which the cheap estimate is trusted (_asymptotic)
ASYMPTOTIC_CELLS = 4


def solve(scene: Scene, guess: "str | Result | dict" = "oblate", amplitude: float = 0.1,
          comm: MPI.Comm = MPI.COMM_WORLD, solver: "ShapeSolver | None" = None,
          check: bool = False, estimate: bool = False) -> Result:
    """Solve one scene from a guess ('oblate', 'prolate', 'sphere-s2', a Result or a dict).

    check: solve again on twice the cells, started from this solution, and report
    |value - value on 2N| for p0, p_ext, L and H as error_estimate (the error of this
    result when the mesh is in the asymptotic range: the rates are h^(2k)).
    estimate (without check): the cheap estimate, a solve on half the cells from this
    solution, (value - value on N/2) / (2^(2k) - 1) (Richardson for the h^(2k) rates), with
    a note when it exceeds ESTIMATE_TOL relative; it costs about half a solve.
    """
    arguments.check(scene=scene, guess=guess, amplitude=amplitude, comm=comm, check=check,
                    estimate=estimate)
    arguments.optional(solver=solver)
    res = _solve(scene, guess, amplitude, comm, solver)
    if estimate and not check and res.converged and res.reason != "SPHERE_AT_VHAT_1":
        _estimate(scene, res, amplitude, comm)
    if check and res.converged:
        fine = _solve(scene.with_(cells=2 * scene.cells), res, amplitude, comm, None)
        if fine.converged:
            res.error_estimate = {k: abs(getattr(res, k) - getattr(fine, k)) for k in CHECKED}
            _warn_above(scene, res, f"{2 * scene.cells} cells", "")
        else:
            res.notes.append(f"error check: the solve on {2 * scene.cells} cells did not "
                             f"converge ({fine.reason})")
    return res


def _estimate(scene, res, amplitude, comm):
    """res.error_estimate from a solve on half the cells (see solve), and a note when the
    meshes are not in the asymptotic range, where Richardson's estimate may be far too low:
    the differences N/4 -> N/2 -> N must fall by about 2^(2k) (at least a quarter of it),
    else the estimate is not trusted. The coarse solves run on this rank alone where the
    coarse mesh has fewer cells than ranks, so the estimate does not depend on the ranks."""
    half = scene.cells // 2
    if half * scene.degree < 4:  # too few cells to halve: one degree up
        from ..core.scene import MAX_DEGREE
        if scene.degree >= MAX_DEGREE:
            res.notes.append(f"no error estimate: {scene.cells} cells at the highest degree")
            return
        other, factor, what = scene.with_(degree=scene.degree + 1), 1.0, \
            f"degree {scene.degree + 1}"
    else:
        other, factor, what = scene.with_(cells=half), 2.0 ** (2 * scene.degree) - 1, \
            f"{half} cells"
    coarse = _solve(other, res, amplitude, _comm_for(other, comm), None)
    if not coarse.converged:
        res.notes.append(f"no error estimate: the solve on {what} did not converge "
                         f"({coarse.reason}): the mesh is too coarse for this shape")
        return
    res.error_estimate = {k: abs(getattr(res, k) - getattr(coarse, k)) / factor for k in CHECKED}
    _warn_above(scene, res, what, " (--check for the full estimate)")
    if factor > 1 and not _asymptotic(scene, res, coarse, amplitude, comm):
        res.notes.append(f"the error estimate is not to be trusted: {scene.cells} and {half} "
                         f"cells are not in the asymptotic range of the h^{2 * scene.degree} "
                         f"rate, so the error may be far larger: take more --cells, or --check")


def _comm_for(scene, comm):
    """comm, or this rank alone where the scene's mesh has fewer cells than ranks."""
    return comm if scene.cells >= comm.size else MPI.COMM_SELF


def _size(scene, res):
    """The scale of res's p0 and p_ext (p_ext times R) that their errors are relative to."""
    return max(abs(res.p0), abs(res.p_ext) * scene.radius, scene.c_kappa / scene.radius**2,
               1e-300)


def _relative(scene, a, b):
    """The difference of p0 and p_ext of two results, relative to a's size (_size)."""
    return max(abs(a.p0 - b.p0), abs(a.p_ext - b.p_ext) * scene.radius) / _size(scene, a)


def _asymptotic(scene, res, coarse, amplitude, comm):
    """Whether N/4 -> N/2 -> N cells are in the asymptotic range. A coarse mesh of fewer
    than ASYMPTOTIC_CELLS cells is not (measured on the oblates and prolates at Vhat 0.75
    and 0.9: on P2/4, P4/2 and P4/4 the estimate was 2.5 to 256 times low; from 8 cells
    on, within a factor 2); above it the difference must fall by at least a quarter of
    2^(2k) from N/4 (where N/4 has ASYMPTOTIC_CELLS cells), or be at round-off."""
    if scene.cells // 2 < ASYMPTOTIC_CELLS:
        return False
    fine = _relative(scene, res, coarse)
    quarter = scene.cells // 4
    if fine <= 1e-11 or quarter < ASYMPTOTIC_CELLS:
        return True
    other = scene.with_(cells=quarter)
    q = _solve(other, coarse, amplitude, _comm_for(other, comm), None)
    return bool(q.converged and _relative(scene, coarse, q) >= 2.0 ** (2 * scene.degree) / 4 * fine)


def _warn_above(scene, res, what, more):
    """A note when res.error_estimate of p0 or p_ext exceeds ESTIMATE_TOL relative."""
    worst = max(res.error_estimate["p0"], res.error_estimate["p_ext"] * scene.radius) / \
        _size(scene, res)
    if not worst <= ESTIMATE_TOL:
        res.notes.append(f"the estimated error of p0, p_ext is {worst:.1e} relative (from "
                         f"{what}), above {ESTIMATE_TOL:g}: take more --cells or a "
                         f"higher --degree{more}")


def _solve(scene, guess, amplitude, comm, solver):
    solver = solver or ShapeSolver(scene, comm)
    if scene.reduced_volume == 1 and scene.p_ext is None:
        return _sphere(solver, scene)
    its = seconds = 0
    if (scene.p_ext is not None or scene.model != "SC") and isinstance(guess, str):
        # A given pressure has several shapes, and Newton from a bare spheroid finds
        # any of them: first solve at the guess's reduced volume, then release the
        # volume and fix the pressure. Likewise a given area difference (BC, ADE): first
        # the SC model (mu = 0) at the guess's own area difference.
        solver.set_parameters(scene.with_(p_ext=None, reduced_area_difference=None, alpha=None))
        solver.set_guess(initial_guess(scene, guess, amplitude))
        converged, reason, its, seconds = solver.solve()
        if not converged:
            return result_of(solver, converged, f"{reason} (at the guess's reduced volume"
                             f"{' and area difference' if scene.model != 'SC' else ''})",
                             its, seconds)
    else:
        solver.set_parameters(scene)
        solver.set_guess(initial_guess(scene, guess, amplitude))
    solver.set_parameters(scene)
    converged, reason, more, more_seconds = solver.solve()
    return result_of(solver, converged, reason, its + more, seconds + more_seconds)


def _sphere(solver, scene):
    """Vhat = 1: the sphere is the only admissible shape, and Newton has nothing to do.

    The area and volume constraints have parallel gradients there, so the multipliers
    are not unique: at w = 0 every p0 with p_ext = -2 p0 / R balances the sphere. We
    report the branches' limit, p0 = 6 c_kappa / R^2, where the oblate and prolate
    branches leave the sphere. A rotating sphere is not an equilibrium.
    """
    R = scene.radius
    solver.set_parameters(scene)
    g = guesses.sphere(scene.area)
    p0 = 6 * scene.c_kappa / R**2
    c, c0 = scene.c_kappa, scene.c0
    # with the spontaneous curvature c0 the l = 2 mode leaves the sphere at
    # p0 = c_kappa (6 / R^2 - 2 c0 / R + c0^2 / 2), and the balance of forces
    # p0 (2 / R) + p_ext + c_kappa c0 (2 / R^2 - c0 / R) = 0 fixes p_ext
    p0 += c * (c0**2 / 2 - 2 * c0 / R)
    spont = c * c0 * (2 / R**2 - c0 / R)
    rotating = scene.w != 0 if scene.angular_momentum is None else scene.angular_momentum != 0
    # BC: mu is not unique either (its force 2 mu / R^2 is uniform); reported 0. ADE:
    # mu = k (M0 - M), M = 8 pi R (see solver.ShapeSolver.ade_stiffness)
    mu = 0.0
    if scene.model == "ADE":
        mu = scene.alpha * math.pi * c / (4 * scene.area) * 8 * math.pi * R * \
            (scene.reduced_area_difference - 1)
    solver.set_guess(dict(g, p0=p0, p_ext=-2 * p0 / R - spont - 2 * mu / R**2, w=0.0, mu=mu))
    if scene.model == "BC" and scene.reduced_area_difference != 1:
        note = (f"Vhat = 1 allows only the sphere, whose reduced area difference is 1, not "
                f"{scene.reduced_area_difference:g}: no solution in the BC model")
        return result_of(solver, False, "NO_EQUILIBRIUM_AT_VHAT_1", 0, 0.0, [note])
    if rotating:
        note = ("Vhat = 1 allows only the sphere, and a rotating sphere is not an "
                "equilibrium: no solution (take Vhat < 1)")
        return result_of(solver, False, "NO_EQUILIBRIUM_AT_VHAT_1", 0, 0.0, [note])
    note = ("Vhat = 1: the sphere; p0 and p_ext are fixed only up to p_ext = -2 p0 / R, "
            "reported is p0 = 6 c_kappa / R^2, the limit of the oblate and prolate branches")
    if c0 != 0:
        note = ("Vhat = 1: the sphere; p0 and p_ext are fixed only up to p_ext = -2 p0 / R "
                "- c_kappa c0 (2 / R^2 - c0 / R), reported is p0 = c_kappa (6 / R^2 - 2 c0 / R "
                "+ c0^2 / 2), where the l = 2 mode leaves the sphere")
    return result_of(solver, True, "SPHERE_AT_VHAT_1", 0, 0.0, [note])


# Natural continuation refuses grids of more points than this (a step of 1e-300 would
# otherwise build a list that fills the memory).
MAX_POINTS = 100000


def grid(start: float, stop: float, step: float, max_points: int = MAX_POINTS) -> list:
    """start, start +- step, ..., and stop itself (refused beyond max_points points)."""
    if not (step > 0 and math.isfinite(step)):
        raise InputError(f"step must be a positive number, got {step!r}")
    n = abs(stop - start) / step
    if not n < max_points:
        raise InputError(f"step {step!r} from {start!r} to {stop!r} makes more than "
                         f"{max_points} points")
    n = int(math.floor(n + 1e-9))
    sign = 1.0 if stop >= start else -1.0
    values = [start + sign * i * step for i in range(n + 1)]
    if abs(values[-1] - stop) > 1e-12 * max(1.0, abs(stop)):
        values.append(stop)
    values[-1] = stop
    return values


def parameter_name(parameter: str, scene: "Scene | None" = None) -> str:
    """The scene field of a continuation parameter given as 'reduced-volume' or
    'reduced_volume' (and so on, solver.PARAMETERS), checked against the scene."""
    arguments.check(parameter=parameter)
    name = PARAMETERS.get(parameter)
    if name is None:
        raise InputError(f"unknown continuation parameter {parameter!r} (one of "
                         f"{', '.join(n.replace('_', '-') for n in solver_parameters)})")
    why = scene is not None and not_continuable(scene, name)
    if why:
        raise InputError(f"cannot continue in {parameter}: {why}")
    return name


def problem_for(scene, name, values, comm):
    """The solver for a branch in `name` through `values`: posed at values[0], with
    every term some value of the range needs (a branch in w from w = 0 needs the
    centrifugal term from its first step on), in the units of the first scene."""
    terms = set()
    for v in values:
        terms |= set(ShapeSolver.terms_of(scene.with_(**{name: v})))
    return ShapeSolver(scene.with_(**{name: values[0]}), comm,
                       terms=[t for t in ALL_TERMS if t in terms])


def _sphere_hooks(solver, scene, name, guess, amplitude):
    """continuation.natural's special points: Vhat = 1 is the sphere (see _sphere),
    where branches meet; the step away from it starts from the guess."""
    def is_sphere(value):
        sc = scene.with_(**{name: value})
        return sc.reduced_volume == 1 and sc.p_ext is None

    def restart(value):
        solver.set_guess(initial_guess(solver.scene, guess if isinstance(guess, str)
                                       else "oblate", amplitude))

    return is_sphere, lambda value: _sphere(solver, scene.with_(**{name: value})), restart


def branch(scene: Scene, parameter: str, start: float, stop: float, step: float,
           guess: "str | Result | dict" = "oblate", amplitude: float = 0.1,
           comm: MPI.Comm = MPI.COMM_WORLD, min_step: "float | None" = None,
           values: "list | None" = None, progress=None, max_points: int = MAX_POINTS) -> Branch:
    """Natural-parameter continuation of `parameter` (any of solver.PARAMETERS: reduced
    volume, w, rho, c_kappa, area, p_ext, angular_momentum, c0) from start to stop.

    Every point start + i * step (and stop itself) is solved from the previous
    solution; a failed step is halved until it falls below min_step (default
    step / 64), then the branch stops with completed = False. `values` replaces
    the uniform grid by a given list. progress(i, n, result) is called per point.
    A grid of more than max_points points is refused (InputError) before any solve.
    Vhat = 1 on the grid is the sphere (see _sphere); the step away from it starts
    from the guess. Ctrl-C raises Interrupted, holding the points converged so far.
    """
    arguments.check(scene=scene, guess=guess, amplitude=amplitude, comm=comm,
                    max_points=max_points)
    arguments.optional(min_step=min_step, progress=progress)
    if values is None:
        arguments.check(start=start, stop=stop, step=step)
    else:
        arguments.check(values=values)
    name = parameter_name(parameter, scene)
    if values is None:
        values = grid(start, stop, step, max_points)
    if len(values) > max_points:
        raise InputError(f"{len(values)} values make more than {max_points} points")
    min_step = min_step if min_step is not None else (step or abs(values[-1] - values[0])) / 64
    points = []
    try:
        solver = problem_for(scene, name, values, comm)
        first = solve(solver.scene, guess, amplitude, comm, solver)
        return continuation.natural(
            solver, name, values, first, lambda *a: result_of(solver, *a), min_step,
            progress, points, _sphere_hooks(solver, scene, name, guess, amplitude))
    except KeyboardInterrupt:
        raise Interrupted(Branch(parameter=name, completed=False,
                                 points=[p for p in points if p.converged])) from None


def arclength(scene: Scene, parameter: str, start: float, stop: float, ds: float,
              guess: "str | Result | dict" = "oblate", amplitude: float = 0.1,
              comm: MPI.Comm = MPI.COMM_WORLD, max_points: int = 400,
              min_ds: "float | None" = None, max_ds: "float | None" = None,
              bounds: "tuple | None" = None, progress=None) -> Branch:
    """Pseudo-arclength continuation of `parameter` (as in branch) from start toward stop.

    The parameter becomes an unknown, and the condition <t, X - X_pred> = 0 on the
    secant tangent t of the last two points closes the system, so a branch passes
    through folds, where the parameter turns back (fenics_membrane/algorithms/continuation.py).
    ds is the arclength step (in the parameter's units near the start), halved on failure
    (down to min_ds, default ds / 256) and grown by 1.5 after easy steps (up to max_ds,
    default 4 ds). The branch ends when the parameter reaches stop (then a last point sits
    on stop), leaves bounds (default: between start and stop; past a fold the branch runs
    back), or after max_points. Folds are reported with their location; Branch.pieces()
    splits there. Ctrl-C raises Interrupted, holding the points converged so far.
    """
    arguments.check(scene=scene, start=start, stop=stop, ds=ds, guess=guess,
                    amplitude=amplitude, comm=comm, max_points=max_points)
    arguments.optional(min_ds=min_ds, max_ds=max_ds, bounds=bounds, progress=progress)
    name = parameter_name(parameter, scene)
    points, folds = [], []
    try:
        solver = problem_for(scene, name, [start, stop], comm)
        first = solve(solver.scene, guess, amplitude, comm, solver)
        return continuation.arclength(solver, name, start, stop, ds, first,
                                      lambda *a: result_of(solver, *a), max_points, min_ds,
                                      max_ds, bounds, progress, points, folds)
    except KeyboardInterrupt:
        raise Interrupted(Branch(parameter=name, completed=False, folds=folds,
                                 points=[p for p in points if p.converged])) from None


def points_at(scene: Scene, targets: list, start: float = 0.95,
              guess: "str | Result | dict" = "oblate", amplitude: float = 0.1,
              comm: MPI.Comm = MPI.COMM_WORLD) -> "tuple[bool, list]":
    """The branch through `start` at the reduced volumes `targets` (in their order).

    Continuation runs from start down through the targets below it and up through
    those above it. Returns (completed, results), results[i] at targets[i] or None
    where a branch stopped before reaching it.
    """
    arguments.check(scene=scene, targets=targets, start=start, guess=guess,
                    amplitude=amplitude, comm=comm)
    targets = [float(v) for v in targets]
    found = {}
    completed = True
    for side in (sorted((v for v in targets if v < start), reverse=True),
                 sorted(v for v in targets if v >= start)):
        if not side:
            continue
        values = side if side[0] == start else [start] + side
        br = branch(scene, "reduced_volume", None, None, None, guess, amplitude, comm,
                    values=values)
        completed &= br.completed
        for p in br.points:
            if p.converged:  # (the sphere's measured Vhat is 1 to the mesh's accuracy)
                found[1.0 if p.reason == "SPHERE_AT_VHAT_1" else round(p.reduced_volume, 9)] = p
    return completed, [found.get(round(v, 9)) for v in targets]



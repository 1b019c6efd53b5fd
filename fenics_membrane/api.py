"""The Python API: solve one scene, or follow a branch by natural-parameter continuation.

    from fenics_membrane import Scene, solve, branch
    res = solve(Scene(reduced_volume=0.75), guess="oblate")
    print(res.p0, res.p_ext, res.converged)
    br = branch(Scene(reduced_volume=0.95), "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
"""

import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np
from mpi4py import MPI

from . import classify, diagnostics, guesses, output
from .scene import InputError, Scene
from .solver import ALL_TERMS, ShapeSolver

PARAMETERS = {"reduced-volume": "reduced_volume", "reduced_volume": "reduced_volume", "w": "w"}


class _JSONFile:
    """save and load for Result and Branch, in the CLI's JSON format."""

    _instead = ""  # what a file of the other kind holds, for the error

    def save(self, path, comm=MPI.COMM_WORLD):
        """Write this as JSON (rank 0 writes); load reads it back."""
        save_json(self, path, comm)

    @classmethod
    def load(cls, path):
        obj = load(path)
        if not isinstance(obj, cls):
            raise InputError(f"{path} holds {cls._instead}")
        return obj


@dataclass
class Result(_JSONFile):
    """One solve: the multipliers, the shape's measures and the solver's diagnostics."""

    _instead = "a branch, not one solve (use Branch.load)"

    converged: bool
    reason: str
    newton_iterations: int
    p0: float
    p_ext: float
    length: float
    reduced_volume: float
    area: float
    volume: float
    w: float
    rho: float
    c_kappa: float
    bending_energy: float
    moment_of_inertia: float
    closure_residual: float
    cells: int
    degree: int
    ranks: int
    solve_seconds: float
    angular_momentum: float = None
    effective_energy: float = None
    necks: list = field(default_factory=list)
    self_intersecting: bool = False
    crosses_axis: bool = False
    notes: list = field(default_factory=list)
    error_estimate: dict = None
    fixed: list = field(default_factory=list)
    terms: list = field(default_factory=list)
    profile: dict = field(default_factory=dict)
    # principal moments about the centre of mass {"I_zz", "I_xx"}, and, when asked
    # (fenics_membrane/stability.py: attach), the second variation's indices per mode
    inertia: dict = None
    stability: dict = None
    c0: float = 0.0  # the spontaneous curvature (bending_energy is c_kappa/2 int (kappa - c0)^2 dA)
    # the shape's class (fenics_membrane/classify.py), serialised as "class"
    klass: str = None

    def summary(self):
        state = "converged" if self.converged else "NOT CONVERGED"
        return (f"{state} ({self.reason}, {self.newton_iterations} its): Vhat={self.reduced_volume:.6g} "
                f"w={self.w:.10g} p0={self.p0:.10g} p_ext={self.p_ext:.10g} L={self.length:.10g} "
                f"H={self.bending_energy:.8g} closure={self.closure_residual:.1e} "
                + (f"err(p0)~{self.error_estimate['p0']:.1e} err(p_ext)~"
                   f"{self.error_estimate['p_ext']:.1e} " if self.error_estimate else "") +
                f"[P{self.degree}, {self.cells} cells, {self.ranks} rank(s), {self.solve_seconds:.3f} s]")

    def as_dict(self):
        d = asdict(self)
        d["class"] = d.pop("klass")
        return d

    def guess(self):
        """This solution as an initial guess for another mesh, degree or parameter."""
        return guesses.from_profile(self.profile, self.length, self.p0, self.p_ext, self.w)

    @classmethod
    def from_dict(cls, d):
        d = dict(d, klass=d.get("class"))
        return cls(**{k: d[k] for k in cls.__dataclass_fields__ if k in d})


@dataclass
class Branch(_JSONFile):
    """A branch: its points in parameter order and whether it reached its target."""

    _instead = "one solve, not a branch (use Result.load)"

    parameter: str
    completed: bool
    points: list
    folds: list = field(default_factory=list)

    def as_dict(self):
        return {"parameter": self.parameter, "completed": self.completed, "folds": self.folds,
                "points": [p.as_dict() for p in self.points]}

    def values(self, key):
        return np.array([getattr(p, key) for p in self.points])

    def pieces(self):
        """The branch split at its folds: Branches on which the parameter is monotone."""
        cuts = [0] + [f["index"] for f in self.folds] + [len(self.points) - 1]
        return [Branch(self.parameter, True, self.points[a:b + 1]) for a, b in zip(cuts, cuts[1:])]

    def save_csv(self, path, comm=MPI.COMM_WORLD):
        """One row per point, the scalar fields as columns."""
        save_csv(self, path, comm)


# The closure residual (the redundant row, see ShapeSolver) of a genuine solution sits at
# round-off, 1e-13 on moderate shapes and 1e-7 where a stomatocyte's inner pole is barely
# resolved; spurious solutions with a cone at the far pole show 1e-1.
CLOSURE_TOL = 1e-5


# A converged result's whole residual (fields and constraints, at the unit scale) is at
# most this times the solver's own absolute tolerance (see own_checks). Measured: the
# residual of SNES-converged results is below the tolerance itself (1e-13 to 4e-8 from
# 64 to 16000 P2 cells); one Newton step short of convergence it is 1e-4 or more.
RESIDUAL_FACTOR = 100


def own_tolerance(solver):
    """The solver's own absolute tolerance of the residual norm at its current state,
    as ShapeSolver.solve sets it by default (not what -snes_atol may say)."""
    return max(solver.residual_tolerances())


def own_checks(solver):
    """None if the current state solves the discrete problem, else why not.

    The residual (field equations, strong conditions, and the turning, area, volume
    and rotation constraints as posed) is evaluated afresh; its norm must be within
    RESIDUAL_FACTOR of own_tolerance, so that -snes_rtol 0.5, -snes_stol 1,
    -snes_type ksponly or -snes_atol 1e10 cannot make a result converged.
    """
    X, F = solver.state(), solver.Fvec.duplicate()
    solver._residual(None, X, F)
    solver.set_state(X)
    norm, tol = F.norm(), own_tolerance(solver)
    if math.isfinite(norm) and norm <= RESIDUAL_FACTOR * tol:
        return None
    g = solver.constraint_values()
    return (f"the residual norm {norm:.3g} exceeds {RESIDUAL_FACTOR:g} x the solver's "
            f"tolerance {tol:.3g} (constraints: turning {g[0]:.2g}, area {g[1]:.2g}, "
            f"volume {g[2]:.2g}): not a solution, whatever SNES reported")


def result_of(solver: ShapeSolver, converged, reason, its, seconds, notes=()):
    """Collect a Result from the solver's current state, with its shape diagnostics."""
    s = solver.scene
    area, volume = solver.area_volume()
    prof = solver.profile()
    reals = solver.reals
    inertia = solver.moment_of_inertia()
    energy = solver.bending_energy()
    fixed = ["area", "reduced_volume" if s.p_ext is None else "p_ext",
             "w" if s.angular_momentum is None else "angular_momentum"]
    shape = diagnostics.shape_report(prof, s.radius)
    closure = solver.closure_residual()
    from .stability import principal_moments
    moments = principal_moments(prof, s.rho, s.degree)
    notes = list(notes)
    if converged and reason != "SPHERE_AT_VHAT_1":  # the sphere is exact (see _sphere)
        # the result's own checks, whatever tolerances or solver type SNES was given
        why = own_checks(solver)
        if why:
            converged, reason = False, f"CHECK_FAILED ({reason})"
            notes.append(why)
    if not (area > 0 and volume > 0):  # a diverged iterate: no reduced volume
        converged = False
        notes.append(f"the iterate has area {area:.3g} and volume {volume:.3g}: no shape")
        vhat = math.nan
    else:
        vhat = 3 * volume / (4 * math.pi * (area / (4 * math.pi)) ** 1.5)
    if converged and reason != "SPHERE_AT_VHAT_1" and not abs(closure) < CLOSURE_TOL:
        # Newton solved every other equation, but the redundant one fails: not a closed
        # smooth shape (e.g. a cone at the far pole), a spurious discrete solution
        converged, reason = False, "CLOSURE_FAILED"
        notes.append(f"the closure residual {closure:.2e} exceeds {CLOSURE_TOL:g}: Newton "
                     f"converged to a spurious discrete solution (no smooth closed profile)")
    return Result(
        necks=shape["necks"], self_intersecting=shape["self_intersecting"],
        crosses_axis=shape["crosses_axis"],
        notes=list(notes) + shape["notes"],
        converged=bool(converged), reason=reason, newton_iterations=int(its),
        p0=reals["p0"], p_ext=reals["p_ext"], length=reals["L"],
        reduced_volume=vhat, area=area, volume=volume, w=reals["w"], rho=s.rho, c_kappa=s.c_kappa,
        bending_energy=energy, moment_of_inertia=inertia, c0=s.c0,
        angular_momentum=reals["w"] * inertia, fixed=fixed,
        effective_energy=energy - reals["w"] ** 2 / 2 * inertia,
        closure_residual=closure,
        cells=s.cells, degree=s.degree, ranks=solver.comm.size, solve_seconds=seconds,
        terms=list(solver.terms), inertia=moments,
        profile={k: prof[k].tolist() for k in ("s", "r", "z", "psi", "kappa")},
        klass=classify.shape_class(prof, 3 * volume / (4 * math.pi * (area / (4 * math.pi)) ** 1.5),
                                   s.radius)[0])


def initial_guess(scene, guess="oblate", amplitude=0.1):
    """A guess dict: the name of a geometric guess, a Result, or a guess dict itself."""
    if isinstance(guess, Result):
        g = rescaled(guess, scene.area).guess()
        if guess.c_kappa > 0 and scene.c_kappa > 0 and guess.c_kappa != scene.c_kappa:
            # the multipliers scale with c_kappa (exactly at w = 0)
            g["p0"] *= scene.c_kappa / guess.c_kappa
            g["p_ext"] *= scene.c_kappa / guess.c_kappa
        return g
    if isinstance(guess, dict):
        return guess
    return guesses.make(guess, scene, amplitude)


def rescaled(res, area):
    """res carried to another area by the scaling remark (README): lengths by
    k = sqrt(area / res.area), kappa by 1/k, p0 by 1/k^2, p_ext by 1/k^3, w by 1/k^2."""
    if not (res.area > 0 and math.isfinite(res.area)) or abs(area / res.area - 1) < 1e-12:
        return res
    k = math.sqrt(area / res.area)
    prof = dict(res.profile)
    for key in ("s", "r", "z"):
        prof[key] = [k * v for v in prof.get(key, [])]
    prof["kappa"] = [v / k for v in prof.get("kappa", [])]
    out = Result.from_dict(dict(res.as_dict(), profile=prof, area=area, length=k * res.length,
                                p0=res.p0 / k**2, p_ext=res.p_ext / k**3, w=res.w / k**2,
                                c0=res.c0 / k))
    out.notes = list(res.notes) + [f"rescaled from area {res.area:.6g} to {area:.6g}"]
    return out


CHECKED = ("p0", "p_ext", "length", "bending_energy")


# The cheap error estimate (solve(estimate=True)) warns above this relative error of p0
# (and of p_ext): P2 on 256 cells gives about 1e-8 on moderate shapes.
ESTIMATE_TOL = 1e-6


def solve(scene: Scene, guess="oblate", amplitude=0.1, comm=MPI.COMM_WORLD, solver=None,
          check=False, estimate=False):
    """Solve one scene from a guess ('oblate', 'prolate', 'sphere-s2', a Result or a dict).

    check: solve again on twice the cells, started from this solution, and report
    |value - value on 2N| for p0, p_ext, L and H as error_estimate (the error of this
    result when the mesh is in the asymptotic range: the rates are h^(2k)).
    estimate (without check): the cheap estimate, a solve on half the cells from this
    solution, (value - value on N/2) / (2^(2k) - 1) (Richardson for the h^(2k) rates), with
    a note when it exceeds ESTIMATE_TOL relative; it costs about half a solve.
    """
    res = _solve(scene, guess, amplitude, comm, solver)
    if estimate and not check and res.converged and res.reason != "SPHERE_AT_VHAT_1":
        _estimate(scene, res, amplitude, comm)
    if check and res.converged:
        fine = _solve(scene.with_(cells=2 * scene.cells), res, amplitude, comm, None)
        if fine.converged:
            res.error_estimate = {k: abs(getattr(res, k) - getattr(fine, k)) for k in CHECKED}
        else:
            res.notes.append(f"error check: the solve on {2 * scene.cells} cells did not "
                             f"converge ({fine.reason})")
    return res


def _estimate(scene, res, amplitude, comm):
    """res.error_estimate from a solve on half the cells (see solve)."""
    half = scene.cells // 2
    if half * scene.degree < 4 or half < comm.size:  # too few cells to halve: one degree up
        from .scene import MAX_DEGREE
        if scene.degree >= MAX_DEGREE:
            res.notes.append(f"no error estimate: {scene.cells} cells at the highest degree")
            return
        other, factor, what = scene.with_(degree=scene.degree + 1), 1.0, \
            f"degree {scene.degree + 1}"
    else:
        other, factor, what = scene.with_(cells=half), 2.0 ** (2 * scene.degree) - 1, \
            f"{half} cells"
    coarse = _solve(other, res, amplitude, comm, None)
    if not coarse.converged:
        res.notes.append(f"no error estimate: the solve on {what} did not converge "
                         f"({coarse.reason}): the mesh is too coarse for this shape")
        return
    res.error_estimate = {k: abs(getattr(res, k) - getattr(coarse, k)) / factor for k in CHECKED}
    size = max(abs(res.p0), abs(res.p_ext) * scene.radius, scene.c_kappa / scene.radius**2,
               1e-300)
    worst = max(res.error_estimate["p0"], res.error_estimate["p_ext"] * scene.radius) / size
    if not worst <= ESTIMATE_TOL:
        res.notes.append(f"the estimated error of p0, p_ext is {worst:.1e} relative (from "
                         f"{what}), above {ESTIMATE_TOL:g}: take more --cells or a "
                         f"higher --degree (--check for the full estimate)")


def _solve(scene, guess, amplitude, comm, solver):
    solver = solver or ShapeSolver(scene, comm)
    if scene.reduced_volume == 1 and scene.p_ext is None:
        return _sphere(solver, scene)
    its = seconds = 0
    if scene.p_ext is not None and isinstance(guess, str):
        # A given pressure has several shapes, and Newton from a bare spheroid finds
        # any of them: first solve at the guess's reduced volume, then release the
        # volume and fix the pressure.
        solver.set_parameters(scene.with_(p_ext=None))
        solver.set_guess(initial_guess(scene, guess, amplitude))
        converged, reason, its, seconds = solver.solve()
        if not converged:
            return result_of(solver, converged, f"{reason} (at the guess's reduced volume)",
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
    solver.set_guess(dict(g, p0=p0, p_ext=-2 * p0 / R - spont, w=0.0))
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


def branch(scene: Scene, parameter, start, stop, step, guess="oblate", amplitude=0.1,
           comm=MPI.COMM_WORLD, min_step=None, values=None, progress=None,
           max_points=MAX_POINTS):
    """Natural-parameter continuation of `parameter` from start to stop.

    Every point start + i * step (and stop itself) is solved from the previous
    solution; a failed step is halved until it falls below min_step (default
    step / 64), then the branch stops with completed = False. `values` replaces
    the uniform grid by a given list. progress(i, n, result) is called per point.
    A grid of more than max_points points is refused (InputError) before any solve.
    Vhat = 1 on the grid is the sphere (see _sphere); the step away from it starts
    from the guess. Ctrl-C raises Interrupted, holding the points converged so far.
    """
    if parameter not in PARAMETERS:
        raise InputError(f"unknown continuation parameter {parameter!r}")
    name = PARAMETERS[parameter]
    if values is None:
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
    if len(values) > max_points:
        raise InputError(f"{len(values)} values make more than {max_points} points")
    min_step = min_step if min_step is not None else (step or abs(values[-1] - values[0])) / 64
    points = []
    try:
        return _natural(scene, name, values, guess, amplitude, comm, min_step, progress, points)
    except KeyboardInterrupt:
        raise Interrupted(Branch(parameter=name, completed=False,
                                 points=[p for p in points if p.converged])) from None


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a branch: .partial is a Branch (completed = False) of the converged points."""

    def __init__(self, partial):
        super().__init__()
        self.partial = partial


def _sphere_at(scene, name, value):
    vhat = value if name == "reduced_volume" else scene.reduced_volume
    return vhat == 1 and scene.p_ext is None


def _natural(scene, name, values, guess, amplitude, comm, min_step, progress, points):
    """The loop of branch; points fills up as they converge."""

    first = scene.with_(**{name: values[0]})
    terms = set()
    for v in values:
        terms |= set(ShapeSolver.terms_of(scene.with_(**{name: v})))
    solver = ShapeSolver(first, comm, terms=[t for t in ALL_TERMS if t in terms])
    res = solve(first, guess, amplitude, comm, solver)
    if progress:
        progress(0, len(values), res)
    if not res.converged:
        return Branch(parameter=name, completed=False, points=[res])
    points.append(res)
    current, state = values[0], solver.state()
    if _sphere_at(scene, name, current):
        state = None  # the sphere is where branches meet: leave it from the guess
    for i, target in enumerate(values[1:], 1):
        h = target - current
        while True:
            trial = current + h
            here = scene.with_(**{name: trial})
            if _sphere_at(scene, name, trial):
                res = _sphere(solver, here)
            elif state is None:
                solver.set_parameters(here)
                solver.set_guess(initial_guess(here, guess if isinstance(guess, str)
                                               else "oblate", amplitude))
                res = result_of(solver, *solver.solve())
            else:
                solver.set_state(state)
                solver.set_parameters(here)
                res = result_of(solver, *solver.solve())
            if res.converged and res.crosses_axis:
                return _pinched(name, points, res)
            if res.converged:
                points.append(res)
                current, state = trial, solver.state()
                if _sphere_at(scene, name, current):
                    state = None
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


def _pinched(name, points, res, folds=()):
    """End a branch at a neck that closed: res, past the pinch, crosses the axis."""
    res.notes.insert(0, f"branch ends: a neck pinched off between {name} = "
                        f"{getattr(points[-1], name):.6g} and {getattr(res, name):.6g} "
                        f"(this last point crosses the axis and is no surface)")
    return Branch(parameter=name, completed=False, points=points + [res], folds=list(folds))


def arclength(scene: Scene, parameter, start, stop, ds, guess="oblate", amplitude=0.1,
              comm=MPI.COMM_WORLD, max_points=400, min_ds=None, max_ds=None, bounds=None,
              progress=None):
    """Pseudo-arclength continuation of `parameter` ('reduced_volume' or 'w') from start.

    The parameter becomes an unknown, and the condition <t, X - X_pred> = 0 on the
    secant tangent t of the last two points closes the system, so a branch passes
    through folds, where the parameter turns back. ds is the arclength step (in the
    parameter's units near the start), halved on failure (down to min_ds, default
    ds / 256) and grown by 1.5 after easy steps (up to max_ds, default 4 ds). The branch
    ends when the parameter reaches stop (then a last point sits on stop), leaves bounds
    (default: between start and stop; past a fold the branch runs back), or after
    max_points. Folds are reported with their location; Branch.pieces() splits there.
    Ctrl-C raises Interrupted, holding the points converged so far.
    """
    name = PARAMETERS.get(parameter)
    if name not in ("reduced_volume", "w"):
        raise InputError(f"unknown continuation parameter {parameter!r}")
    if not (isinstance(max_points, int) and max_points >= 2):
        raise InputError(f"max_points must be an integer >= 2, got {max_points!r}")
    points, folds = [], []
    try:
        return _arclength(scene, name, start, stop, ds, guess, amplitude, comm, max_points,
                          min_ds, max_ds, bounds, progress, points, folds)
    except KeyboardInterrupt:
        raise Interrupted(Branch(parameter=name, completed=False, folds=folds,
                                 points=[p for p in points if p.converged])) from None


def _arclength(scene, name, start, stop, ds, guess, amplitude, comm, max_points, min_ds,
               max_ds, bounds, progress, points, folds):
    """The loop of arclength; points and folds fill up as they are found."""
    if not (ds > 0 and math.isfinite(ds)):
        raise InputError(f"ds must be a positive number, got {ds!r}")
    min_ds, max_ds = min_ds or ds / 256, max_ds or 4 * ds
    sign = 1.0 if stop >= start else -1.0
    first = scene.with_(**{name: start})
    terms = set(ShapeSolver.terms_of(first)) | set(ShapeSolver.terms_of(scene.with_(**{name: stop})))
    solver = ShapeSolver(first, comm, terms=[t for t in ALL_TERMS if t in terms])
    R2 = first.radius**2
    unit = (lambda v: v) if name == "reduced_volume" else (lambda v: v * R2)  # noqa: E731
    value = (lambda res: res.reduced_volume) if name == "reduced_volume" else \
        (lambda res: res.w)  # noqa: E731

    # two points by natural continuation
    res = solve(first, guess, amplitude, comm, solver)
    if not res.converged:
        return Branch(parameter=name, completed=False, points=[res])
    points.append(res)
    X0 = solver.state(lam=unit(start))
    h = sign * ds
    try:
        second = first.with_(**{name: start + h})
    except InputError as e:
        raise InputError(f"ds {ds!r}: the first step, to {name} = {start + h:.6g}, leaves the "
                         f"admissible range ({e})") from None
    solver.set_parameters(second)
    res = result_of(solver, *solver.solve())
    if not res.converged:
        return Branch(parameter=name, completed=False, points=points + [res])
    points.append(res)
    X1 = solver.state(lam=unit(start + h))
    # arclength in the solver's weighted norm, scaled so that step is in the parameter's
    # units at the start
    d01 = X1.copy()
    d01.axpy(-1.0, X0)
    per_unit = math.sqrt(solver.arc_dot(d01, d01)) / ds
    if not (per_unit > 0 and math.isfinite(per_unit)):
        raise InputError(f"ds {ds!r} is too small: the first step does not move the solution")
    sampled = [value(p) for p in points]
    step = ds
    lo, hi = bounds if bounds is not None else sorted((start, stop))
    completed = False
    while len(points) < max_points:
        t = X1.copy()
        t.axpy(-1.0, X0)
        t.scale(1.0 / math.sqrt(solver.arc_dot(t, t)))
        pred = X1.copy()
        pred.axpy(step * per_unit, t)
        solver.set_arclength(name, t, pred)
        solver.set_state(pred)
        converged, reason, its, seconds = solver.solve()
        if converged:
            # a corrector that wandered far from the predictor may have jumped branches:
            # take it as a failed step
            jump = solver.state()
            jump.axpy(-1.0, X1)
            if its > 10 or math.sqrt(solver.arc_dot(jump, jump)) > 2 * step * per_unit:
                converged, reason = False, f"corrector left the step ({its} its)"
        if not converged:
            solver.set_arclength(None, None, None)
            step /= 2
            if step < min_ds:
                solver.set_state(X1)
                points[-1].notes.append(f"arclength continuation stopped: no solution within "
                                        f"{2 * step:.3g} of this point ({reason})")
                break
            continue
        X2 = solver.state()
        res = result_of(solver, converged, reason, its, seconds)  # checked as posed
        solver.set_arclength(None, None, None)
        if res.crosses_axis:
            return _pinched(name, points, res, folds)
        v0, v1, v2 = sampled[-2], sampled[-1], value(res)
        if (v1 - v0) * (v2 - v1) < 0:  # the parameter turned back
            fold = locate_fold(solver, name, [X0, X1, X2], [v0, v1, v2], value)
            if fold is None:  # the refinement failed: the sampled extreme, said so
                folds.append({"index": len(points) - 1, name: v1, "located": False,
                              "note": f"fold: the branch turns near {name} = {v1:.6g} "
                                      f"(the sampled point; locating it failed)"})
            else:
                at, fres = fold
                k = len(points) - 1 + (at > 1)  # the fold lies between the samples
                points.insert(k, fres)
                folds.append({"index": k, name: value(fres), "located": True,
                              "note": f"fold: the branch turns at {name} = "
                                      f"{value(fres):.8g}"})
            solver.set_state(X2)
        reached = (v2 - stop) * sign >= 0 and (v2 - v1) * sign > 0
        if reached or not (lo - 1e-12 <= v2 <= hi + 1e-12):
            if reached:
                solver.set_state(X1)  # the last point on stop, by natural continuation
                solver.set_parameters(first.with_(**{name: stop}))
                end = result_of(solver, *solver.solve())
                points.append(end)
                completed = end.converged
            else:
                points[-1].notes.append(
                    f"arclength continuation stopped: the branch left [{lo:.6g}, {hi:.6g}] at "
                    f"{name} = {v2:.6g} (past a fold it runs back), so --to was not reached")
            break
        points.append(res)
        sampled.append(v2)
        if progress:
            progress(len(points), max_points, res)
        X0, X1 = X1, X2
        step = min(max_ds, step * 1.5) if its <= 4 else step
    return Branch(parameter=name, completed=completed, points=points, folds=folds)


def _quadratic_extremum(x, y):
    """The vertex (x*, y*) of the parabola through three points (x, y), or None."""
    c2, c1, c0 = np.polyfit(np.asarray(x) - x[1], y, 2)
    if not (c2 != 0 and math.isfinite(c2)):
        return None
    xs = -c1 / (2 * c2)
    return x[1] + xs, c0 + c1 * xs + c2 * xs**2


def locate_fold(solver, name, states, values, value, refinements=(8.0, 64.0)):
    """The fold between three arclength points whose parameter turns back.

    The branch near the fold is parameterised by sigma = <t, X - X_a>, t the unit chord
    from the first to the last point (transversal to the branch there), and the
    parameter v(sigma) is smooth with its extremum at the fold. The vertex of the
    parabola through the three samples is refined by solves of the arclength system
    <t, X - (X_a + sigma t)> = 0 at sigma* and sigma* +- delta (delta = the samples'
    spread / 8, then / 64): the error of the vertex falls as delta^4, so the fold is
    located to round-off of the parameter, whatever the step size. Returns (where, Result)
    with where in {1, 2} (before or after the middle sample), or None if a solve failed.
    """
    Xa = states[0]
    t = states[2].copy()
    t.axpy(-1.0, Xa)
    t.scale(1.0 / math.sqrt(solver.arc_dot(t, t)))
    sig = [solver.arc_dot(t, X, Xa) for X in states]
    if not sig[0] < sig[1] < sig[2]:
        return None
    est = _quadratic_extremum(sig, values)
    spread = sig[2] - sig[0]

    def at(sigma):
        pred = Xa.copy()
        pred.axpy(sigma, t)
        near = min(range(3), key=lambda i: abs(sig[i] - sigma))
        solver.set_state(states[near])
        solver.set_arclength(name, t, pred)
        try:
            ok, reason, its, seconds = solver.solve()
            res = result_of(solver, ok, reason, its, seconds) if ok else None
        finally:
            solver.set_arclength(None, None, None)
        return res if res is not None and res.converged else None

    for div in refinements:
        if est is None or not sig[0] < est[0] < sig[2]:
            return None
        d = spread / div
        trial = [at(est[0] + k * d) for k in (-1, 0, 1)]
        if any(r is None for r in trial):
            return None
        est = _quadratic_extremum([est[0] - d, est[0], est[0] + d], [value(r) for r in trial])
    if est is None or not sig[0] < est[0] < sig[2]:
        return None
    fres = at(est[0])
    if fres is None:
        return None
    fres.notes.append(f"the fold of the branch, located (sigma = {est[0]:.6g} along the "
                      f"chord; parabola vertex {name} = {est[1]:.10g})")
    return (1 if est[0] < sig[1] else 2), fres


def points_at(scene: Scene, targets, start=0.95, guess="oblate", amplitude=0.1,
              comm=MPI.COMM_WORLD):
    """The branch through `start` at the reduced volumes `targets` (in their order).

    Continuation runs from start down through the targets below it and up through
    those above it. Returns (completed, results), results[i] at targets[i] or None
    where a branch stopped before reaching it.
    """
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


def save_json(obj, path, comm=MPI.COMM_WORLD):
    """Write a Result or Branch as JSON (rank 0 writes, atomically: fenics_membrane/output.py).

    Non-finite numbers (a diverged iterate) are written as null, which load reads back
    as NaN; an OutputError is raised on every rank if the file cannot be written.
    """
    output.write_json(path, obj.as_dict() if comm.rank == 0 else None, comm)


CSV_COLUMNS = ("reduced_volume", "w", "p0", "p_ext", "length", "area", "volume",
               "bending_energy", "effective_energy", "moment_of_inertia", "angular_momentum",
               "rho", "c_kappa", "c0",
               "converged", "reason", "newton_iterations", "closure_residual",
               "self_intersecting", "crosses_axis", "cells", "degree", "ranks", "solve_seconds")


STABILITY_COLUMNS = ("stable_fixed_w", "stable_fixed_J")  # empty without --stability


def save_csv(results, path, comm=MPI.COMM_WORLD):
    """One row per Result (a Branch's points, or a list), the scalar fields as columns
    (written atomically by rank 0)."""
    import csv
    import io
    points = results.points if isinstance(results, Branch) else list(results)
    text = None
    if comm.rank == 0:
        buf = io.StringIO()
        out = csv.writer(buf)
        out.writerow(CSV_COLUMNS + ("min_neck_radius",) + STABILITY_COLUMNS)
        for p in points:
            neck = min((n["r"] for n in p.necks), default="")
            stab = [p.stability[k] if p.stability else "" for k in STABILITY_COLUMNS]
            out.writerow([getattr(p, k) for k in CSV_COLUMNS] + [neck] + stab)
        text = buf.getvalue()
    output.write_text(path, text, comm)


_NUMBERS = {k for k, f in Result.__dataclass_fields__.items() if f.type in (float, "float")}


def _nan_for_null(d):
    """null numbers (save_json writes NaN and inf so) back to NaN."""
    if isinstance(d, dict) and "points" in d and isinstance(d["points"], list):
        return dict(d, points=[_nan_for_null(p) for p in d["points"]])
    if isinstance(d, dict) and "converged" in d:
        d = {k: (math.nan if v is None and k in _NUMBERS else v) for k, v in d.items()}
        if isinstance(d.get("profile"), dict):
            d["profile"] = {k: [math.nan if x is None else x for x in v] if isinstance(v, list)
                            else v for k, v in d["profile"].items()}
    return d


def load(path):
    """A Result or a Branch from a solve or branch JSON file."""
    try:
        with open(path) as f:
            d = _nan_for_null(json.load(f))
        if "points" in d:
            return Branch(parameter=d["parameter"], completed=d["completed"],
                          points=[Result.from_dict(p) for p in d["points"]],
                          folds=d.get("folds", []))
        return Result.from_dict(d)
    except KeyError as e:
        raise InputError(f"cannot read {path}: not a solve or branch JSON (no {e})") from None
    except TypeError as e:
        raise InputError(f"cannot read {path}: not a solve or branch JSON ({e})") from None
    except (OSError, ValueError) as e:
        raise InputError(f"cannot read {path}: {e}") from None


def load_start(path):
    """A Result from a solve or branch JSON file: the last converged point of a branch.

    The start must be usable: a converged result whose profile {s, psi, kappa, r} holds
    at least three finite samples with s increasing from 0 to L > 0, and finite reals.
    """
    try:
        obj = load(path)
    except InputError as e:
        raise InputError(f"--start: {e}") from None
    if isinstance(obj, Branch):
        pts = [p for p in obj.points if p.converged]
        if not pts:
            raise InputError(f"--start {path}: the branch has no converged point")
        obj = pts[-1]
    why = start_problem(obj)
    if why:
        raise InputError(f"--start {path}: {why}")
    return obj


def start_problem(res):
    """None if res can start a solve, else what is wrong with it."""
    prof = res.profile or {}
    try:
        arrays = {k: np.asarray(prof[k], dtype=float) for k in ("s", "psi", "kappa", "r")}
    except (KeyError, TypeError, ValueError) as e:
        return f"its profile is incomplete or not numbers ({e})"
    n = {len(a) if a.ndim == 1 else -1 for a in arrays.values()}
    if len(n) != 1 or min(n) < 3:
        return "its profile needs s, psi, kappa, r of one length, at least 3 samples"
    if not all(np.isfinite(a).all() for a in arrays.values()):
        return "its profile holds non-finite values (NaN or inf)"
    s = arrays["s"]
    reals = [res.length, res.p0, res.p_ext, res.w, res.area]
    if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in reals):
        return "its length, p0, p_ext, w or area is not a finite number"
    if not (res.length > 0 and res.area > 0):
        return f"its length {res.length!r} and area {res.area!r} must be positive"
    if abs(s[0]) > 1e-12 * res.length or not (np.diff(s) > 0).all() \
            or abs(s[-1] - res.length) > 1e-8 * res.length:
        return "its arc length s must increase from 0 to the length L"
    return None

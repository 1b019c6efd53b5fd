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

from . import classify, diagnostics, guesses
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
    if converged and not abs(closure) < CLOSURE_TOL:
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
        reduced_volume=3 * volume / (4 * math.pi * (area / (4 * math.pi)) ** 1.5),
        area=area, volume=volume, w=reals["w"], rho=s.rho, c_kappa=s.c_kappa,
        bending_energy=energy, moment_of_inertia=inertia,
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
        return guess.guess()
    if isinstance(guess, dict):
        return guess
    return guesses.make(guess, scene, amplitude)


CHECKED = ("p0", "p_ext", "length", "bending_energy")


def solve(scene: Scene, guess="oblate", amplitude=0.1, comm=MPI.COMM_WORLD, solver=None,
          check=False):
    """Solve one scene from a guess ('oblate', 'prolate', 'sphere-s2', a Result or a dict).

    check: solve again on twice the cells, started from this solution, and report
    |value - value on 2N| for p0, p_ext, L and H as error_estimate (the error of this
    result when the mesh is in the asymptotic range: the rates are h^(2k)).
    """
    res = _solve(scene, guess, amplitude, comm, solver)
    if check and res.converged:
        fine = _solve(scene.with_(cells=2 * scene.cells), res, amplitude, comm, None)
        if fine.converged:
            res.error_estimate = {k: abs(getattr(res, k) - getattr(fine, k)) for k in CHECKED}
        else:
            res.notes.append(f"error check: the solve on {2 * scene.cells} cells did not "
                             f"converge ({fine.reason})")
    return res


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
    rotating = scene.w != 0 if scene.angular_momentum is None else scene.angular_momentum != 0
    solver.set_guess(dict(g, p0=p0, p_ext=-2 * p0 / R, w=0.0))
    if rotating:
        note = ("Vhat = 1 allows only the sphere, and a rotating sphere is not an "
                "equilibrium: no solution (take Vhat < 1)")
        return result_of(solver, False, "NO_EQUILIBRIUM_AT_VHAT_1", 0, 0.0, [note])
    note = ("Vhat = 1: the sphere; p0 and p_ext are fixed only up to p_ext = -2 p0 / R, "
            "reported is p0 = 6 c_kappa / R^2, the limit of the oblate and prolate branches")
    return result_of(solver, True, "SPHERE_AT_VHAT_1", 0, 0.0, [note])


def branch(scene: Scene, parameter, start, stop, step, guess="oblate", amplitude=0.1,
           comm=MPI.COMM_WORLD, min_step=None, values=None, progress=None):
    """Natural-parameter continuation of `parameter` from start to stop.

    Every point start + i * step (and stop itself) is solved from the previous
    solution; a failed step is halved until it falls below min_step (default
    step / 64), then the branch stops with completed = False. `values` replaces
    the uniform grid by a given list. progress(i, n, result) is called per point.
    """
    if parameter not in PARAMETERS:
        raise InputError(f"unknown continuation parameter {parameter!r}")
    name = PARAMETERS[parameter]
    if values is None:
        if not (step > 0 and math.isfinite(step)):
            raise InputError(f"step must be a positive number, got {step!r}")
        n = int(math.floor(abs(stop - start) / step + 1e-9))
        sign = 1.0 if stop >= start else -1.0
        values = [start + sign * i * step for i in range(n + 1)]
        if abs(values[-1] - stop) > 1e-12 * max(1.0, abs(stop)):
            values.append(stop)
        values[-1] = stop
    min_step = min_step if min_step is not None else (step or abs(values[-1] - values[0])) / 64

    first = scene.with_(**{name: values[0]})
    terms = set()
    for v in values:
        terms |= set(ShapeSolver.terms_of(scene.with_(**{name: v})))
    solver = ShapeSolver(first, comm, terms=[t for t in ALL_TERMS if t in terms])
    points = []
    res = solve(first, guess, amplitude, comm, solver)
    if progress:
        progress(0, len(values), res)
    if not res.converged:
        return Branch(parameter=name, completed=False, points=[res])
    points.append(res)
    current, state = values[0], solver.state()
    for i, target in enumerate(values[1:], 1):
        h = target - current
        while True:
            trial = current + h
            solver.set_state(state)
            solver.set_parameters(scene.with_(**{name: trial}))
            res = result_of(solver, *solver.solve())
            if res.converged and res.crosses_axis:
                return _pinched(name, points, res)
            if res.converged:
                points.append(res)
                current, state = trial, solver.state()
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
    """
    name = PARAMETERS.get(parameter)
    if name not in ("reduced_volume", "w"):
        raise InputError(f"unknown continuation parameter {parameter!r}")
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
    points, folds = [], []
    res = solve(first, guess, amplitude, comm, solver)
    if not res.converged:
        return Branch(parameter=name, completed=False, points=[res])
    points.append(res)
    X0 = solver.state(lam=unit(start))
    h = sign * ds
    second = first.with_(**{name: start + h})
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
        solver.set_arclength(None, None, None)
        res = result_of(solver, converged, reason, its, seconds)
        if res.crosses_axis:
            return _pinched(name, points, res, folds)
        v1, v2 = value(points[-1]), value(res)
        if (v1 - value(points[-2])) * (v2 - v1) < 0:  # the parameter turned back
            folds.append({"index": len(points) - 1, name: v1,
                          "note": f"fold: the branch turns at {name} = {v1:.6g}"})
        reached = (v2 - stop) * sign >= 0 and (v2 - v1) * sign > 0
        if reached or not (lo - 1e-12 <= v2 <= hi + 1e-12):
            if reached:
                solver.set_state(X1)  # the last point on stop, by natural continuation
                solver.set_parameters(first.with_(**{name: stop}))
                end = result_of(solver, *solver.solve())
                points.append(end)
                completed = end.converged
            break
        points.append(res)
        if progress:
            progress(len(points), max_points, res)
        X0, X1 = X1, X2
        step = min(max_ds, step * 1.5) if its <= 4 else step
    return Branch(parameter=name, completed=completed, points=points, folds=folds)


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
            if p.converged:
                found[round(p.reduced_volume, 9)] = p
    return completed, [found.get(round(v, 9)) for v in targets]


def save_json(obj, path, comm=MPI.COMM_WORLD):
    """Write a Result or Branch as JSON (rank 0 writes)."""
    if comm.rank == 0:
        with open(path, "w") as f:
            json.dump(obj.as_dict(), f)
    comm.Barrier()


CSV_COLUMNS = ("reduced_volume", "w", "p0", "p_ext", "length", "area", "volume",
               "bending_energy", "effective_energy", "moment_of_inertia", "angular_momentum",
               "rho", "c_kappa",
               "converged", "reason", "newton_iterations", "closure_residual",
               "self_intersecting", "crosses_axis", "cells", "degree", "ranks", "solve_seconds")


STABILITY_COLUMNS = ("stable_fixed_w", "stable_fixed_J")  # empty without --stability


def save_csv(results, path, comm=MPI.COMM_WORLD):
    """One row per Result (a Branch's points, or a list), the scalar fields as columns."""
    import csv
    points = results.points if isinstance(results, Branch) else list(results)
    if comm.rank == 0:
        with open(path, "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(CSV_COLUMNS + ("min_neck_radius",) + STABILITY_COLUMNS)
            for p in points:
                neck = min((n["r"] for n in p.necks), default="")
                stab = [p.stability[k] if p.stability else "" for k in STABILITY_COLUMNS]
                out.writerow([getattr(p, k) for k in CSV_COLUMNS] + [neck] + stab)
    comm.Barrier()


def load(path):
    """A Result or a Branch from a solve or branch JSON file."""
    try:
        with open(path) as f:
            d = json.load(f)
        if "points" in d:
            return Branch(parameter=d["parameter"], completed=d["completed"],
                          points=[Result.from_dict(p) for p in d["points"]],
                          folds=d.get("folds", []))
        return Result.from_dict(d)
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise InputError(f"cannot read {path}: {e}") from None


def load_start(path):
    """A Result from a solve or branch JSON file: the last converged point of a branch."""
    try:
        obj = load(path)
    except InputError as e:
        raise InputError(f"--start: {e}") from None
    if isinstance(obj, Branch):
        pts = [p for p in obj.points if p.converged]
        if not pts:
            raise InputError(f"--start {path}: the branch has no converged point")
        return pts[-1]
    return obj

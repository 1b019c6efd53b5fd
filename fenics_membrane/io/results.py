"""Results and their files: Result (one solve), Branch (a branch), and all JSON and CSV I/O.

Every JSON file this project writes goes through write_json here: an object with
"schema" (SCHEMA, the format's version) and "kind" ("solve", "branch", "solutions",
"sweep") beside its content. load reads this format and the previous one (no "schema":
version 1, which had the same fields); a file of a newer schema is refused with a clear
message. Keys this version does not know are kept, in Result.extra or Branch.extra, and
written back, never silently dropped.
"""

import json
import math
import os
from dataclasses import MISSING, asdict, dataclass, field

import numpy as np
from mpi4py import MPI

from ..geometry import classify, diagnostics, guesses
from . import output
from ..core.scene import InputError

SCHEMA = 2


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
    # (fenics_membrane/algorithms/stability.py: attach), the second variation's indices per mode
    inertia: dict = None
    stability: dict = None
    c0: float = 0.0  # the spontaneous curvature (bending_energy is c_kappa/2 int (kappa - c0)^2 dA)
    # the vesicle model (scene.Scene.model): "SC", "BC" or "ADE"; energy is the model's
    # (ADE: bending_energy plus the penalty); reduced_area_difference is the solution's
    # M / (8 pi R), M = int kappa dA; BC and ADE: the prescribed (reference) value, the
    # multiplier mu of M (dE/dM0, scene units) and in ADE alpha
    model: str = "SC"
    energy: "float | None" = None  # null stays None (files without it)
    reduced_area_difference: "float | None" = None  # null stays None (files without it)
    reference_area_difference: "float | None" = None  # null stays None
    area_difference_multiplier: "float | None" = None  # null stays None
    alpha: "float | None" = None  # null stays None
    # the shape's class (fenics_membrane/geometry/classify.py), serialised as "class"
    klass: str = None
    # a small problem on several ranks (core.ranks.SERIAL_BELOW): solved on rank 0 alone and
    # shared with the others; ranks counts them all
    serial: bool = False
    # keys of a loaded file that this version does not know, written back as they were
    extra: dict = field(default_factory=dict)

    @property
    def embedded(self):
        """Whether the shape is a membrane: its profile neither crosses the axis nor
        intersects itself (a solution of the equations either way)."""
        return not (self.self_intersecting or self.crosses_axis)

    def summary(self):
        state = "converged" if self.converged else "NOT CONVERGED"
        return (f"{state} ({self.reason}, {self.newton_iterations} its): Vhat={self.reduced_volume:.6g} "
                f"w={self.w:.10g} p0={self.p0:.10g} p_ext={self.p_ext:.10g} L={self.length:.10g} "
                f"H={self.bending_energy:.8g} closure={self.closure_residual:.1e} "
                + (f"{self.model}: mu={self.area_difference_multiplier:.10g} "
                   f"Da={self.reduced_area_difference:.10g} E={self.energy:.10g} "
                   if self.model in ("BC", "ADE") else "")
                + (f"err(p0)~{self.error_estimate['p0']:.1e} err(p_ext)~"
                   f"{self.error_estimate['p_ext']:.1e} " if self.error_estimate else "") +
                f"[P{self.degree}, {self.cells} cells, {self.ranks} rank(s)"
                f"{', serial' if self.serial else ''}, {self.solve_seconds:.3f} s]")

    def as_dict(self):
        d = asdict(self)
        d["class"] = d.pop("klass")
        extra = d.pop("extra")
        return dict(extra, **d)

    def guess(self):
        """This solution as an initial guess for another mesh, degree or parameter."""
        g = guesses.from_profile(self.profile, self.length, self.p0, self.p_ext, self.w)
        if self.area_difference_multiplier is not None:
            g["mu"] = self.area_difference_multiplier
        return g

    @classmethod
    def from_dict(cls, d):
        d = dict(d)
        d["klass"] = d.pop("class", None)
        known = {k: d.pop(k) for k in list(d) if k in cls.__dataclass_fields__ and k != "extra"}
        d.pop("schema", None)
        d.pop("kind", None)
        return cls(**known, extra=d)


@dataclass
class Branch(_JSONFile):
    """A branch: its points in parameter order and whether it reached its target."""

    _instead = "one solve, not a branch (use Result.load)"

    parameter: str
    completed: bool
    points: list
    folds: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)  # unknown keys of a loaded file, kept

    def as_dict(self):
        return dict(self.extra, parameter=self.parameter, completed=self.completed,
                    folds=self.folds, points=[p.as_dict() for p in self.points])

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
# ... and each constraint the scene fixes (area, volume, area difference, angular momentum,
# the turning angle) holds to this relative to its own size, whatever the residual's scale
CONSTRAINT_RTOL = 1e-9


def own_tolerance(solver):
    """The solver's own absolute tolerance of the residual norm at its current state,
    as ShapeSolver.solve sets it by default (not what -snes_atol may say)."""
    return max(solver.residual_tolerances())


def own_checks(solver):
    """None if the current state solves the discrete problem, else why not.

    The residual (field equations, strong conditions, and the turning, area, volume
    and rotation constraints as posed) is evaluated afresh; its norm must be within
    RESIDUAL_FACTOR of own_tolerance, so that -snes_rtol 0.5, -snes_stol 1,
    -snes_type ksponly or -snes_atol 1e10 cannot make a result converged; and the
    constraints must hold to CONSTRAINT_RTOL on their own scale (the residual's terms grow
    as c0^2, p0 and w^2, so a small residual need not mean a met area or volume).
    """
    X = solver.state()
    F = X.duplicate()
    solver.residual(X, F)
    solver.set_state(X)
    norm, tol = F.norm(), own_tolerance(solver)
    if math.isfinite(norm) and norm <= RESIDUAL_FACTOR * tol:
        off = {k: e for k, e in solver.constraint_errors().items()
               if not e <= CONSTRAINT_RTOL}
        if not off:
            return None
        return ("the constraints are not met on their own scale (relative errors: "
                + ", ".join(f"{k} {e:.2g}" for k, e in off.items())
                + f"; at most {CONSTRAINT_RTOL:g}): not a solution, whatever SNES reported")
    g = solver.constraint_values()
    return (f"the residual norm {norm:.3g} exceeds {RESIDUAL_FACTOR:g} x the solver's "
            f"tolerance {tol:.3g} (constraints: turning {g[0]:.2g}, area {g[1]:.2g}, "
            f"volume {g[2]:.2g}): not a solution, whatever SNES reported")


def result_of(solver, converged: bool, reason: str, its: int, seconds: float,
              notes=()) -> "Result":
    """Collect a Result from the solver's current state, with its shape diagnostics."""
    s = solver.scene
    area, volume = solver.area_volume()
    prof = solver.profile()
    reals = solver.reals
    inertia = solver.moment_of_inertia()
    energy = solver.bending_energy()
    M = solver.area_difference()
    total = solver.energy(M)
    fixed = ["area", "reduced_volume" if s.p_ext is None else "p_ext",
             "w" if s.angular_momentum is None else "angular_momentum"]
    shape = diagnostics.shape_report(prof, s.radius)
    closure = solver.closure_residual()
    from ..geometry.inertia import principal_moments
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
        effective_energy=total - reals["w"] ** 2 / 2 * inertia,
        model=s.model, energy=total,
        reduced_area_difference=M / (8 * math.pi * math.sqrt(area / (4 * math.pi)))
        if area > 0 else math.nan,
        reference_area_difference=s.reduced_area_difference, alpha=s.alpha,
        area_difference_multiplier=reals.get("mu") if s.model != "SC" else None,
        closure_residual=closure,
        cells=s.cells, degree=s.degree, ranks=solver.ranks_comm.size,
        serial=solver.serial, solve_seconds=seconds,
        terms=list(solver.terms), inertia=moments,
        profile={k: prof[k].tolist() for k in ("s", "r", "z", "psi", "kappa")},
        klass=classify.shape_class(prof, vhat, s.radius)[0])



def rescaled(res, area):
    """res carried to another area by the scaling remark (docs/formulation.md): lengths by
    k = sqrt(area / res.area), kappa by 1/k, p0 by 1/k^2, p_ext by 1/k^3, w by 1/k^2."""
    if not (res.area > 0 and math.isfinite(res.area)) or abs(area / res.area - 1) < 1e-12:
        return res
    k = math.sqrt(area / res.area)
    prof = dict(res.profile)
    for key in ("s", "r", "z"):
        prof[key] = [k * v for v in prof.get(key, [])]
    prof["kappa"] = [v / k for v in prof.get("kappa", [])]
    mu = res.area_difference_multiplier
    out = Result.from_dict(dict(res.as_dict(), profile=prof, area=area, length=k * res.length,
                                p0=res.p0 / k**2, p_ext=res.p_ext / k**3, w=res.w / k**2,
                                c0=res.c0 / k, area_difference_multiplier=None if mu is None
                                else mu / k))
    out.notes = list(res.notes) + [f"rescaled from area {res.area:.6g} to {area:.6g}"]
    return out



def write_json(path: str, kind: str, content, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """The one JSON writer: {"schema": SCHEMA, "kind": kind, **content}, content a dict
    or a callable returning one (evaluated on rank 0 only), written by rank 0 atomically
    (fenics_membrane/io/output.py). Non-finite numbers (a diverged iterate) are written as
    null, which load reads back as NaN; an OutputError is raised on every rank if the file
    cannot be written."""
    data = None
    if comm.rank == 0:
        data = dict({"schema": SCHEMA, "kind": kind}, **(content() if callable(content) else content))
    output.write_json(path, data, comm)


def save_json(obj: "Result | Branch", path: str, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """Write a Result or Branch as JSON (see write_json)."""
    write_json(path, "branch" if isinstance(obj, Branch) else "solve", obj.as_dict, comm)


CSV_COLUMNS = ("reduced_volume", "w", "p0", "p_ext", "length", "area", "volume",
               "bending_energy", "effective_energy", "moment_of_inertia", "angular_momentum",
               "rho", "c_kappa", "c0", "model", "energy", "reduced_area_difference",
               "reference_area_difference", "alpha", "area_difference_multiplier",
               "converged", "reason", "newton_iterations", "closure_residual",
               "self_intersecting", "crosses_axis", "cells", "degree", "ranks", "solve_seconds")


STABILITY_COLUMNS = ("stable_fixed_w", "stable_fixed_J")  # empty without --stability


def save_csv(results: "Branch | list", path: str, comm: MPI.Comm = MPI.COMM_WORLD) -> None:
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
_REQUIRED = [k for k, f in Result.__dataclass_fields__.items()
             if f.default is MISSING and f.default_factory is MISSING]
# what each field of a solve must hold in a file: (test, what it is called)
_IS_NUMBER = (lambda v: isinstance(v, float) or (isinstance(v, int) and not isinstance(v, bool)
                                                 and abs(v) < 1e308), "a number")
_FIELD_TYPES = {float: _IS_NUMBER,
                int: (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
                bool: (lambda v: isinstance(v, bool), "true or false"),
                str: (lambda v: isinstance(v, str), "text"),
                list: (lambda v: isinstance(v, list), "a list"),
                dict: (lambda v: isinstance(v, dict), "an object")}
_FIELD_TYPES["float | None"] = _FIELD_TYPES[float]
_KINDS = ("solve", "branch")  # what load reads; the other kinds this project writes:
_OTHER_KINDS = ("sweep", "phase", "diagram", "solutions")


def _shown(value):
    """A value of a file as the file spells it (JSON), cut to 40 characters."""
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _field_problem(d):
    """None if the dict d of a file holds a solve (every field of its type, the profile's
    curves lists of numbers, the notes text), else what is wrong, in words."""
    missing = [k for k in _REQUIRED if k not in d]
    if missing:
        more = f" and {len(missing) - 4} more fields" if len(missing) > 4 else ""
        return f"no {', '.join(missing[:4])}{more}"
    for key, f in Result.__dataclass_fields__.items():
        name = "class" if key == "klass" else key
        if name not in d or key == "extra" or (d[name] is None and f.default is None):
            continue
        test, what = _FIELD_TYPES[f.type]
        if not test(d[name]):
            return (f"its {name} is {_shown(d[name])}, not {what}" if name != "profile" else
                    "its profile is incomplete or not numbers: not an object")
    for k, v in d.get("profile", {}).items():
        if k in ("s", "r", "z", "psi", "kappa") and not (
                isinstance(v, list) and all(_IS_NUMBER[0](x) for x in v)):
            return f"its profile is incomplete or not numbers: {k} is not a list of numbers"
    if not all(isinstance(n, str) for n in d.get("notes", [])):
        return "its notes are not all text"
    if not all(isinstance(n, dict) and _IS_NUMBER[0](n.get("r")) for n in d.get("necks", [])):
        return "its necks are not all objects with a number r"
    return None


def _content(d):
    """The Result or Branch a file's dict (without schema and kind) holds; TypeError saying
    what is wrong where it holds something else."""
    if "points" not in d:
        why = _field_problem(d)
        if why:
            raise TypeError(why)
        return Result.from_dict(d)
    d = dict(d)
    points = d.pop("points")
    for key, (test, what) in (("parameter", _FIELD_TYPES[str]), ("completed", _FIELD_TYPES[bool]),
                              ("folds", _FIELD_TYPES[list])):
        if key not in d and key != "folds":
            raise TypeError(f"no {key}")
        if key in d and not test(d[key]):
            raise TypeError(f"its {key} is {_shown(d[key])}, not {what}")
    if not isinstance(points, list):
        raise TypeError("its points are not a list")
    for i, p in enumerate(points):
        why = "not an object" if not isinstance(p, dict) else _field_problem(p)
        if why:
            raise TypeError(f"its point {i}: {why}")
    return Branch(parameter=d.pop("parameter"), completed=d.pop("completed"),
                  points=[Result.from_dict(p) for p in points], folds=d.pop("folds", []),
                  extra=d)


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


def load(path: str) -> "Result | Branch":
    """A Result or a Branch from a solve or branch JSON file, checked whole: its kind, and
    every field of every point of its type (TypeError's words in one InputError line)."""
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise InputError(f"path must be a file name, got {path!r:.80}")
    if os.path.exists(path) and not os.path.isfile(path):  # a pipe or /dev/zero never ends
        raise InputError(f"cannot read {path}: not a regular file")
    try:
        with open(path) as f:
            d = _nan_for_null(json.load(f))
        if not isinstance(d, dict):
            raise ValueError("not a JSON object")
        schema = d.pop("schema", 1)  # files without it are of the first format
        if isinstance(schema, bool) or not (isinstance(schema, int) and 1 <= schema <= SCHEMA):
            raise InputError(f"cannot read {path}: schema {_shown(schema)} is not one this "
                             f"version of fenics-membrane reads (1 to {SCHEMA}; a newer one: "
                             f"upgrade)")
        kind = d.pop("kind", None)  # files of the first format have none
        if kind in _OTHER_KINDS:
            raise InputError(f"cannot read {path}: it holds a {kind} JSON, not a solve or "
                             f"branch")
        if kind is not None and kind not in _KINDS:
            raise TypeError(f"its kind is {_shown(kind)}, not solve or branch")
        holds = "branch" if "points" in d else "solve"
        if kind is not None and kind != holds:
            raise TypeError(f"its kind is {kind} but it holds "
                            + ("a branch's points" if holds == "branch" else "no points"))
        return _content(d)
    except InputError:  # a ValueError, already saying which file
        raise
    except KeyError as e:
        raise InputError(f"cannot read {path}: not a solve or branch JSON (no {e})") from None
    except TypeError as e:
        raise InputError(f"cannot read {path}: not a solve or branch JSON ({e})") from None
    except (OSError, ValueError) as e:
        raise InputError(f"cannot read {path}: {e}") from None
    except RecursionError:  # nested too deep for json
        raise InputError(f"cannot read {path}: not a solve or branch JSON (nested too "
                         f"deep)") from None


def load_start(path: str) -> "Result":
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
    # the profile's own area (the trapezoid on its samples: within 25 % on 3 of them), so
    # that a profile mirrored to r < 0 or not of this area does not start a solve
    enclosed = 2 * math.pi * guesses._cumulative(arrays["r"], s)[-1]
    if not 0.5 * res.area < enclosed < 2 * res.area:
        return (f"its profile is not a surface of its area: 2 pi int r ds = {enclosed:.4g}, "
                f"its area {res.area:.4g} (r is the distance from the axis, r >= 0)")
    return None

"""Deflated continuation: the bifurcation diagram over one parameter, found without a start.

Farrell, Beentjes and Birkisson, "The computation of disconnected bifurcation diagrams"
(2016), as defcon does it: at the first value, deflation from the named guesses
(fenics_membrane/studies/discover.py: default_guesses) finds the solutions there; then at each
next value

1. every known branch is continued (Newton from its last point, problem.newton);
2. with all of these deflated, deflated Newton is run from every solution of the previous
   value, and from the guesses again every `search_every` values; each new solution
   starts a new branch.

The search is discover's (deflation.search); at the first value it is repeated, as in
discover, from the unstable m = 0 eigenmodes of the solutions found (DiscoverOptions' rounds).

A branch that cannot be continued (at a fold, or where a neck pinches off) is followed
from its last point by pseudo-arclength continuation (fenics_membrane/algorithms/continuation.py)
within the range: past a fold it turns, the fold is located, and the branch's other half
is followed back to the end of the range. Everything works through the
problem interface (fenics_membrane/core/problem.py) and Deflation; the same inner product
measures distances.
"""

import math

from mpi4py import MPI

from . import arguments, drivers
from ..algorithms import deflation
from . import discover
from ..core.scene import InputError
from ..io.results import result_of, write_json
from .options import DEFAULT_DISCOVER, DiscoverOptions

KIND = "diagram"


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a diagram (or a phase diagram, phase.py): .partial is what was computed
    so far, as the finished result is laid out and marked "completed": False."""

    def __init__(self, partial):
        super().__init__()
        self.partial = partial


def diagram(scene, parameter, values, starts=None, comm=MPI.COMM_WORLD, per_start=3,
            max_branches=24, search_every=0, progress=None, rounds=None, max_it=None,
            generic=False, passes=None, options=None):
    """Branches of solutions over values of `parameter` (any name drivers.branch takes).

    rounds: searches from the unstable m = 0 eigenmodes at the first value (None:
    options' rounds); max_it: the deflated Newton's iterations (None: deflation's 60).
    options: a DiscoverOptions (None: the defaults) for the search at the first value.
    The searches from the guesses and from the eigenmodes run plain Newton first (as
    discover does; options' plain_first), then deflated: deflated Newton alone from the
    guesses was chaotic (at rest over 0.6 .. 0.69, P4/32, the inner product scaled by
    1 + 1e-14 lost every stomatocyte in 4 of 5 tries). The searches from the previous
    solutions stay deflated only (plain Newton there is continuation).
    Most of a diagram's time is deflated Newton that finds nothing and runs to max_it.
    generic: at the first value, discover's whole search (discover.discover: its generic
    starts, bead chains, waves of psi, ..., plain Newton first, the eigenmode rounds)
    instead of the named guesses; so the diagram holds every solution discover finds
    there (tests/test_diagram.py), at discover's cost. passes: discover's passes there
    (discover.discover; None: all), only with generic.

    Returns {"parameter", "values", "branches": [{"points": [Result], "ended": why, "class",
    "embedded": whether its shapes are membranes (embedded)}], "folds": [...]} where a fold
    entry says between which values a branch ended (a branch that ended while a new one
    appeared nearby: the two halves of a fold).
    progress(value, n, res): after each new branch (res its first point) and after each
    value done (res None), on every rank alike (a caller's safe point may be a collective).
    Ctrl-C raises Interrupted, holding the branches so far, "completed": False and
    "reached": the last value done (None: not the first).
    """
    arguments.check(scene=scene, values=values, comm=comm, per_start=per_start,
                    max_branches=max_branches, search_every=search_every, generic=generic)
    arguments.optional(starts=starts, progress=progress, rounds=rounds, max_it=max_it)
    arguments.options(options, DiscoverOptions)
    name = drivers.parameter_name(parameter, scene)
    values = [float(v) for v in values]
    for v in values:
        scene.with_(**{name: v})  # validated up front (InputError)
    if passes is not None and not generic:
        raise InputError("passes are discover's, run only with generic")
    solver = drivers.problem_for(scene, name, values, comm)
    o = DEFAULT_DISCOVER if options is None else options
    engine = deflation.Deflation(solver, plain_snes=o.plain_snes)
    make = lambda *a, notes=(): result_of(solver, *a, notes=notes)  # noqa: E731
    # the named guesses at a value (spheroids of its reduced volume), or the given starts
    guesses = (lambda: list(starts)) if starts else \
        (lambda: discover.default_guesses(solver.scene, options=o))
    branches = []  # {"points": [Result], "state": X, "alive": bool, "ended": str}

    def search(value, froms, tag, fresh=False, plain=False):
        """deflation.search at name = value from froms; each new solution a new branch.
        fresh: deflate only what this search finds (as discover does: deflating the
        continued solutions first changes where Newton from a guess goes, and measured at
        rest it then missed the stomatocytes), and skip what the diagram already has."""
        def accept(res, X, label):
            if fresh:  # the search deflates its own engine; the diagram's learns it here
                if engine.is_known(X):
                    return False
                engine.add(X)
            res.notes.append(f"found at {name} = {value:.6g}")
            branches.append({"points": [res], "state": X, "alive": True, "ended": None,
                             "before": None})
            if progress:
                progress(value, len(branches), res)
            return True
        solver.set_parameter(name, value)
        return deflation.search(solver, deflation.Deflation(solver, plain_snes=o.plain_snes)
                                if fresh else engine,
                                froms, per_start, max_branches - len(branches), accept, tag,
                                max_it=60 if max_it is None else max_it,
                                plain=plain and o.plain_first, plain_max_it=o.plain_max_it)

    bounds = (min(values), max(values))
    folds, halves = [], []

    def note_folds(br, i, base):
        """Record br's folds for branch i (a fold both its halves reached is one fold, with
        both branches: "branches")."""
        for f in br.folds:
            same = [g for g in folds if g["located"] and f["located"]
                    and abs(g[name] - f[name]) <= 1e-7 * max(1.0, abs(f[name]))]
            if same:
                same[0]["branches"].append(i)
            else:
                folds.append(dict(f, branch=i, branches=[i], index=base + f["index"]))

    def sphere_at(value):
        """At Vhat = 1 the sphere is the only shape (drivers._sphere), its multipliers a
        family along which Newton and deflation would find ever new points: the diagram
        holds it once, as its own branch."""
        sc = solver.scene.with_(**{name: value})
        if not (sc.reduced_volume == 1 and sc.p_ext is None):
            return False
        res = drivers._sphere(solver, sc)
        if res.converged:
            branches.append({"points": [res], "state": solver.state(), "alive": False,
                             "ended": "the sphere (Vhat = 1)", "before": None})
        return True

    reached = None  # the last value done: every branch continued to it, its searches run

    def done(value):
        """A value done; the caller's safe point (progress with res None)."""
        nonlocal reached
        reached = value
        if progress:
            progress(value, len(branches), None)

    try:
        # at a first value of Vhat = 1 the sphere alone, and the search at the next value
        first = int(sphere_at(values[0]))
        if first < len(values):
            solver.set_parameter(name, values[first])
            if generic:
                _discovered(solver, name, values[first], starts, max_branches, engine, branches,
                            make, progress, passes, o)
            else:
                new = search(values[first], guesses(), "the guess", plain=True)
                # and from the unstable m = 0 modes of what it found
                for _ in range(o.rounds if rounds is None else rounds):
                    if not new:
                        break
                    more = discover.eigenmode_starts(
                        solver, [b["points"][0] for b in branches[-new:]], o.eigenmode_eps,
                        o.eigenmodes)
                    new = search(values[first], more, "the eigenmode start", plain=True)
        done(values[min(first, len(values) - 1)])
        from ..algorithms.stability import release
        for k, value in enumerate(values[first + 1:], first + 1):
            release(solver.comm)  # the last value's vectors and factorisations (collective)
            engine.known = []
            alive = [b for b in branches if b["alive"]]
            if sphere_at(value):  # the branches that reach Vhat = 1 end at the sphere
                for b in alive:
                    b["alive"], b["ended"] = False, f"reached the sphere at {name} = {value:.6g}"
                done(value)
                continue
            previous = [(f"branch {i}", b["state"]) for i, b in enumerate(branches) if b["alive"]]
            for i, b in enumerate(branches):
                if not b["alive"]:
                    continue
                solver.set_state(b["state"])
                solver.set_parameter(name, value)
                res = make(*solver.newton())
                X = solver.state()
                if res.converged and deflation.valid(res, solver.scene) and not engine.is_known(X) \
                        and not res.crosses_axis:
                    b["points"].append(res)
                    b["before"] = (b["state"], values[k - 1])
                    b["state"] = X
                    engine.add(X)
                else:
                    b["alive"] = False
                    b["ended"] = (f"not continued from {name} = {values[k - 1]:.6g} to {value:.6g}"
                                  f" ({_why_not_continued(res)})")
                    if not res.converged:  # a fold, or a stretch Newton cannot step over
                        br = _arclength_from(solver, name, b["state"], b["points"][-1],
                                             values[k - 1], value, bounds, make, b["before"])
                        if br is not None:
                            upto, other = _fold_halves(br)
                            note_folds(br, i, len(b["points"]) - 1)
                            b["points"].extend(upto)
                            b["ended"] += (f"; arclength from there: {len(br.points) - 1} points"
                                           + ("" if not br.folds else ", " + br.folds[0]["note"]))
                            if br.folds:
                                halves.append((i, other, br.folds[0][name]))
            n_before = len(branches)
            search(value, previous, "the previous solution of")
            if search_every and k % search_every == 0:
                solver.set_parameter(name, value)
                search(value, guesses(), "the guess", fresh=True, plain=True)
            for i in range(n_before, len(branches)):  # new here: from a fold just before?
                b = branches[i]
                # back toward the start of the range: a branch that appears mid-range comes
                # from a fold behind it (or was missed there); past the fold, its other half
                br = _arclength_from(solver, name, b["state"], b["points"][0], value, values[0],
                                     bounds, make)
                if br is not None and br.folds:
                    upto, other = _fold_halves(br)
                    note_folds(br, i, 0)
                    halves.append((i, other, br.folds[0][name]))
            done(value)
        for i, other, fold in halves:  # each fold's other half, on the grid, as its own branch
            _resample(solver, name, values, branches, i, other, fold)
    except KeyboardInterrupt:  # what is computed, as the result is laid out
        raise Interrupted(dict(_result(name, values, branches, folds), completed=False,
                               reached=reached)) from None
    return _result(name, values, branches, folds)


def _result(name, values, branches, folds):
    """The diagram's result from its branches (as diagram keeps them) and folds."""
    return {"parameter": name, "values": values,
            "branches": [{"points": b["points"], "ended": b["ended"],
                          "class": b["points"][0].klass, "embedded": embedded(b["points"])}
                         for b in branches],
            "folds": folds}


def _why_not_continued(res):
    """Why the solution a branch's Newton step reached does not continue it."""
    if not res.converged:
        return res.reason
    return "the shape there crosses the axis" if res.crosses_axis else "joined another branch"


def embedded(points):
    """Whether a branch is one of membranes: some point of it neither crosses the axis nor
    intersects itself (Result.embedded). A branch none of whose points is, such as a
    one-point shape through the axis that deflation found, holds solutions of the
    equations only; the diagram keeps it, marked "embedded": false."""
    return any(p.converged and p.embedded for p in points)


def _discovered(solver, name, value, starts, limit, engine, branches, make, progress,
                passes=None, options=None):
    """discover at name = value (on this solver's communicator), each solution it finds
    solved again on the diagram's solver (one Newton step from itself) as a new branch."""
    # discover's own search, limits included (40 solutions: those crossing the axis count
    # there, not here; 4 per start)
    found = discover.discover(solver.scene, starts, max_solutions=max(limit, 40),
                               comm=solver.comm, passes=passes, options=options)
    for res0 in found:
        if len(branches) >= limit:
            break
        if not deflation.valid(res0, solver.scene) or res0.crosses_axis:
            continue
        solver.set_parameter(name, value)
        solver.set_guess(res0.guess())
        res = make(*solver.newton())
        X = solver.state()
        if not res.converged or engine.is_known(X):
            continue
        engine.add(X)
        res.notes.extend(res0.notes + [f"found at {name} = {value:.6g}"])
        branches.append({"points": [res], "state": X, "alive": True, "ended": None,
                         "before": None})
        if progress:
            progress(value, len(branches), res)


def _arclength_from(solver, name, X, res, start, target, bounds, make, before=None):
    """Pseudo-arclength from the solution (X, res) at `start` toward target within bounds
    (continuation.arclength); returns its Branch, or None if it could not start."""
    from ..algorithms import continuation
    solver.set_state(X)
    solver.set_parameter(name, start)
    try:
        return continuation.arclength(solver, name, start, target, abs(target - start) / 4, res,
                                      make, max_points=200, bounds=bounds, before=before)
    except continuation.InputError:
        return None


def _fold_halves(br):
    """(points up to and with the first located fold, points after it) of an arclength
    Branch, or (all its converged points, []) without a fold."""
    pts = br.points
    for f in br.folds:
        if f["located"]:
            k = f["index"]
            return [p for p in pts[1:k + 1] if p.converged], [p for p in pts[k + 1:] if p.converged]
    return [p for p in pts[1:] if p.converged], []


def reach(solver, name, start, v, halvings=6):
    """The solution at name = v by natural continuation from the Result start: Newton at v,
    the step toward v halved on failure (at most `halvings` times); None if it fails."""
    current, h = getattr(start, name), v - getattr(start, name)
    for _ in range(halvings + 1):
        target = v if abs(current + h - v) < 1e-12 * max(1.0, abs(v)) else current + h
        solver.set_parameter(name, target)
        solver.set_guess(start.guess())
        res = result_of(solver, *solver.newton())
        if res.converged:
            if target == v:
                return res
            start, current, h = res, target, v - target
        else:
            h /= 2
    return None


def _resample(solver, name, values, branches, i, other, fold):
    """The other half of branch i's fold on the grid: the grid values on its side of the
    fold, nearest first, each solved by Newton from the nearest point of the half (its
    arclength points and those solved here), until one fails or joins a known branch."""
    if not other:
        return
    side = 1.0 if getattr(other[-1], name) > fold else -1.0
    grid = sorted((v for v in values if (v - fold) * side > 0), key=lambda v: abs(v - fold))
    points = []
    for v in grid:  # from the nearest point of the half, arclength's or solved here
        guess = min(other + points, key=lambda p: abs(getattr(p, name) - v))
        res = reach(solver, name, guess, v)
        if res is None or not deflation.valid(res, solver.scene) or res.crosses_axis:
            break
        res.notes.append(f"the other half of branch {i}'s fold, at {name} = {v:.6g}")
        if any(deflation.same_solution(res, q) for b in branches for q in b["points"]
               if abs(getattr(q, name) - v) < 1e-9):
            break  # it joined a branch the diagram has
        points.append(res)
    if points:
        points.sort(key=lambda p: values.index(next(v for v in values
                                                    if abs(getattr(p, name) - v) < 1e-9)))
        branches.append({"points": points, "state": None, "alive": False, "before": None,
                         "ended": f"the other half of branch {i}, past its fold"})


def on_branch(solver, points, value, name="reduced_volume", halvings=6):
    """The solution of a diagram branch (its points, in branch order) at a value of its
    parameter that need not be on the diagram's grid, or None.

    Natural continuation with step halving (reach) from the branch's point nearest
    value, then back from the result to that point: the solution reached counts only if
    the way back returns the point (same_solution), since a Newton step that jumped to
    another branch comes back along that other branch. A bare Newton from the nearest
    grid point is not enough where the branch moves fast (Fig. 7's sand watch near its
    pinch: p0 changes by 25 per unit Vhat)."""
    pts = [p for p in points if p.converged]
    if not pts:
        return None
    near = min(pts, key=lambda p: abs(getattr(p, name) - value))
    if abs(getattr(near, name) - value) <= 1e-12 * max(1.0, abs(value)):
        return near
    res = reach(solver, name, near, value, halvings)
    if res is None or res.crosses_axis:
        return None
    back = reach(solver, name, res, getattr(near, name), halvings)
    if back is None or not deflation.same_solution(back, near, rtol=1e-5):
        return None
    res.notes.append(f"on the branch: continued from its point at {name} = "
                     f"{getattr(near, name):.6g} and back")
    return res


def load_json(path):
    """A diagram written by save_json, its points Results again."""
    import json

    from ..io.results import SCHEMA, Result, _nan_for_null
    from ..core.scene import InputError
    try:
        with open(path) as f:
            d = json.load(f)
        if not isinstance(d, dict) or d.get("kind") != KIND:
            raise InputError(f"cannot read {path}: not a diagram JSON")
        if not (isinstance(d.get("schema"), int) and 1 <= d["schema"] <= SCHEMA):
            raise InputError(f"cannot read {path}: schema {d.get('schema')!r} is not one "
                             f"this version reads (up to {SCHEMA})")
        branches = [dict(b, points=[Result.from_dict(_nan_for_null(p)) for p in b["points"]])
                    for b in d["branches"]]
        return {"parameter": d["parameter"], "values": d["values"], "branches": branches,
                "folds": d.get("folds", []),
                # an interrupted diagram's mark (Interrupted), kept
                **{k: d[k] for k in ("completed", "reached") if k in d}}
    except InputError:
        raise
    except (KeyError, TypeError) as e:
        raise InputError(f"cannot read {path}: not a diagram JSON ({e!r})") from None
    except (OSError, ValueError) as e:
        raise InputError(f"cannot read {path}: {e}") from None


def as_dict(d):
    return dict(d, branches=[dict(b, points=[p.as_dict() for p in b["points"]])
                             for b in d["branches"]])


def save_json(d, path, comm=MPI.COMM_WORLD):
    write_json(path, KIND, lambda: as_dict(d), comm)


def plot(d, y="effective_energy", ax=None, stable="stable_fixed_J"):
    """The bifurcation diagram: y against the parameter, one colour per branch; solid where
    stable and dashed where not when the points carry stability (plotting.plot_branch)."""
    from ..io import plotting
    plt = plotting.pyplot()
    if ax is None:
        ax = plt.figure(figsize=(6.5, 4.5)).add_subplot()
    for i, b in enumerate(d["branches"]):
        plotting.plot_branch(b["points"], x=d["parameter"], ys=(y,), axes=[ax],
                             label=f"{i}: {b['class']}", stable=stable)
    ax.set_title(f"{len(d['branches'])} branches")
    return ax


def count(d, value, name=None):
    """The number of solutions the diagram holds at one of its values."""
    name = name or d["parameter"]
    return sum(1 for b in d["branches"] for p in b["points"]
               if math.isclose(getattr(p, name), value, rel_tol=0, abs_tol=1e-9))

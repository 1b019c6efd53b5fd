"""discover: the distinct solutions at one scene, by deflated Newton from generic starts
and the passes that make more starts (eigenmodes, rest, rotation, limit, fold).
"""

import math

from mpi4py import MPI

from ..io.results import Result
from . import drivers
from ..geometry import guesses, limit
from . import arguments
from ..core.scene import DISCOVER_PASSES, InputError, Scene, discover_passes
from ..core.solver import ShapeSolver
from ..algorithms.deflation import Deflation, Interrupted, search, same_solution
from .options import DEFAULT_DISCOVER, DiscoverOptions


def default_guesses(scene, generic=False, options=None):
    """Named starts, each a (name, guess) pair: spheroids, the sphere plus S2 of both
    signs, up-down asymmetric ones (S3, S2 + S3), S4; and with generic (discover's
    default) the families of guesses.py at the scene's area and reduced volume: bead
    chains of n bulbs and waves of the tangent angle, each with several starting
    tensions, the sand watches and the seeded rippled prolates (options: a
    DiscoverOptions, None: the defaults)."""
    o = DEFAULT_DISCOVER if options is None else options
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
    for n in o.chain_bulbs:
        for b in o.chain_stretch:
            family.append((f"chain of {n} bulbs, stretch {b:g}",
                           guesses.bead_chain(n, scene.reduced_volume, A, b)))
    for k in o.waves:
        for sign in (1, -1):
            family.append((f"{sign * k:+d} waves of psi", guesses.wave(k, sign, scene.reduced_volume, A)))
    R2 = scene.area / (4 * math.pi)
    for name, g in family:
        if g is None:
            continue
        for p0 in o.tensions:
            if p0 is None:
                out.append((name, g))
            else:
                out.append((f"{name}, p0 = {p0:g}",
                            guesses.with_multipliers(g, p0 * scene.c_kappa / R2, scene.w,
                                                     scene.rho)))
    for a in o.sand_watch:
        for extra in o.sand_watch_extra:
            rip = {2: a}
            rip.update(extra)
            g = guesses.at_reduced_volume(lambda x, rip=rip: guesses.ripple_psi(1.5 * x, rip),
                                          scene.reduced_volume, A)
            if g is None:
                continue
            name = "sand watch " + " + ".join(f"{v:g} w{k}" for k, v in rip.items())
            for p0 in o.sand_watch_tensions:
                out.append((name, g) if p0 is None else
                           (f"{name}, p0 = {p0:g}",
                            guesses.with_multipliers(g, p0 * scene.c_kappa / R2, scene.w,
                                                     scene.rho)))
    for count, modes, amplitude, seed in o.ripples:
        for i, (_, g) in enumerate(guesses.random_ripples(
                count, scene.reduced_volume, A, modes, amplitude, scene.c_kappa, scene.w,
                scene.rho, seed)):
            out.append((f"rippled prolate {i} (modes to {modes}, seed {seed})", g))
    return out


def discover(scene: Scene, starts=None, max_solutions=40, per_start=4, comm=MPI.COMM_WORLD,
             progress=None, passes=None, options=None):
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
    docs/discover.md); the limit pass is the only one to reach the scan's near-pinched
    p0 = 31.704 there.
    Returns the Results,
    each with a note naming its start (embedded or not: see self_intersecting and
    crosses_axis). options: a DiscoverOptions (None: the defaults), how the search runs.
    Ctrl-C raises Interrupted, holding the solutions found so far.
    """
    arguments.check(scene=scene, max_solutions=max_solutions, per_start=per_start, comm=comm)
    arguments.optional(starts=starts, progress=progress)
    arguments.options(options, DiscoverOptions)
    found = []
    try:
        passes = discover_passes(passes)
    except TypeError:  # not names at all
        raise InputError(f"passes must be names of {', '.join(DISCOVER_PASSES)} (or one "
                         f"comma-separated string), got {passes!r:.60}") from None
    except ValueError as e:  # an unknown name
        raise InputError(f"passes: {e}") from None
    options = DEFAULT_DISCOVER if options is None else options
    try:
        if comm.size == 1:
            return _discover(scene, starts, max_solutions, per_start, comm, progress, found,
                             passes, rotation_from=starts, options=options)
        return _spread(scene, starts, max_solutions, per_start, comm, progress, found, passes,
                       options)
    except KeyboardInterrupt:
        raise Interrupted(found) from None


def _spread(scene, starts, max_solutions, per_start, comm, progress, found, passes, options):
    """On several ranks, as sweep does: each rank runs deflation from its share of the
    starts on its own communicator (on this small 1D problem a solve on one rank is
    faster than on two: discover at Vhat = 0.85, w = 4 took 64 s on 2 ranks against 9 s
    serial), then the solutions are gathered in the order of the starts and those
    found on two ranks are kept once (same_solution)."""
    given = starts
    starts = list(starts or default_guesses(scene, generic=True, options=options))
    mine = [starts[i] for i in range(comm.rank, len(starts), comm.size)]
    # the rotation pass: this rank's share of the starts given, or of the generic ones at
    # the faster rotation (as serially)
    _discover(scene, mine, max_solutions, per_start, MPI.COMM_SELF,
              progress if comm.rank == 0 else None, found, passes,
              share=(comm.rank, comm.size), rotation_from=given, options=options)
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
        res = Result.from_dict(d)
        if not any(same_solution(res, other) for other in out):
            out.append(res)
    found[:] = out[:max_solutions]
    return found



def eigenmode_starts(solver, results, eps=DEFAULT_DISCOVER.eigenmode_eps,
                     modes=DEFAULT_DISCOVER.eigenmodes):
    """(label, guess) pairs: each result displaced along each of its `modes` lowest m = 0
    eigenmodes at fixed w where that mode is unstable (a negative eigenvalue): the
    directions in which the energy falls, where another solution of the same scene may
    lie."""
    from . import bifurcation
    from ..algorithms.stability import MIN_NODES, Stability, release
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


def followed(res, self_intersecting=False):
    """Whether the fold and rotation passes follow res: converged and embedded, or (with
    self_intersecting, DiscoverOptions' pass_self_intersecting) converged and only
    self-intersecting: through a neck pinch a branch of self-intersecting shapes runs on
    into embedded ones (at w = 9, Vhat = 0.48 the branch of the scan's p0 = 31.704 does so
    at Vhat = 0.382: docs/discover.md)."""
    if not res.converged or res.crosses_axis:
        return False
    return self_intersecting or not res.self_intersecting


def fold_starts(scene, results, window=None, comm=MPI.COMM_SELF, options=None):
    """(label, guess) pairs: each embedded result continued in Vhat (continuation.arclength,
    from the scene's Vhat toward Vhat + window and toward Vhat - window, within that
    window); where its branch turns at a fold and crosses the scene's Vhat again, the
    point of the branch nearest the crossing. Newton at the scene from it finds the fold's
    other half there: a solution of the scene joined to a known one through a fold (at
    w = 0, Vhat = 0.6 the three sand watches of p0 = 12.38, 13.79 and 16.41 are so joined,
    by the folds at Vhat = 0.589 and 0.620). window: None for options' fold_window."""
    o = DEFAULT_DISCOVER if options is None else options
    window = o.fold_window if window is None else window
    v0 = scene.reduced_volume
    if not window > 0 or scene.p_ext is not None or v0 >= 1:
        return []
    lo, hi = max(v0 - window, 1e-3), min(v0 + window, 1 - 1e-3)
    out = []
    for res in results:
        for br in _branches(scene, res, "reduced_volume", (hi, lo), window / o.fold_steps,
                            o.fold_max_points, (lo, hi), comm, o.pass_self_intersecting):
            located = [f["index"] for f in br.folds if f.get("located")]
            if located:
                out += [(f"{res.klass} p0={res.p0:.6g} through its fold at Vhat = "
                         f"{br.folds[0]['reduced_volume']:.6g}", near.guess())
                        for near in crossings(br, "reduced_volume", v0, after=located[0])]
    return out


def _branches(scene, res, name, stops, ds, max_points, bounds, comm, self_intersecting=False):
    """The branches of res in the scene parameter `name` (pseudo-arclength from the scene's
    value toward each of stops, within bounds) that could start; none if the passes do not
    follow res (followed)."""
    if not followed(res, self_intersecting):
        return
    for stop in stops:
        try:
            yield drivers.arclength(scene, name, getattr(scene, name), stop, ds, res, comm=comm,
                                max_points=max_points, bounds=bounds)
        except Exception:  # a branch that cannot start (InputError, a failed solve)
            continue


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
                    per_start=4, max_solutions=40, options=None):
    """(label, guess) pairs at the scene from scenes of faster rotation: discover's search
    (its starts, plain Newton then deflation, without its own passes) at w' = f w for each
    f of factors (None: options' rotation_factors), from `starts` (None: the
    generic ones at w'; share = (rank, size): this rank's share of them), and each embedded
    solution found there continued in w toward the scene's w and away from it (past a fold
    its branch comes back); where a branch crosses the scene's w, its point nearest there.
    Rotation opens the necks of the bead chains (at w = 4, Vhat = 0.48 the crinkled
    three-neck chains of p0 = 44.316 and 61.280 are one branch in w, folding at w = 15.21,
    whose necks are 0.085 R at w = 8, where the rippled starts find it, against 0.055 R
    at w = 4: docs/discover.md). Each is followed by pseudo-arclength in w in steps of
    rotation_ds times w', within [w / 2, rotation_reach times w']."""
    o = DEFAULT_DISCOVER if options is None else options
    factors = o.rotation_factors if factors is None else factors
    w0 = scene.w
    if not factors or not w0 > 0 or scene.angular_momentum is not None:
        return []
    out = []
    for f in factors:
        w1 = f * w0
        other = scene.with_(w=w1)
        mine = list(starts or default_guesses(other, generic=True, options=o))[share[0]::share[1]]
        bounds = (0.5 * w0, o.rotation_reach * w1)
        out += _carried_in_w(w0, other, mine, bounds, o.rotation_ds * w1, o.rotation_max_points,
                             bounds, f"at w = {w1:g}", comm, per_start, max_solutions, o)
    return out


def _carried_in_w(w0, other, starts, stops, ds, max_points, bounds, where, comm, per_start,
                  max_solutions, options):
    """(label, guess) pairs at w = w0 from another scene (the rotation and rest passes):
    discover's search there from starts (without its passes), each solution the passes
    follow continued in w toward each of stops (within bounds), and the point of each
    branch nearest where it crosses w0."""
    found = []
    _discover(other, starts, max_solutions, per_start, comm, None, found, passes=(),
              options=options)
    return [(f"{res.klass} p0={res.p0:.6g} {where}, continued in w", near.guess())
            for res in found
            for br in _branches(other, res, "w", stops, ds, max_points, bounds, comm,
                                options.pass_self_intersecting)
            for near in crossings(br, "w", w0)]


def rest_starts(scene, comm=MPI.COMM_SELF, share=(0, 1), per_start=4, max_solutions=40,
                options=None):
    """(label, guess) pairs at the scene from the resting membrane (the named starts,
    default_guesses without the generic families, solved at w = 0 at the scene's reduced
    volume, each embedded solution followed in w by pseudo-arclength up to the scene's w
    in steps of rotation_ds times it, at most rest_max_points points): the paper's way to its
    fast rotations (Fig. 4: the biconcave disc at Vhat = 0.51 spun up to w = 128), which
    no start at the scene reaches (at w = 64, Vhat = 0.51 neither plain Newton from the
    oblate spheroid nor deflation finds that disc, p0 = -4183; followed from rest it is
    337 points, 5 s). share = (rank, size): this rank's share of the named starts."""
    o = DEFAULT_DISCOVER if options is None else options
    w0 = scene.w
    if not w0 > 0 or scene.angular_momentum is not None or scene.c_kappa == 0:
        return []  # (without bending no shape at rest is singled out: Scene refuses it)
    rest = scene.with_(w=0.0)
    mine = default_guesses(rest, generic=False, options=o)[share[0]::share[1]]
    return _carried_in_w(w0, rest, mine, (w0,), o.rotation_ds * w0, o.rest_max_points,
                         (0.0, o.rotation_reach * w0), "at rest", comm, per_start,
                         max_solutions, o)


def _discover(scene, starts, max_solutions, per_start, comm, progress, found,
              passes=DISCOVER_PASSES, share=(0, 1), rotation_from=None, options=DEFAULT_DISCOVER):
    """Deflation from each start in turn, deflating all found so far; then, of passes
    (names of DISCOVER_PASSES), rounds from the unstable m = 0 eigenmodes of the new
    solutions, until a round finds nothing new; the rest pass (rest_starts), the rotation
    pass (rotation_starts), the limit pass (limit.starts; each rank its share) and the fold
    pass (fold_starts) from every embedded solution, each with rounds from what it finds;
    found fills up.
    rotation_from: the starts discover was given (None: the generic ones), which the
    rotation pass takes at its faster rotation; share: on several ranks (_spread), this
    rank's (rank, size), by which it shares them out as the starts are shared out here."""
    o = options
    solver = ShapeSolver(scene, comm)
    engine = Deflation(solver, plain_snes=o.plain_snes)

    def accept(res, X, label):
        found.append(res)
        if progress:
            progress(len(found), label, res)
        return True

    def searched(starts, tag="the start"):
        return search(solver, engine, starts, per_start, max_solutions - len(found), accept,
                      tag, plain=o.plain_first, plain_max_it=o.plain_max_it)

    def rounds(new):
        for _ in range(o.rounds if "eigenmodes" in passes else 0):
            if not new or len(found) >= max_solutions:
                break
            new = searched(eigenmode_starts(solver, found[-new:], o.eigenmode_eps, o.eigenmodes),
                           "the eigenmode start")

    rounds(searched(starts or default_guesses(scene, generic=True, options=o)))
    if "rest" in passes and len(found) < max_solutions:
        rounds(searched(rest_starts(scene, comm, share, per_start, options=o), "the rest start"))
    if o.rotation_factors and "rotation" in passes and len(found) < max_solutions:
        rounds(searched(rotation_starts(scene, rotation_from, o.rotation_factors, comm, share,
                                        per_start, options=o), "the rotation start"))
    if "limit" in passes and len(found) < max_solutions:
        rounds(searched(limit.starts(scene)[share[0]::share[1]], "the limit start"))
    if o.fold_window and "fold" in passes and len(found) < max_solutions:
        rounds(searched(fold_starts(scene, list(found), o.fold_window, comm, o), "the fold start"))
    return found

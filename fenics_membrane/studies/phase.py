"""Phase diagrams: the lowest-energy stable axisymmetric state over (w, Vhat) or (J, Vhat).

For each w (or angular momentum J) the diagram over the reduced volumes (deflated
continuation, fenics_membrane/studies/diagram.py, from Vhat's largest value down) gives every
branch found. At each grid point the state is the stable embedded solution of lowest
energy:

    at given w:  F_w = H - (w^2 / 2) I  among those stable at fixed w,
    at given J:  E_J = H + J^2 / (2 I) = H + (w^2 / 2) I  among those stable at fixed J

(a freely rotating membrane conserves J, so the (J, Vhat) diagram is the physical one).
Stability (fenics_membrane/algorithms/stability.py, modes m = 0..M, at fixed w and at fixed J) is
attached only to the candidates: the embedded solutions at the grid point in order of
that energy, up to the first stable one ("checked" in the point: how many; its
"stable_solutions" counts the stable among those, at most 1).
Where no computed axisymmetric state is stable, the point says so and names the lowest
unstable mode of the lowest-energy state (a non-axisymmetric instability when m > 0).
The w (or J) values are spread over the MPI ranks, each on its own communicator.
"""

import math
import time

from mpi4py import MPI

from . import arguments, drivers
from ..algorithms import stability
from . import spectra
from . import diagram
from .options import DEFAULT_PHASE, PhaseOptions
from ..core.scene import InputError, why_no_stability
from ..io.results import Branch, write_json

KIND = "phase"
# Ctrl-C in phase: .partial holds the rows done ("completed": False, no carry pass). On
# several ranks it is gathered from them all, so the interrupt must reach every rank at
# the same point: progress, called on every rank after each round of rows, is that point.
Interrupted = diagram.Interrupted


def _energy(p, axis):
    # energy: the model's (the ADE penalty included; SC and BC: bending_energy)
    return p.effective_energy if axis == "w" else p.energy + p.w**2 / 2 * p.moment_of_inertia


def _lowest_mode(p, fixed):
    """(m, index) of the lowest Fourier mode with unstable directions at fixed w or J."""
    s = p.stability
    for m in s["modes"]:
        n = s["fixed_" + fixed][str(m)]["index"]
        if n > 0:
            return m, n
    return None


def _embedded(points):
    return [p for p in points if p.converged and not (p.self_intersecting or p.crosses_axis)]


def point_state(points, axis, value, vhat, lazy=None):
    """The phase-diagram entry at one grid point (see _state)."""
    return _state(points, axis, value, vhat, lazy)[0]


def _state(points, axis, value, vhat, lazy=None):
    """(entry, pick): the phase-diagram entry at one grid point from the solutions found
    there, and the solution it names (None if none).

    Without lazy, the points carry their stability already (those with none are left out).
    With lazy (a Lazy), stability is computed only for the candidates: the embedded
    solutions in order of the axis's energy, up to the first stable one in the axis's
    ensemble; a solution whose index at that ensemble (lazy.index, no eigenvalues) shows an
    unstable mode is passed over without its full stability. Where none is stable the
    least-energy one gets its full stability. The pick is the same as with stability on all
    (the least energy among the stable is the first stable in energy order; where none is
    stable every one was checked): "checked" records how many were."""
    fixed = "w" if axis == "w" else "J"
    embedded = every = _embedded(points)
    checked = None
    if lazy is not None:
        order = sorted(embedded, key=lambda p: _energy(p, axis))
        passed, done = [], []
        for p in order:
            if not lazy.attached(p):
                p.stability = None
        for p in order:
            m = lazy.index(p, fixed)
            if m is not None and m >= 0:  # an unstable mode m: passed over
                passed.append(p)
                continue
            lazy.attach(p)
            done.append(p)
            if p.stability and p.stability["stable_fixed_" + fixed]:
                break
        checked = len(passed) + len(done)
        if not any(p.stability and p.stability["stable_fixed_" + fixed] for p in done):
            for p in order[:checked]:  # the least-energy one with a stability result
                if p.stability is None and p in passed:
                    lazy.attach(p)
                if p.stability:
                    break
        lazy.release()
        embedded = order[:checked]
    known = [p for p in embedded if p.stability]
    stable = [p for p in known if p.stability["stable_fixed_" + fixed]]
    out = {axis: value, "reduced_volume": vhat, "converged": bool(every),
           "solutions": len(every), "stable_solutions": len(stable)}
    if checked is not None:
        out["checked"] = checked
    pick = min(stable, key=lambda p: _energy(p, axis)) if stable else \
        min(known, key=lambda p: _energy(p, axis)) if known else None
    if pick is None:
        return dict(out, **{"class": None, "energy": None, "stable_fixed_w": None,
                            "stable_fixed_J": None,
                            "note": "no embedded solution with a stability result"}), None
    out.update({"class": pick.klass, "energy": _energy(pick, axis), "w": pick.w,
                "angular_momentum": pick.angular_momentum, "p0": pick.p0, "p_ext": pick.p_ext,
                "stable_fixed_w": pick.stability["stable_fixed_w"],
                "stable_fixed_J": pick.stability["stable_fixed_J"]})
    out[axis] = value  # the grid's J (the solution's agrees to the solver's tolerance)
    if not stable:
        m, n = _lowest_mode(pick, fixed)
        out["unstable_mode"] = m
        out["note"] = (f"no computed axisymmetric state is stable at fixed {fixed}: the "
                       f"lowest-energy one ({pick.klass}) has {n} unstable direction(s) in "
                       f"mode m = {m}" + (" (non-axisymmetric)" if m > 0 else ""))
    return out, pick


class Lazy:
    """Stability for point_state's lazy pick, on one solver for all the points of a phase
    value: attach(p) is spectra.attach (the full JSON contract, both ensembles, with
    eigenvalues); index(p, fixed) the lowest mode m with an unstable direction at fixed w
    or J (-1: none) from the same KKT inertia count (Stability.matrices and negative_count,
    as Stability.mode does), no eigenvalues and stopped at that mode: about a tenth of
    attach's cost; None where it cannot tell (attach then decides). prefetch attaches the
    likely picks of many grid points in one spectra.attach (one solver for all)."""

    def __init__(self, modes, grading, comm=MPI.COMM_SELF, index=True):
        self.modes, self.grading, self.comm, self.use_index = modes, grading, comm, index
        self.solver = self.st = None
        self._memo, self._attached = {}, set()

    def attached(self, p):
        return id(p) in self._attached

    def attach(self, p):
        if not self.attached(p):
            self._attach([p])

    def _attach(self, points):
        spectra.attach(Branch("reduced_volume", True, points), self.modes, self.comm,
                         self.grading)
        self._attached.update(id(p) for p in points)

    def prefetch(self, groups, axis):
        """For each list of solutions at one grid point, the one the index says point_state
        will pick (the first stable in energy order, else the least-energy one), attached
        in one call; a wrong guess only costs point_state another attach."""
        fixed = "w" if axis == "w" else "J"
        likely = []
        for points in groups:
            order = sorted(_embedded(points), key=lambda p: _energy(p, axis))
            idx = [self.index(p, fixed) for p in order]
            if None in idx:  # point_state attaches up to there itself
                order, idx = order[:idx.index(None)], idx[:idx.index(None)]
            if order:
                likely.append(order[idx.index(-1)] if -1 in idx else order[0])
        if likely:
            self._attach(likely)

    def release(self):
        stability.release(self.comm)

    def index(self, p, fixed):
        key = (id(p), fixed)
        if key not in self._memo:
            self._memo[key] = self._index(p, fixed) if self.use_index else None
        return self._memo[key]

    def _index(self, p, fixed):
        from petsc4py import PETSc
        from .drivers import initial_guess
        from ..algorithms.stability import MIN_NODES, Stability, solver_for
        if not p.converged or p.reduced_volume >= 1 - 1e-9 or p.c_kappa == 0 or \
                p.cells * p.degree < MIN_NODES:
            return None
        self.solver, self.st, scene = solver_for(self.solver, self.st, p, self.grading,
                                                 self.comm)
        self.solver.set_guess(initial_guess(scene, p))  # Newton from p, as attach's
        self.solver.set_parameters(scene)
        if not self.solver.solve()[0]:
            return None
        try:
            if self.st is None:
                self.st = Stability(self.solver)
            else:
                self.st.update()
            for m in range(self.modes + 1):
                K, M, k, _ = self.st.matrices(m, fixed)
                neg, _ = self.st.negative_count(K)
                K.destroy()
                M.destroy()
                if neg - k > 0:
                    return m
        except PETSc.Error:
            return None
        return -1


def attach_all(points, modes, grading, comm=MPI.COMM_SELF):
    """Stability on every embedded solution (the reference the lazy pick must agree with:
    tests/test_phase.py; phase(lazy=False))."""
    emb = _embedded(points)
    if emb:
        spectra.attach(Branch("reduced_volume", True, emb), modes, comm, grading)


def row_values(vhats, step=None):
    """The Vhat a row's diagram stops at: the grid's (descending), and equal steps between
    two of them further apart than step (None: PhaseOptions' row_step). Measured at rest
    (P4/48): from 0.8, 0.6, 0.5 a row without these steps has no stomatocyte at 0.5 and its
    pick there is the prolate; from 0.8, 0.7, 0.6, 0.5 it has the stomatocyte."""
    step = DEFAULT_PHASE.row_step if step is None else step
    out = list(vhats[:1])
    for a, b in zip(vhats, vhats[1:]):
        n = max(1, math.ceil((a - b) / step - 1e-9))
        out += [a + (b - a) * k / n for k in range(1, n)] + [b]
    return out


def phase(scene, reduced_volumes, w_values=None, angular_momenta=None, comm=MPI.COMM_WORLD,
          modes=4, per_start=None, search_every=None, rounds=None, max_it=None, lazy=True,
          progress=None, options=None):
    """{"axis", "points": [one dict per (value, Vhat), in grid order], "timing": [per value:
    its rank, branches, CPU seconds of the diagram and of the stability], "carry_sweeps",
    "carry_cpu" (the carry pass between the rows, _carry_sweeps: its sweeps, and its CPU
    seconds summed over the ranks), "row_values" (the Vhat each row's diagram stopped at:
    row_values)} on every rank. reduced_volumes and the w_values (or angular_momenta) are
    lists of distinct finite numbers: a value given twice is refused (InputError), as sweep
    and the CLI's lists refuse it.

    per_start, search_every, rounds (eigenmode rounds at the first value) and max_it (the
    deflated Newton's iterations) go to diagram.diagram (None: options'). options: a
    PhaseOptions (None: the defaults; phase's search is cheaper than diagram's own, with
    the same picks on the benchmark grid, docs/diagrams.md). lazy: stability
    only for the candidates at each grid point, in energy order up to the first stable
    (False: every embedded solution at the grid points, the same pick). progress(i, n, v):
    after each round of rows, on every rank alike (a caller's safe point may be a
    collective), i and v the row this rank computed, None where it had none. Ctrl-C raises
    Interrupted, holding the rows done (Interrupted above)."""
    if (w_values is None) == (angular_momenta is None):
        raise InputError("phase takes w_values or angular_momenta: give one of them")
    arguments.check(scene=scene, reduced_volumes=reduced_volumes, comm=comm, modes=modes,
                    lazy=lazy)
    arguments.optional(w_values=w_values, angular_momenta=angular_momenta,
                       per_start=per_start, search_every=search_every, rounds=rounds,
                       max_it=max_it, progress=progress)
    arguments.options(options, PhaseOptions)
    why = why_no_stability(scene.c_kappa)
    if why:
        raise InputError(f"phase computes the stability of its states and {why}")
    axis = "w" if w_values is not None else "angular_momentum"
    values = [float(v) for v in (w_values if w_values is not None else angular_momenta)]
    vhats = sorted({float(v) for v in reduced_volumes}, reverse=True)
    options = DEFAULT_PHASE if options is None else options
    stops = row_values(vhats, options.row_step)
    opts = {k: (v if v is not None else getattr(options, k)) for k, v in
            (("per_start", per_start), ("search_every", search_every), ("rounds", rounds),
             ("max_it", max_it))}
    head = {"axis": axis, "values": values, "reduced_volumes": vhats, "row_values": stops,
            "search": opts, "lazy": lazy}
    mine, rows = {}, {}
    try:
        for first in range(0, len(values), comm.size):  # the same number of rounds on every rank
            i = first + comm.rank
            if i >= len(values):  # no row here this round; progress runs all the same
                if progress:
                    progress(None, len(values), None)
                continue
            v = values[i]
            # J = 0 is w = 0: solved at fixed w (at fixed J = 0 the solver's w is a denormal
            # and stability's fixed-J border divides by w^2)
            sc = scene.with_(w=v, angular_momentum=None) if axis == "w" or v == 0 else \
                scene.with_(angular_momentum=v, w=scene.w or 1.0)
            t0 = time.process_time()
            d = diagram.diagram(sc, "reduced_volume", stops, comm=MPI.COMM_SELF, **opts)
            t1 = time.process_time()
            groups = [[p for b in d["branches"] for p in b["points"]
                       if math.isclose(p.reduced_volume, vh, rel_tol=0, abs_tol=1e-9)]
                      for vh in vhats]
            lz = Lazy(modes, scene.grading) if lazy else None
            if lazy:
                lz.prefetch(groups, axis)
            states = []
            for vh, at in zip(vhats, groups):
                if not lazy:
                    attach_all(at, modes, scene.grading)
                states.append(_state(at, axis, v, vh, lz))
            stability.release(MPI.COMM_SELF)  # this w's solvers and factorisations
            rows[i] = (sc, groups, states, lz)
            mine[i] = {axis: v, "rank": comm.rank, "branches": len(d["branches"]),
                       "diagram_cpu": t1 - t0, "stability_cpu": time.process_time() - t1}
            if progress:
                progress(i, len(values), v)
        t0 = time.process_time()
        sweeps = _carry_sweeps(rows, values, vhats, axis, modes, scene.grading, lazy, comm, options)
        carry_cpu = comm.allreduce(time.process_time() - t0)
    except KeyboardInterrupt:  # the rows done, from every rank (see Interrupted above)
        table = _gathered(rows, mine, comm)
        raise Interrupted(_laid_out(head, table, sorted(table), completed=False)) from None
    table = _gathered(rows, mine, comm)
    return _laid_out(head, table, range(len(values)), carry_sweeps=sweeps, carry_cpu=carry_cpu)


def _gathered(rows, timing, comm):
    """{i: (the entries of row i, its timing)} for the rows done on every rank (collective;
    rows and timing as phase keeps them)."""
    mine = {i: ([out for out, _ in rows[i][2]], timing[i]) for i in rows if i in timing}
    table = {}
    for part in comm.allgather(mine):
        table.update(part)
    return table


def _laid_out(head, table, order, **more):
    """phase's result: head's keys and more's, then the timing and the points of the rows
    of table in order."""
    return dict(head, **more, timing=[table[i][1] for i in order],
                points=[row for i in order for row in table[i][0]])


def _carry_sweeps(rows, values, vhats, axis, modes, grading, lazy, comm, options=DEFAULT_PHASE):
    """Make the diagram consistent between rows. The rows' diagrams are independent, and
    one may miss a state its neighbour has (at w = 1, Vhat = 0.5 the search from 0.95 down
    found no stomatocyte, which the w = 0 row holds and which is stable at w = 1 with the
    least F). So each grid point's state (its pick) is continued at its Vhat to the rows of
    the neighbouring values (_carried; each value is given once, phase refuses a repeat);
    where it arrives as a new embedded solution it joins
    that point's solutions and the point's state is chosen again. Repeated while any state
    changes (at most options.carry_sweeps times, None: one less than the rows), in
    options.carry_steps natural steps each: a state travels one row per sweep. Each point
    records "carried", the
    solutions that joined it. Returns the number of sweeps that carried anything.
    rows: {i: (scene, groups, states, lazy)} on this rank, states (entry, pick) per Vhat;
    collective on comm."""
    from ..io.results import Result
    from ..algorithms.deflation import same_solution
    limit = len(values) - 1 if options.carry_sweeps is None else options.carry_sweeps
    for _, _, states, _ in rows.values():
        for out, _ in states:
            out["carried"] = 0
    changed = {(i, k) for i in rows for k in range(len(vhats))}  # whose state is new
    # the neighbours of a row: the rows of the next lower and the next higher value, and
    # the rows of its own value (values may come unsorted, and twice)
    order = sorted(set(values))
    near = {}
    for i in rows:
        at = order.index(values[i])
        close = {values[i]} | set(order[max(at - 1, 0):at + 2])
        near[i] = [j for j in range(len(values)) if j != i and values[j] in close]
    sweeps = 0
    for _ in range(limit):
        mine = {(i, k): rows[i][2][k][1].as_dict() for i, k in changed
                if rows[i][2][k][1] is not None}
        sent = {}
        for part in comm.allgather(mine):
            sent.update(part)
        if not sent:
            break
        changed = set()
        for i, (sc, groups, states, lz) in rows.items():
            for k, vh in enumerate(vhats):
                added = []
                for j in near[i]:
                    if (j, k) not in sent:
                        continue
                    res = _carried(sc, Result.from_dict(sent[j, k]), axis, values[j],
                                   values[i], options.carry_steps)
                    if res is not None and not any(same_solution(res, p)
                                                   for p in groups[k] + added):
                        res.notes.append(f"carried from {axis} = {values[j]:g}")
                        added.append(res)
                if not added:
                    continue
                groups[k] += added
                if not lazy:
                    attach_all(added, modes, grading)
                out, pick = _state(groups[k], axis, values[i], vh, lz)
                out["carried"] = states[k][0]["carried"] + len(added)
                if pick is not states[k][1]:
                    changed.add((i, k))
                states[k] = (out, pick)
        stability.release(MPI.COMM_SELF)
        if not comm.allreduce(len(changed)):
            break
        sweeps += 1
    return sweeps


def _carried(scene, res, axis, start, stop, steps=DEFAULT_PHASE.carry_steps):
    """res, a solution of the row at start, continued at its Vhat to the row at stop (the
    row's scene: scene): natural continuation in w, or in J (into the J = 0 row, which is
    solved at w = 0: in w from res's w), in `steps` steps. The last point, if it
    arrived converged and embedded; else None."""
    from ..core.scene import InputError
    if start == stop:  # a row of the same value: res is a solution there as it is
        res.stability = None
        return res
    name, first = ("w", start) if axis == "w" else \
        ("w", res.w) if stop == 0 else ("angular_momentum", start)
    try:
        br = drivers.branch(scene.with_(reduced_volume=res.reduced_volume), name, first, stop,
                            abs(stop - first) / steps, guess=res, comm=MPI.COMM_SELF)
    except (InputError, ValueError, ArithmeticError):
        return None
    end = br.points[-1] if br.points else None
    if not (br.completed and end is not None and end.converged) or \
            end.self_intersecting or end.crosses_axis:
        return None
    return end


def save_json(ph, path, comm=MPI.COMM_WORLD):
    write_json(path, KIND, ph, comm)


COLUMNS = ("w", "angular_momentum", "reduced_volume", "class", "energy", "stable_fixed_w",
           "stable_fixed_J", "converged", "solutions", "stable_solutions", "checked",
           "carried", "unstable_mode", "p0", "p_ext", "note")


def save_csv(ph, path, comm=MPI.COMM_WORLD):
    import csv
    import io
    from ..io import output
    text = None
    if comm.rank == 0:
        buf = io.StringIO()
        out = csv.writer(buf)
        out.writerow(COLUMNS)
        for p in ph["points"]:
            out.writerow(["" if p.get(k) is None else p.get(k) for k in COLUMNS])
        text = buf.getvalue()
    output.write_text(path, text, comm)


def _edges(values):
    """Cell edges around sorted grid values: midpoints, and half a step beyond the ends."""
    v = sorted(values)
    if len(v) == 1:
        return [v[0] - 0.5, v[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(v, v[1:])]
    return [v[0] - (mids[0] - v[0])] + mids + [v[-1] + (v[-1] - mids[-1])]


# class abbreviations drawn in the cells
SHORT = {"prolate": "P", "oblate": "O", "stomatocyte": "S", "pear": "Pe", "bead chain": "B",
         "sand watch": "SW", "oblique": "Ob", "sphere": "Sp"}


def plot(ph, ax=None):
    """The phase diagram as Seifert, Berndl and Lipowsky (1991) draw theirs: one filled cell
    per grid point, coloured by the class of its state (regions of one class join), the
    class written in the cell; hatched, with the lowest unstable mode m, where no computed
    axisymmetric state is stable (the colour then is the least-energy unstable state)."""
    from matplotlib.patches import Patch, Rectangle
    from ..io import plotting
    plt = plotting.pyplot()
    if ax is None:
        ax = plt.figure(figsize=(7.5, 5.2)).add_subplot()
    axis, fixed = ph["axis"], "stable_fixed_w" if ph["axis"] == "w" else "stable_fixed_J"
    pts = ph["points"]
    classes = sorted({p["class"] for p in pts if p["class"]})
    colors = {c: f"C{i}" for i, c in enumerate(classes)}
    xs = sorted({p["reduced_volume"] for p in pts})
    ys = sorted({p[axis] for p in pts})
    xe, ye = _edges(xs), _edges(ys)
    grid = {}
    for p in pts:
        i, j = xs.index(p["reduced_volume"]), ys.index(p[axis])
        grid[i, j] = (p["class"], bool(p[fixed]))
        stable = bool(p[fixed])
        face = colors.get(p["class"], "white")
        ax.add_patch(Rectangle((xe[i], ye[j]), xe[i + 1] - xe[i], ye[j + 1] - ye[j],
                               facecolor=face, alpha=0.85 if stable else 0.35,
                               edgecolor="white" if stable else "0.45", linewidth=0.3,
                               hatch=None if stable or p["class"] is None else "///"))
        text = "-" if p["class"] is None else SHORT.get(p["class"], p["class"][:2])
        if p.get("unstable_mode") is not None:
            text += f"\nm={p['unstable_mode']}"
        ax.text(p["reduced_volume"], p[axis], text, ha="center", va="center", fontsize=7)
    for (i, j), (c, st) in grid.items():  # region boundaries: solid between classes,
        for (di, dj) in ((1, 0), (0, 1)):  # dotted between stable and unstable
            other = grid.get((i + di, j + dj))
            if other is None or other == (c, st):
                continue
            seg = ([xe[i + 1]] * 2, [ye[j], ye[j + 1]]) if di else ([xe[i], xe[i + 1]],
                                                                    [ye[j + 1]] * 2)
            ax.plot(*seg, color="k", lw=1.5 if other[0] != c else 1.0,
                    ls="-" if other[0] != c else ":")
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    handles = [Patch(facecolor=colors[c], alpha=0.85, label=f"{SHORT.get(c, c[:2])}: {c}")
               for c in classes]
    handles.append(Patch(facecolor="lightgrey", alpha=0.4, hatch="///",
                         label="no stable axisymmetric state\n(least-energy one, its lowest "
                               "unstable m)"))
    ax.legend(handles=handles, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set_xlabel(plotting.LABELS["reduced_volume"])
    ax.set_ylabel(plotting.LABELS.get(axis, axis))
    ax.set_title("lowest-energy stable axisymmetric state"
                 + (r" at fixed $w$ ($F = H - w^2 I/2$)" if axis == "w"
                    else r" at fixed $J$ ($E = H + J^2/2I$)"), fontsize=10)
    return ax

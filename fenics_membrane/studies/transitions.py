"""Transition lines: where the lowest-energy shape changes, over (Vhat, a second parameter).

Seifert, Berndl and Lipowsky (Phys. Rev. A 44 (1991) 1182) draw the phase diagram of the
spontaneous-curvature model in the (v, c0) plane, and Miao, Seifert, Wortis and Döbereiner
(Phys. Rev. E 49 (1994) 5389) that of the ADE model in the (v, Delta a0) plane, as lines:
a discontinuous transition is where two branches' energies cross on the lower envelope.
This module computes those lines. For each value of the second parameter (c0, the
reduced area difference Delta a0, w, ...) every family below is followed in Vhat, and
the crossings of their energies (energy.crossings, the effective energy F = E - w^2 I/2,
which is the model's energy at rest) that lie on the lowest branch are the transitions:

    oblate       natural continuation from Vhat = max(hi, 0.85) down, from the oblate
                 spheroid (at smaller Vhat the spheroid may converge to another family);
    prolate      the same from the prolate spheroid;
    stomatocyte  solved at Vhat = start from the sphere plus -0.2 P2 + 0.2 P3 (an
                 invaginated start), then pseudo-arclength toward hi, through the fold
                 where the stomatocytes end, bounded to [lo, hi]; in BC and ADE (via =
                 ("reduced_area_difference", None)) from the SC stomatocyte continued
                 in Delta a0 (_from_sc), then both ways in Vhat.

The pear line, a continuous transition, is a locus of up-down odd pitchforks of the
prolate branch: pear_line follows the prolate down in Vhat at each parameter value,
pear_line_across follows it in the parameter at each Vhat (the same locus).

Each crossing says which family is lower below and above it. Along a line the slope
obeys a Clapeyron relation (tests/test_transitions.py): E_a = E_b at (v*, x) for the
parameter x, so dv*/dx = -(dE_a/dx - dE_b/dx) / (dE_a/dv - dE_b/dv), with dE/dv =
p_ext (4 pi / 3) R^3 and, for x = c0, dE/dc0 = -c_kappa (M - c0 A), M = int kappa dA
(for x = Delta a0: 8 pi R mu).
"""

import math

import numpy as np
from mpi4py import MPI

from . import drivers
from ..geometry import guesses
from ..io.results import Branch
from .energy import crossings, interpolate

FAMILIES = ("oblate", "prolate", "stomatocyte")
STOMATOCYTE_START = {2: -0.2, 3: 0.2}
SPHEROID_START = 0.85


def _stomatocyte(scene, start, via, comm):
    """A stomatocyte at Vhat = start: from the invaginated start, or else (via = (name,
    base)) from the one at name = base, continued in name to the scene's value; via =
    ("reduced_area_difference", None) in BC and ADE: from the SC stomatocyte (see
    _from_sc)."""
    sc = scene.with_(reduced_volume=start)
    guess = guesses.sphere_harmonics(STOMATOCYTE_START, scene.area)
    if via is not None and via[1] is None:
        return _from_sc(sc, guess, comm)
    first = drivers.solve(sc, guess, comm=comm)
    if (first.converged and first.klass == "stomatocyte") or via is None:
        return first
    name, base = via
    target = getattr(scene, name)
    first = drivers.solve(sc.with_(**{name: base}), guess, comm=comm)
    if not (first.converged and first.klass == "stomatocyte") or target == base:
        return first
    br = drivers.arclength(sc.with_(**{name: base}), name, base, target, abs(target - base) / 8,
                       guess=first, max_points=200, comm=comm)
    end = [p for p in br.points if p.converged and math.isclose(getattr(p, name), target,
                                                                abs_tol=1e-9)]
    return drivers.solve(sc, end[-1] if end else br.points[-1], comm=comm)


def _from_sc(sc, guess, comm):
    """The BC or ADE stomatocyte at the scene's Delta a0, from the SC stomatocyte: solved
    in SC from the invaginated start, it is the model's solution at its own Delta a (mu =
    0), then followed in Delta a0 by arclength to the scene's value. In ADE that path is
    an S (at alpha = 1.4, Vhat = 0.55 on P4/32: folds at Delta a0 = 0.8845 and 0.9454,
    the SC shape at 0.9408 between them on the middle, unstable part: there
    d mu / d Delta a of BC, -2.22 c_kappa / R, nearly cancels the penalty's 2.20, and
    the ADE Jacobian is singular at alpha = 1.415; at Vhat = 0.59 the first fold is 0.136
    below the SC shape), so the arclength runs 0.3 past the target and, of its crossings
    of the target, the one of lowest energy is taken: on the part past the S, where the
    energy is convex in M again."""
    first = drivers.solve(sc.with_(reduced_area_difference=None, alpha=None), guess, comm=comm)
    if not (first.converged and first.klass == "stomatocyte"):
        return first
    base, target = first.reduced_area_difference, sc.reduced_area_difference
    if abs(target - base) < 1e-12:
        return drivers.solve(sc, first, comm=comm)
    side = 1.0 if target > base else -1.0
    br = drivers.arclength(sc.with_(reduced_area_difference=base), "reduced_area_difference",
                       base, target + 0.3 * side, 0.005, guess=first, max_points=400,
                       bounds=(min(base, target) - 0.35, max(base, target) + 0.35), comm=comm)
    pts = [p for p in br.points if p.converged]
    x = [p.reference_area_difference for p in pts]
    near = [min(pts[i:i + 2], key=lambda p: abs(p.reference_area_difference - target))
            for i in range(len(pts) - 1) if (x[i] - target) * (x[i + 1] - target) <= 0]
    if not near:
        return pts[-1] if pts else first
    return drivers.solve(sc, min(near, key=lambda p: p.energy), comm=comm)


def family(scene, name, lo, hi, step, starts=(0.59, 0.57, 0.55, 0.62), via=None,
           comm=MPI.COMM_SELF):
    """The monotone pieces (Branches in Vhat) of one family at the scene's other values;
    [] if no start converges to a shape of that family (the stomatocyte: the first of
    starts in [lo, hi] that does; via = (parameter, base value): where the invaginated
    start fails, the stomatocyte at the base value continued in that parameter)."""
    if name in ("oblate", "prolate"):
        # from the spheroid at Vhat >= SPHEROID_START, where it converges to its family
        top = max(hi, SPHEROID_START)
        br = drivers.branch(scene.with_(reduced_volume=top), "reduced_volume", top, lo, step,
                        guess=name, comm=comm)
        pts = [p for p in br.points if p.converged and p.klass == name
               and p.reduced_volume <= hi + 1e-9]
        return [Branch(br.parameter, br.completed, pts)] if len(pts) >= 4 else []
    if via is not None and via[1] is None:  # from the SC stomatocyte: the lowest first,
        starts = sorted(starts)  # below the fold of the part that crosses the oblate
    for start in (s for s in starts if lo <= s <= hi):  # the first start that gives one
        first = _stomatocyte(scene, start, via, comm)
        if not (first.converged and first.klass == "stomatocyte"):
            continue
        # from the SC stomatocyte (BC, ADE) the start is on the lower part, which also
        # runs down in Vhat: both ways
        ends = (hi, lo) if via is not None and via[1] is None else (hi,)
        out = []
        for end in ends:
            br = drivers.arclength(scene.with_(reduced_volume=start), "reduced_volume", start,
                               end, step, guess=first, bounds=(lo, hi),
                               max_points=int(4 * (hi - lo) / step) + 20, comm=comm)
            for piece in br.pieces():
                pts = [p for p in piece.points if p.converged and p.klass == "stomatocyte"
                       and not (p.self_intersecting or p.crosses_axis)]
                if len(pts) >= 4:
                    out.append(Branch(piece.parameter, True, pts))
        if out:
            return out
    return []


def _energy_at(piece, v, key="effective_energy"):
    """The piece's energy interpolated at v (cubic through the four nearest points), or
    None outside its range."""
    xs = piece.values("reduced_volume")
    if not xs.min() <= v <= xs.max():
        return None
    return interpolate(xs, piece.values(key), v)


def lines_at(pieces, tol=1e-9):
    """The transitions among one parameter value's families: [{"reduced_volume", "pair":
    (lower below, lower above)}], in increasing Vhat, keeping the crossings that lie on
    the lower envelope of all pieces."""
    out = []
    names = sorted(pieces)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for pa in pieces[a]:
                for pb in pieces[b]:
                    for v in crossings(pa, pb):
                        e = _energy_at(pa, v)
                        others = [_energy_at(q, v) for n in names for q in pieces[n]]
                        if any(o is not None and o < e - tol * max(1.0, abs(e))
                               for o in others):
                            continue  # a third branch is lower here: no transition
                        dv = 1e-3
                        ea, eb = _energy_at(pa, v - dv), _energy_at(pb, v - dv)
                        if ea is None or eb is None:
                            ea, eb = _energy_at(pb, v + dv), _energy_at(pa, v + dv)
                        below = a if ea is not None and eb is not None and ea < eb else b
                        out.append({"reduced_volume": v,
                                    "pair": (below, b if below == a else a)})
    return sorted(out, key=lambda r: r["reduced_volume"])


def transition_lines(scene, parameter, values, lo=0.55, hi=0.95, step=0.01,
                     families=FAMILIES, via=None, comm=MPI.COMM_WORLD, progress=None):
    """{"parameter", "values", "lines": [{parameter: x, "reduced_volume", "pair"}],
    "families": {x: {name: number of pieces}}}: the transitions at each value x of
    parameter (a Scene field: c0, reduced_area_difference, w, ...), the values spread
    over the ranks (each on its own communicator), the result on every rank."""
    mine = {}
    for i in range(comm.rank, len(values), comm.size):
        x = float(values[i])
        sc = scene.with_(**{parameter: x})
        pieces = {name: family(sc, name, lo, hi, step, via=via) for name in families}
        mine[i] = (x, lines_at(pieces), {n: len(p) for n, p in pieces.items()})
        if progress:
            progress(i, x, mine[i][1])
    table = {}
    for part in comm.allgather(mine):
        table.update(part)
    lines, found = [], {}
    for i in sorted(table):
        x, rows, counts = table[i]
        found[x] = counts
        lines += [dict(r, **{parameter: x}) for r in rows]
    return {"parameter": parameter, "values": [float(v) for v in values], "lines": lines,
            "families": found}


def prolate_to_fold(scene, comm=MPI.COMM_SELF):
    """The prolate branch by arclength from Vhat = 0.99 toward 0.5 (ds 0.005, at most 0.01),
    up to its first fold: (the Branch, the fold's Vhat or None)."""
    br = drivers.arclength(scene.with_(reduced_volume=0.99), "reduced_volume", 0.99, 0.5, 0.005,
                       guess="prolate", comm=comm, max_points=250, max_ds=0.01,
                       bounds=(0.5, 0.995))
    if br.folds:
        k = br.folds[0]["index"]
        return Branch("reduced_volume", True, br.points[:k]), br.folds[0]["reduced_volume"]
    return br, None


def pear_line(scene, parameter, values, comm=MPI.COMM_WORLD):
    """The continuous transition from the up-down symmetric prolate shapes to the pears:
    at each value of parameter, the first up-down odd pitchfork (bifurcation.branch_points)
    of the prolate branch, followed by arclength from Vhat = 0.99 down to its first fold.
    [{parameter: x, "reduced_volume": v*}] for the values that have one, the values spread
    over the ranks, the result on every rank."""
    mine = []
    for x in values[comm.rank::comm.size]:
        sc = scene.with_(**{parameter: float(x)})
        br, _ = prolate_to_fold(sc)
        forks = _odd_pitchforks(br, sc)
        if forks:
            mine.append({parameter: float(x), "reduced_volume": forks[0]["value"]})
    return _gathered(mine, comm, parameter)


def _odd_pitchforks(br, sc):
    """The up-down odd pitchforks along the Branch br (bifurcation.branch_points), in order."""
    from . import bifurcation
    return [e for e in bifurcation.branch_points(br, scene=sc, comm=MPI.COMM_SELF)
            if e["kind"] == "pitchfork" and e["symmetry"] == "odd"]


def _gathered(mine, comm, key):
    """Every rank's rows, on every rank, sorted by key."""
    return sorted((r for part in comm.allgather(mine) for r in part), key=lambda r: r[key])


def pear_line_across(scene, parameter, volumes, start, stop, step, comm=MPI.COMM_WORLD):
    """The pear line the other way round: at each fixed Vhat of volumes, the prolate shape
    (continued in Vhat from the spheroid at max(Vhat, 0.85)) followed in parameter from
    start to stop by natural continuation, and its first up-down odd pitchfork
    (bifurcation.branch_points). The same locus as pear_line's, crossed along the other
    axis (tests/test_transitions.py), and cheaper where the shape hardly moves with the
    parameter: in ADE, Delta a0 mostly moves mu, not the shape. [{parameter: x*,
    "reduced_volume": v, "c0_effective": c0 R + mu R / c_kappa}] for the volumes that have
    one (c0_effective: the SC model's c0 R at the same shape, see effective_c0), the volumes
    spread over the ranks, the result on every rank."""
    mine = []
    for v in volumes[comm.rank::comm.size]:
        v = float(v)
        sc = scene.with_(**{parameter: float(start)})
        top = max(v, SPHEROID_START)
        down = [top] + [x for x in np.arange(top - 0.05, v, -0.05) if x > v + 1e-9] + \
            ([v] if v < top else [])
        pro = drivers.branch(sc.with_(reduced_volume=top), "reduced_volume", None, None, None,
                         "prolate", comm=MPI.COMM_SELF, values=down).points[-1]
        if not (pro.converged and pro.klass == "prolate"):
            continue
        br = drivers.branch(sc.with_(reduced_volume=v), parameter, float(start), float(stop),
                        float(step), guess=pro, comm=MPI.COMM_SELF)
        pts = [p for p in br.points if p.converged and p.klass == "prolate"]
        forks = _odd_pitchforks(Branch(parameter, True, pts), sc.with_(reduced_volume=v))
        if forks:
            mine.append({parameter: forks[0]["value"], "reduced_volume": v,
                         "c0_effective": effective_c0(forks[0]["solution"])})
    return _gathered(mine, comm, "reduced_volume")


def effective_c0(res):
    """c0_eff R = c0 R + mu R / c_kappa: the spontaneous curvature (in units of 1/R, R =
    sqrt(A / 4 pi)) of the SC solution with the same shape as this BC or ADE solution. The
    SC energy is H - c_kappa c0 M + const, and the BC/ADE Lagrangian H - mu M (ADE: mu = k
    (M0 - M)), so the shape equations agree at c_kappa c0_eff = c_kappa c0 + mu; p_ext is
    the same and p0 lower by c_kappa (c0_eff^2 - c0^2) / 2 (tests/test_ade.py). In ADE
    that is c0_eff R = c0 R + (alpha pi / 2) (Delta a0 - Delta a)."""
    R = math.sqrt(res.area / (4 * math.pi))
    mu = res.area_difference_multiplier or 0.0
    return (res.c0 + mu / res.c_kappa) * R


def clapeyron_slope(a, b, v, parameter="c0"):
    """dv*/dx at a crossing v of the branches a and b (Branches in Vhat) from the energies'
    derivatives there (see the module): for x = c0, dE/dc0 = -c_kappa (M - c0 A) with
    M = 8 pi R Delta a; for x = Delta a0 (BC, ADE), dE/dDelta a0 = 8 pi R mu (mu, the
    multiplier of M, is dE/dM0)."""
    def at(br, key):
        return _energy_at(br, v, key)

    p = a.points[0]
    R = math.sqrt(p.area / (4 * math.pi))
    if parameter == "c0":
        dE_dx = [-p.c_kappa * (8 * math.pi * R * at(br, "reduced_area_difference")
                               - p.c0 * p.area) for br in (a, b)]
    elif parameter == "reduced_area_difference":
        dE_dx = [8 * math.pi * R * at(br, "area_difference_multiplier") for br in (a, b)]
    else:
        raise ValueError(f"the Clapeyron slope is written down for c0 and "
                         f"reduced_area_difference, not {parameter}")
    dE_dv = [at(br, "p_ext") * 4 * math.pi / 3 * R**3 for br in (a, b)]
    return -(dE_dx[0] - dE_dx[1]) / (dE_dv[0] - dE_dv[1])


def plot(res, ax=None, labels=(), title=None, pears=()):
    """The transition lines as Seifert et al. and Miao et al. draw them: Vhat across, the
    parameter up, one line per kind of transition (marked at the computed values), the
    pear line (pear_line's rows, dashed: a continuous transition) and labels [(v, x,
    text)] naming the regions."""
    from ..io import plotting
    plt = plotting.pyplot()
    if ax is None:
        ax = plt.figure(figsize=(5.5, 4.5)).add_subplot()
    x = res["parameter"]
    pairs = sorted({tuple(r["pair"]) for r in res["lines"]})
    for i, pair in enumerate(pairs):
        pts = sorted((r[x], r["reduced_volume"]) for r in res["lines"]
                     if tuple(r["pair"]) == pair)
        c, v = np.array(pts).T
        ax.plot(v, c, f"C{i}" + "os^v"[i % 4] + "-", ms=4, label=f"{pair[0]} / {pair[1]}")
    if pears:
        ax.plot([r["reduced_volume"] for r in pears], [r[x] for r in pears], "k^--", ms=4,
                label="prolate / pear (continuous)")
    for v, c, text in labels:
        ax.text(v, c, text, ha="center")
    ax.set_xlabel(plotting.LABELS["reduced_volume"])
    ax.set_ylabel(plotting.LABELS.get(x, x))
    vals = list(res["values"]) + [r[x] for r in pears]
    pad = 0.05 * (max(vals) - min(vals) or 1.0)
    ax.set_ylim(min(vals) - pad, max(vals) + pad)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", title="transitions")
    if title:
        ax.set_title(title)
    return ax

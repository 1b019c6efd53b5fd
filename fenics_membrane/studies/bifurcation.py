"""Branch points on m = 0 along a computed branch, and switching onto the branch a
symmetry-breaking pitchfork starts.

Along a branch in Vhat (or w) the equilibria are the stationary points of F_w at fixed A
and V; its m = 0 second variation at fixed w (fenics_membrane/algorithms/stability.py, the rigid
axial translation removed) is the Jacobian of that problem restricted to axisymmetric
shapes. Where one of its eigenvalues crosses zero the m = 0 index (its count of negative
eigenvalues) changes, and there the branch either turns (a fold: the parameter has an
extremum along the branch) or meets another branch (a branch point). Maddocks, Arch.
Rational Mech. Anal. 99 (1987) 301; shared/notes/stability.md, section 5.

branch_points(br) compares the indices of consecutive points and classifies each change:

- "fold": the parameter turns between the two points (an arclength branch lists its
  located folds; otherwise the sampled parameter turns back there). The null vector of
  a fold is the branch's tangent, so on an up-down symmetric branch it is even.
- a branch point otherwise, located by regula falsi (Illinois) on the eigenvalue that
  changes sign, each value from a solve at fixed parameter, and classified by its null
  vector u (the eigenvector, a normal displacement u(s)) under the up-down reflection
  z -> -z, which maps u(s) to u(L - s):
  - "pitchfork": the shape is up-down symmetric and u is odd, u(L - s) = -u(s): a pair of
    mirror-image asymmetric shapes branches off;
  - "transcritical": otherwise (an even null vector, or an asymmetric shape).

switch(scene, point) starts the new branch of a pitchfork: the located solution plus
eps times the null vector, as a perturbed profile, solved at a parameter just past the
point (on the side where the new branch lies, found by trying both), and accepted only
if its up-down asymmetry (fenics_membrane/geometry/classify.py) is well above the symmetric
solution's; -eps gives the mirror-image half. follow() continues both halves by the
existing arclength continuation (fenics_membrane/studies/drivers.py).

Models: SC (any c0), BC and ADE; the m = 0 operator of BC has the constraint dM = 0 and
that of ADE the rank-one term k (dM)^2 (stability.py; tests/test_ade_stability_fd.py).
parity_spectrum splits the lowest m = 0 eigenvalues by the parity of their eigenvectors:
along an up-down symmetric branch the lowest odd one crossing zero is a pear pitchfork
(benchmarks/accuracy/pear.py).
"""

import math
from types import SimpleNamespace

import numpy as np
from mpi4py import MPI

from ..geometry import classify
from .drivers import arclength, solve
from ..core.solver import ShapeSolver
from ..algorithms.stability import Stability, scene_of
from .spectra import attach

# a null vector (scaled to max |u| = 1) is odd or even when u(s) -+ u(L - s) is below this
PARITY_TOL = 1e-4
# a switched solution must be at least this up-down asymmetric (classify's measure, / R)
ASYMMETRY_MIN = 10 * classify.SYMMETRY_TOL


def _value(res, name):
    """A point's value of the branch parameter: an ADE point's reduced_area_difference is
    the reached Delta a; the prescribed one, the parameter, is reference_area_difference."""
    if name == "reduced_area_difference" and getattr(res, "model", None) == "ADE":
        return res.reference_area_difference
    return getattr(res, name)


def m0_indices(points, fixed="w", comm=MPI.COMM_WORLD, grading=0.0):
    """The m = 0 index at fixed w (or J) of every point (None where not computed).

    Points without stability get it (stability.attach with modes = 0); points that
    have it already are read as they are."""
    missing = [p for p in points if p.converged and p.stability is None]
    if missing:
        attach(SimpleNamespace(points=missing), modes=0, comm=comm, grading=grading, n_eigs=2)
    return [p.stability["fixed_" + fixed]["0"]["index"] if p.stability else None
            for p in points]


def asymmetry(res):
    """The up-down asymmetry of a Result's profile, relative to R (classify.features)."""
    return classify.features(res.profile, math.sqrt(res.area / (4 * math.pi)))["asymmetry"]


def parity(s, u):
    """"odd" if u(L - s) = -u(s), "even" if u(L - s) = u(s), else "none" (u at nodes s)."""
    s, u = np.asarray(s, dtype=float), np.asarray(u, dtype=float)
    u = u / np.max(np.abs(u))
    mirror = np.interp(s[-1] - s, s, u)
    if np.max(np.abs(u + mirror)) < PARITY_TOL:
        return "odd"
    if np.max(np.abs(u - mirror)) < PARITY_TOL:
        return "even"
    return "none"


def parity_spectrum(st, n_eigs=4, fixed="w"):
    """The lowest n_eigs m = 0 eigenvalues of a Stability at its current state, each with
    the parity of its eigenvector under z -> -z: [(eigenvalue (scene units), "odd" |
    "even" | "none")], ascending. On an up-down symmetric shape every eigenvector is odd
    or even (to PARITY_TOL); "odd" ones are the pitchfork directions (the pear), "even"
    ones those of folds. Collective."""
    K, M, k, _ = st.matrices(0, fixed)
    vals, vecs = st.eigenvalues(K, M, k, n_eigs, vectors=True)
    V, dofs = st.W.sub(0).collapse()
    n = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    dofs = np.asarray(dofs)[:n]
    own = dofs < st.n_owned
    t = np.concatenate(st.comm.allgather(V.tabulate_dof_coordinates()[:n][own, 0]))
    order = np.argsort(t, kind="stable")
    out = []
    for lam, x in zip(vals, vecs):
        u = np.concatenate(st.comm.allgather(x.getArray(readonly=True)[dofs[own]]))[order]
        out.append((float(lam * st.solver.K / st.solver.R**4), parity(t[order], u)))
        x.destroy()
    K.destroy()
    M.destroy()
    return out


def _turns(values, a, b):
    """The point where the sampled parameter turns back between points a and b (at them,
    or at their neighbours a - 1, b + 1), or None."""
    lo, hi = max(a - 1, 0), min(b + 1, len(values) - 1)
    d = np.diff(values[lo:hi + 1])
    turn = np.flatnonzero(d[1:] * d[:-1] < 0)
    return int(lo + 1 + turn[0]) if len(turn) else None


def branch_points(br, fixed="w", scene=None, tol=1e-8, comm=MPI.COMM_WORLD):
    """The changes of the m = 0 index along a Branch, located and classified.

    Returns a list of dicts {kind ("fold", "pitchfork", "transcritical"; "branch point"
    with a note where locating failed), parameter,
    value, index_before, index_after, symmetry ("odd", "even", "none": the null vector
    under z -> -z; "none" for an asymmetric shape), between [i, j] (the points of br
    around it), located, eigenvalue}; a branch point also carries "solution" (the
    Result there) and "null_vector" {s, u}; jsonable() makes the list JSON-ready.
    Fold points of an arclength branch (where the index is zero to the discretisation
    error, so its sign is noise) are not compared. scene: the branch's scene (default:
    from its first point, ungraded); tol: the bisection's tolerance in the parameter.
    fixed: "w", the branch's own problem; "J" counts the fixed-J index instead, whose
    changes along a branch at fixed w mark changes of stability, not branch points of it.
    """
    name, points = br.parameter, br.points
    grading = scene.grading if scene is not None else 0.0
    index = m0_indices(points, fixed, comm, grading)
    fold_at = {f["index"]: f for f in br.folds}
    usable = [i for i, k in enumerate(index) if k is not None and i not in fold_at]
    values = np.array([_value(p, name) for p in points])
    out = []
    for a, b in zip(usable, usable[1:]):
        if index[a] == index[b]:
            continue
        event = {"parameter": name, "index_before": index[a], "index_after": index[b],
                 "between": [a, b], "fixed": fixed}
        folds = [fold_at[k] for k in range(a + 1, b) if k in fold_at]
        turn = _turns(values, a, b)
        if folds or turn is not None:
            f = folds[0] if folds else None
            where = f["index"] if f else turn
            shape = points[where]
            event.update(kind="fold", value=float(f[name] if f else values[where]),
                         located=bool(f and f.get("located")), eigenvalue=None,
                         symmetry="even" if asymmetry(shape) < classify.SYMMETRY_TOL else "none")
        else:
            sc = (scene or scene_of(points[a], grading)).with_(**{name: values[a]})
            try:
                event.update(locate(sc, name, points[a], points[b], min(index[a], index[b]),
                                    fixed, tol, comm))
            except RuntimeError as err:  # a solve failed: the interval, unclassified
                event.update(kind="branch point", value=float((values[a] + values[b]) / 2),
                             located=False, eigenvalue=None, symmetry="unknown",
                             note=f"not located: {err}")
        out.append(event)
    return out


def locate(scene, name, before, after, j, fixed="w", tol=1e-8, comm=MPI.COMM_WORLD):
    """The branch point between two Results of one branch where the (j+1)-th lowest m = 0
    eigenvalue changes sign: regula falsi (Illinois) on lambda_j(parameter), each value
    from a solve at fixed parameter started from the nearest solution, until the bracket
    is below tol. The value is the secant root of the two innermost evaluations (one on
    each side); the solution and the null vector are those of the evaluation nearest to
    it (not a solve at the root itself: there the Jacobian is singular, and Newton from a
    neighbour can fail, as on P4/64 at the oblate pitchfork). Classified as in
    branch_points; "bracket" is the final interval."""
    solver = ShapeSolver(scene, comm)
    st = None
    near, lams = {}, {}

    def lam(v):
        nonlocal st
        start = min(near, key=lambda x: abs(x - v)) if near else None
        guess = near[start] if near else (before if abs(v - _value(before, name)) <=
                                          abs(v - _value(after, name)) else after)
        res = solve(scene.with_(**{name: v}), guess=guess, comm=comm, solver=solver)
        if not res.converged:
            raise RuntimeError(f"locating a branch point: no solution at {name} = {v} "
                               f"({res.reason})")
        st = Stability(solver) if st is None else st
        st.update()
        near[v], lams[v] = res, st.mode(0, fixed, n_eigs=j + 1)["eigenvalues"][j]
        return lams[v]

    a, b = _value(before, name), _value(after, name)
    fa, fb = lam(a), lam(b)
    if fa * fb > 0:
        raise RuntimeError(f"the m = 0 eigenvalue {j} does not change sign between "
                           f"{name} = {a} and {b} ({fa:.3g}, {fb:.3g})")
    small = 1e-10 * max(abs(fa), abs(fb))
    fc = fb
    while abs(b - a) > tol and abs(fc) > small:
        c = b - fb * (b - a) / (fb - fa)
        try:
            fc = lam(c)
        except RuntimeError:
            if len(near) < 4:  # not near the root yet: a real failure
                raise
            break  # at the root to the solves' accuracy (see above)
        if fc * fb < 0:
            a, fa = b, fb
        else:
            fa /= 2  # Illinois: the retained end's value halved
        b, fb = c, fc
    neg = max((v for v in lams if lams[v] < 0), key=lambda v: lams[v])
    pos = min((v for v in lams if lams[v] >= 0), key=lambda v: lams[v])
    value = neg - lams[neg] * (pos - neg) / (lams[pos] - lams[neg])
    best = min(near, key=lambda v: abs(v - value))
    res = solve(scene.with_(**{name: best}), guess=near[best], comm=comm, solver=solver)
    if not res.converged:
        raise RuntimeError(f"locating a branch point: the solve at {name} = {best} failed "
                           f"again ({res.reason})")
    st.update()
    mode = st.lowest_mode(0, fixed, nth=j)
    symmetric = asymmetry(res) < classify.SYMMETRY_TOL
    sym = parity(mode["s"], mode["u"]) if symmetric else "none"
    return {"kind": "pitchfork" if sym == "odd" else "transcritical", "value": float(value),
            "located": True, "eigenvalue": float(lams[best]), "symmetry": sym,
            "bracket": sorted([float(neg), float(pos)]), "solution": res,
            "null_vector": {"s": mode["s"].tolist(), "u": mode["u"].tolist()}}


def jsonable(events):
    """The list of branch_points with each solution as its JSON dict."""
    return [dict(e, solution=e["solution"].as_dict()) if "solution" in e else dict(e)
            for e in events]


def record(br, events):
    """br with its branch points in its JSON: Branch.extra["branch_points"] (jsonable;
    a loaded file keeps them there)."""
    br.extra["branch_points"] = jsonable(events)
    return br


def summary(event):
    """One line for a branch point or fold."""
    where = (f"at {event['parameter']} = {event['value']:.9g}" if event["located"] else
             f"near {event['parameter']} = {event['value']:.6g} (not located)")
    what = {"pitchfork": "symmetry-breaking pitchfork", "fold": "fold",
            "transcritical": "transcritical branch point"}.get(event["kind"], event["kind"])
    sym = {"odd": "null vector odd under z -> -z", "even": "null vector even under z -> -z",
           "none": "no up-down symmetry"}.get(event["symmetry"], event.get("note", ""))
    return (f"m = 0 index {event['index_before']} -> {event['index_after']} (fixed "
            f"{event['fixed']}): {what} {where}, {sym}")


def perturbed_guess(res, s_u, u, eps):
    """A guess dict: res's profile displaced by eps * u(s) along its outward normal
    (sin psi, -cos psi) in the (r, z) plane (u at the nodes s_u, any mesh), with psi,
    kappa and the length recomputed from the displaced curve."""
    prof = {k: np.asarray(res.profile[k], dtype=float) for k in ("s", "r", "z", "psi")}
    s, psi = prof["s"], prof["psi"]
    u = np.asarray(u, dtype=float)
    d = eps * np.interp(s, np.asarray(s_u, dtype=float) * s[-1] / s_u[-1], u / np.abs(u).max())
    r = prof["r"] + d * np.sin(psi)
    z = prof["z"] - d * np.cos(psi)
    r[0] = r[-1] = 0.0
    dr, dz = np.gradient(r, s), np.gradient(z, s)
    ds = np.hypot(dr, dz)
    sn = np.concatenate([[0.0], np.cumsum(0.5 * (ds[1:] + ds[:-1]) * np.diff(s))])
    psin = np.unwrap(np.arctan2(dz, dr))
    psin += -psin[0]  # the lower pole: psi = 0
    k1 = np.gradient(psin, sn)
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = np.where(r > 1e-9 * sn[-1], np.sin(psin) / r, k1)
    g = {"t": sn / sn[-1], "psi": psin, "kappa": k1 + k2, "r": r, "L": float(sn[-1]),
         "p0": res.p0, "p_ext": res.p_ext, "w": res.w}
    if getattr(res, "area_difference_multiplier", None) is not None:  # BC, ADE
        g["mu"] = res.area_difference_multiplier
    return g


def switch(scene, point, name="reduced_volume", offsets=(2e-3, 5e-3, 1e-2),
           amplitudes=(0.05, 0.1, 0.2, 0.4), comm=MPI.COMM_WORLD):
    """The first points of the two halves of a pitchfork's new branch.

    point: a branch point of branch_points (its solution and null vector). For each
    offset (the parameter's distance from the point) on both sides, solve at value +-
    offset from the solution displaced by +eps and, separately, by -eps times the null
    vector, each sign with the smallest amplitude eps (times R; the null vector has max
    |u| = 1) that converges to an up-down asymmetric shape (asymmetry > ASYMMETRY_MIN);
    two halves that are mirror images of each other (the same p0 and asymmetry) make a
    pair; at the first offset with a pair, the side whose pair is the less asymmetric is
    returned as (side, [Result from +eps, Result from -eps]), side = +-1 the parameter's
    direction away from the point. Raises RuntimeError if no offset has a pair.

    The pitchfork's own branch has an asymmetry that vanishes as sqrt(offset), so where
    another asymmetric branch lies nearby the smaller asymmetry is the pitchfork's. Both
    choices were needed at the ADE pitchfork (alpha = 2) of tests/test_bifurcation.py:
    with one eps for both signs, +0.05 reached the pear nearby (asymmetry 0.117) and
    -0.05, -0.1, -0.2 the symmetric shape, so that the pair came from eps = 0.4, on a
    distant pear branch (asymmetry 0.48); and on P4/64, 0.002 below the point, both signs
    reached that distant branch (asymmetry 0.44) while the pitchfork's pears lie above.
    """
    base, nv = point["solution"], point["null_vector"]
    R = scene.radius
    solver = ShapeSolver(scene.with_(**{name: point["value"]}), comm)
    tried = []
    for off in offsets:
        found = []
        for side in (-1, 1):
            here = scene.with_(**{name: point["value"] + side * off})
            pair = []
            for sign in (1, -1):
                for eps in amplitudes:
                    g = perturbed_guess(base, nv["s"], nv["u"], sign * eps * R)
                    res = solve(here, guess=g, comm=comm, solver=solver)
                    if res.converged and asymmetry(res) > ASYMMETRY_MIN:
                        pair.append(res)
                        break
                    tried.append((side * off, sign * eps, res.reason,
                                  asymmetry(res) if res.converged else None))
                else:
                    break  # no asymmetric solution from this sign
            if len(pair) == 2:
                a, b = pair
                scale = max(1.0, abs(a.p0))
                if abs(a.p0 - b.p0) < 1e-6 * scale and abs(asymmetry(a) - asymmetry(b)) < 1e-6:
                    found.append((asymmetry(a), side, pair))
                else:
                    tried.append((side * off, "the halves are not mirror images", a.p0, b.p0))
        if found:
            _, side, pair = min(found, key=lambda f: f[0])
            return side, pair
    raise RuntimeError(f"no asymmetric solution near the branch point at {name} = "
                       f"{point['value']}: tried (offset, eps, reason, asymmetry) {tried}")


def follow(scene, side, pair, stop, ds=0.005, name="reduced_volume", comm=MPI.COMM_WORLD,
           max_points=400, max_ds=None):
    """Both halves of a switched branch, each continued by arclength from its first point
    (switch) away from the branch point, to the parameter value stop (api.arclength: ds
    the first step, max_ds the largest, default 4 ds).

    Keep max_ds small where the branch folds: api.locate_fold's result depends on the
    samples' spread (measured on the stomatocyte branch switched from the w = 0 oblate
    pitchfork, P4/32: ds 0.005, or 0.01 with max_ds 0.01, give 0.6608503; ds 0.01 alone
    0.66084861, ds 0.02 0.66069221)."""
    out = []
    for res in pair:
        start = _value(res, name)
        if (stop - start) * side <= 0:
            raise ValueError(f"stop {stop} is not on the new branch's side of {start}")
        out.append(arclength(scene.with_(**{name: start}), name, start, stop, ds, guess=res,
                             comm=comm, max_points=max_points, max_ds=max_ds))
    return out

"""Limit shapes: closed components that touch at the axis, as starts for a scene.

As its necks pinch (r -> 0 at points of the axis) an equilibrium tends to a limit shape
(Seifert, Berndl and Lipowsky, Phys. Rev. A 44 (1991) 1182; Fourcade et al., Phys. Rev.
E 49 (1994) 5276): closed axisymmetric components, each an equilibrium of the shape
equation with the shape's own multipliers p0 and p_ext (and its w), touching at the
axis. Near the pinch the shape is its limit but for the necks, so the limit, its necks
opened, is a start from which Newton reaches the shape. Such shapes are what the other
starts miss: at w = 4, Vhat = 0.48 the scan's p0 = 31.704, whose necks are 0.002 R, has
a pear-like component at each end and a squat one between, and is reached from its limit
only (docs/discover.md).

Components. At the unit scale (R = 1, c_kappa = 1: p0 R^2 / c_kappa, p_ext R^3 /
c_kappa, rho w^2 R^4 / c_kappa) a profile is shot from a regular pole of curvature
kappa(0) = k (the series start of the shape ODE) by a classical Runge-Kutta method of
fixed step until it comes back towards the axis, to r = DELTA. There it closes at a
regular pole if its two principal curvatures agree, psi_s = sin(psi) / r, so the closure
residual is

    h = r (kappa r - 2 sin psi)   at r = DELTA, moving inwards (cos psi < 0),

zero up to O(DELTA^2) for a closed component; its area and volume there (with the
cap's area pi DELTA^2) are the component's.

Compositions. The arrangements of up to three components along the axis, ordered from
one end, are X + X' (a component and its mirror image), X + Y + X' and X + Y (X, Y each
shot from one of its poles, X' the mirror image of X). With the multiplicities m_i of the
distinct components i = 1..n the unknowns are (k_1, ..., k_n, p0, p_ext) and the
equations

    h_i = 0,   sum m_i A_i / A - 1 = 0,   sum m_i V_i / V - 1 = 0,

as many as the unknowns. They are solved by Newton's method (all starts at once, a
finite-difference Jacobian) from the points of a grid (BOX) of (p0, p_ext) where the
closure roots in k (sign changes of h between neighbours of similar area) compose to
within START_TOL of the area and volume. The neck condition of the limit (Fourcade et
al.'s: the total curvatures of the two poles at a neck sum to c0 = 0) is not imposed: it
holds only at the pinch itself, while a start is wanted for the shapes near it.

Starts. Each composition's profile (each component shot again with a finer step,
closed by a circular cap, the parts joined at the axis) has its necks opened to catenoids
of waist NECK R (mean curvature zero); those that pass through themselves are left out
(the limit of embedded shapes does not), the others go to the FEM as guesses. At w = 4,
Vhat = 0.48: 146 compositions, 62 starts, about 12 s CPU in all (docs/discover.md). Only the plain
Helfrich scenes at fixed volume and w are composed (c0 = 0, no area difference, p_ext
and angular_momentum not fixed, c_kappa > 0): the shooting has the plain shape equation;
for the others `starts` returns none.

NumPy only (no dolfinx), so that it can be used and tested without the FEM.
"""

import math

import numpy as np

from . import diagnostics, guesses

# Where a shot is taken to have come back to the axis (times R)
DELTA = 0.05
# The grid of the search at the unit scale (as fenics_membrane/references/scan.py's DEFAULT_BOX): kappa(0)
# of the components, p0 and p_ext (lo, hi, points)
BOX = {"kappa0": (-12.0, 12.0, 49), "p0": (-20.0, 60.0, 41), "p_ext": (-400.0, 50.0, 46)}
# The fixed steps of the search's shots and of the profiles' (times R); the series start
STEP, PROFILE_STEP, S0 = 0.02, 0.002, 0.02
# A shot that has not come back to the axis within this length (times R) fails
MAX_LENGTH = 10.0
# Neighbouring shots of the grid that bracket a closure differ in area by less than this
# (relative): a sign change of h with a jump in area is a shot that came back elsewhere
AREA_JUMP = 0.05
# A composition of the grid's closure roots within this of the area and of the volume
# (relative) starts Newton
START_TOL = 0.1
# The points of a start's profile (evenly taken) that its self-intersection check looks at
EMBEDDED_POINTS = 300
# The waist of the opened necks (times R)
NECK = 0.015
# The arrangements: the order of the parts, by distinct component, "'" a mirror image
ARRANGEMENTS = {"X+X'": ((0, False), (0, True)),
                "X+Y+X'": ((0, False), (1, False), (0, True)),
                "X+Y": ((0, False), (1, False))}


def composable(scene):
    """Whether the scene is one this module composes (see the module)."""
    return (scene.c_kappa > 0 and scene.c0 == 0 and scene.reduced_area_difference is None
            and scene.p_ext is None and scene.angular_momentum is None)


def _rhs(y, p0, pe, W):
    """The shape ODE at the unit scale for the columns of y = (psi, r, kappa, gamma, A, V),
    gamma = r kappa_s (fenics_membrane/references/baselines.py's Shooting, by columns)."""
    psi, r, kappa, gamma = y[0], y[1], y[2], y[3]
    sn = np.sin(psi)
    psi_s = kappa - sn / r
    K = psi_s * sn / r
    cen = W * r * (0.5 * r * psi_s + 1.5 * sn)
    gamma_s = r * (-(cen + p0 * kappa + pe) - 0.5 * kappa**3 + 2 * K * kappa)
    return np.stack([psi_s, np.cos(psi), gamma / r, gamma_s, 2 * np.pi * r,
                     np.pi * r**2 * sn])


def _pole(k0, p0, pe, s0=S0):
    """The regular pole series at s0: kappa = k0 + k2 s^2, k2 = -(p0 k0 + p_ext) / 4."""
    k2 = -(p0 * k0 + pe) / 4
    a1, a3 = k0 / 2, k2 / 4
    one = np.ones_like(k0)
    return np.stack([a1 * s0 + a3 * s0**3, (s0 - a1**2 * s0**3 / 6) * one, k0 + k2 * s0**2,
                     2 * k2 * s0**2, np.pi * s0**2 * one, np.pi * a1 * s0**4 / 4])


def shoot(k0, p0, pe, W, step=None, keep=False):
    """Shots from a pole for arrays k0, p0, pe (one shape) to r = DELTA, moving inwards.

    Returns {h, A, V, valid} (arrays of k0's shape); keep: also "path", for each shot
    its samples (s, psi, r, kappa) from the pole to there."""
    step = STEP if step is None else step
    shape = np.shape(k0)
    k0, p0, pe = (np.asarray(a, dtype=float).ravel() * np.ones(np.size(k0)) for a in (k0, p0, pe))
    n = k0.size
    y = _pole(k0, p0, pe)
    end = np.full((6, n), np.nan)
    live = np.ones(n, bool)
    s = S0
    samples = [(s, y[:3].copy())] if keep else None
    with np.errstate(all="ignore"):
        while live.any() and s < MAX_LENGTH:
            idx = np.flatnonzero(live)
            yl = y[:, idx]
            a, b = p0[idx], pe[idx]
            q1 = _rhs(yl, a, b, W)
            q2 = _rhs(yl + 0.5 * step * q1, a, b, W)
            q3 = _rhs(yl + 0.5 * step * q2, a, b, W)
            q4 = _rhs(yl + step * q3, a, b, W)
            yn = yl + step / 6 * (q1 + 2 * q2 + 2 * q3 + q4)
            s += step
            done = (yn[1] <= DELTA) & (np.cos(yn[0]) < 0) & (yl[1] > DELTA)
            bad = (~np.isfinite(yn).all(axis=0) | (yn[1] <= 0) | (np.abs(yn[2]) > 1e3)
                   | (yn[1] > 4)) & ~done
            if done.any():  # linear interpolation to r = DELTA
                t = (DELTA - yl[1, done]) / (yn[1, done] - yl[1, done])
                end[:, idx[done]] = yl[:, done] + t * (yn[:, done] - yl[:, done])
            y[:, idx] = yn
            live[idx[done | bad]] = False
            if keep:
                samples.append((s, np.where(live, y[:3], np.nan)))
    psi, r, kappa = end[0], end[1], end[2]
    out = {"h": r * (kappa * r - 2 * np.sin(psi)), "A": end[4] + np.pi * r**2, "V": end[5]}
    out["valid"] = np.isfinite(out["h"]) & np.isfinite(out["A"]) & np.isfinite(out["V"])
    out = {k: v.reshape(shape) for k, v in out.items()}
    if keep:
        out["path"] = (np.array([t for t, _ in samples]), np.stack([v for _, v in samples]), end)
    return out


def closures(W, box=None):
    """The closure roots of the grid: {(j, k): [(kappa0, A, V), ...]} at (p0_j, p_ext_k)."""
    box = BOX if box is None else box
    K, P, E = (np.linspace(*box[n]) for n in ("kappa0", "p0", "p_ext"))
    KK, PP, EE = np.meshgrid(K, P, E, indexing="ij")
    T = shoot(KK, PP, EE, W)
    h, A, V, ok = T["h"], T["A"], T["V"], T["valid"]
    with np.errstate(invalid="ignore"):
        bracket = (ok[:-1] & ok[1:] & (np.sign(h[:-1]) * np.sign(h[1:]) < 0)
                   & (np.abs(A[1:] - A[:-1]) < AREA_JUMP * np.minimum(A[1:], A[:-1])))
    # the roots by linear interpolation between the bracketing shots
    i, j, k = np.argwhere(bracket).T
    t = h[i, j, k] / (h[i, j, k] - h[i + 1, j, k])
    at = [K[i] + t * (K[1] - K[0])] + [(1 - t) * f[i, j, k] + t * f[i + 1, j, k] for f in (A, V)]
    roots = {}
    for n, key in enumerate(zip(j, k)):
        roots.setdefault(key, []).append(tuple(float(a[n]) for a in at))
    return roots, P, E


def _residual(q, mult, W, V):
    """The composition residual for rows q = (k_1..k_n, p0, p_ext); mult the m_i."""
    n = len(mult)
    rows = len(q)
    p0 = np.tile(q[:, n], n)
    pe = np.tile(q[:, n + 1], n)
    T = shoot(q[:, :n].T.ravel(), p0, pe, W)
    h, A, Vol = (T[x].reshape(n, rows) for x in ("h", "A", "V"))
    m = np.asarray(mult, dtype=float)[:, None]
    F = np.concatenate([h, [(m * A).sum(axis=0) / (4 * np.pi) - 1],
                        [(m * Vol).sum(axis=0) / V - 1]]).T
    return F, T["valid"].reshape(n, rows).all(axis=0)


def _newton(q, mult, W, V, iterations=20, tol=1e-10):
    """Newton's method on the composition residual from all rows of q at once (damped,
    a finite-difference Jacobian); the distinct rows that converge. Rows that converge
    leave the iteration, rows that meet another are merged, rows that fail are dropped."""
    q = np.array(q, dtype=float).reshape(-1, len(mult) + 2)
    dim = q.shape[1]
    lim = np.array([1.0] * len(mult) + [5.0, 50.0])  # the largest step, per unknown
    done = []
    for _ in range(iterations):
        if not len(q):
            break
        d = 1e-6 * (1 + np.abs(q))
        F, valid = _residual(np.concatenate([q] + [q + d * e for e in np.eye(dim)]), mult, W, V)
        rows = len(q)
        F0 = F[:rows]
        J = np.stack([(F[(i + 1) * rows:(i + 2) * rows] - F0) / d[:, i:i + 1]
                      for i in range(dim)], axis=2)
        ok = valid.reshape(dim + 1, rows).all(axis=0)
        conv = ok & (np.abs(F0).max(axis=1) < tol)
        done += list(q[conv])
        J = np.where(ok[:, None, None], J, np.eye(dim))
        live = ok & ~conv & (np.abs(np.linalg.det(J)) > 0)
        step = -np.linalg.solve(J[live], F0[live][:, :, None])[:, :, 0]
        fac = np.minimum(1.0, np.min(lim / (np.abs(step) + 1e-300), axis=1))
        q = q[live] + fac[:, None] * step
        q = q[np.isfinite(q).all(axis=1)]
        # rows that met (to 1e-8 of the unknowns' scale) go on as one
        _, first = np.unique(np.round(q / (lim * 1e-8)), axis=0, return_index=True)
        q = q[np.sort(first)]
    out = []
    for x in done:
        if not any(np.abs(x - y).max() < 1e-6 * (1 + np.abs(x).max()) for y in out):
            out.append(x)
    return np.array(out).reshape(-1, dim)


_CACHE = {}


def compositions(w, vhat, rho=1.0, box=None):
    """The limit shapes at the unit scale (R = 1, c_kappa = 1) for rho w^2 and Vhat:
    a list of {"arrangement", "kappa0": (k_1, ..), "p0", "p_ext"}, distinct, by p0.
    Kept for the process (the search costs about 12 s at w = 4, Vhat = 0.48, whatever
    the FEM mesh): the same scene's next discover reuses it."""
    box = BOX if box is None else box
    key = (float(w), float(vhat), float(rho), repr(sorted(box.items())), STEP, DELTA,
           AREA_JUMP, START_TOL, repr(ARRANGEMENTS))
    if key not in _CACHE:
        _CACHE[key] = _compositions(w, vhat, rho, box)
    return [dict(c) for c in _CACHE[key]]


def _compositions(w, vhat, rho, box):
    W = rho * w**2
    V = vhat * 4 * np.pi / 3
    roots, P, E = closures(W, box)
    out = []
    for name, parts in ARRANGEMENTS.items():
        n = 1 + max(i for i, _ in parts)
        mult = [sum(1 for i, _ in parts if i == c) for c in range(n)]
        q0 = []
        for (j, k), rs in roots.items():
            for pick in np.ndindex(*(len(rs),) * n):
                if name == "X+Y" and pick[0] > pick[1]:
                    continue
                A = sum(m * rs[c][1] for m, c in zip(mult, pick))
                Vol = sum(m * rs[c][2] for m, c in zip(mult, pick))
                if abs(A / (4 * np.pi) - 1) < START_TOL and abs(Vol / V - 1) < START_TOL:
                    q0.append([rs[c][0] for c in pick] + [P[j], E[k]])
        for q in _newton(np.array(q0), mult, W, V):
            kappa0 = tuple(float(x) for x in q[:n])
            # X + Y and Y + X solve the same equations: the picks had X <= Y, and both orders are kept
            for ks in ((kappa0, kappa0[::-1]) if name == "X+Y" else (kappa0,)):
                out.append({"arrangement": name, "kappa0": ks, "p0": float(q[n]),
                            "p_ext": float(q[n + 1])})
    out.sort(key=lambda c: (c["p0"], c["arrangement"]))
    return out


def closed_components(kappa0, p0, pe, W):
    """The component profiles shot from poles of curvature kappa0 (arrays, with p0 and
    p_ext, all shot at once), each closed by the circular cap through its end point at
    r = DELTA with the azimuthal curvature there: [(s, psi, r, kappa)], pole to pole;
    None for one whose shot (with the finer step) did not come back to the axis."""
    k = np.asarray(kappa0, dtype=float)
    T = shoot(k, p0, pe, W, step=PROFILE_STEP, keep=True)
    s, Y, end = T["path"]
    out = []
    t = np.linspace(0.0, 1.0, 9)[1:]
    for i in range(len(k)):
        live = np.isfinite(Y[:, 0, i])
        ss = np.concatenate([[0.0], s[live]])
        psi, r, kap = (np.concatenate([[a0], Y[live, d, i]])
                       for d, a0 in ((0, 0.0), (1, 0.0), (2, k[i])))
        pe_, re = end[0, i], end[1, i]
        curv = math.sin(pe_) / re if T["valid"][i] else math.nan
        if not (math.isfinite(curv) and abs(curv) > 1e-9):
            out.append(None)
            continue
        cap = pe_ + t * (math.pi - pe_)
        out.append((np.concatenate([ss, ss[-1] + t * (math.pi - pe_) / curv]),
                    np.concatenate([psi, cap]), np.concatenate([r, np.sin(cap) / curv]),
                    np.concatenate([kap, np.full_like(t, 2 * curv)])))
    return out


def _parts(c, comps):
    """The parts of composition c in the arrangement's order, from its closed components
    (one per distinct component), a mirrored one reversed."""
    parts = []
    for i, mirrored in ARRANGEMENTS[c["arrangement"]]:
        ss, psi, r, kap = comps[i]
        if mirrored:
            ss, psi, r, kap = ss[-1] - ss[::-1], math.pi - psi[::-1], r[::-1], kap[::-1]
        parts.append((ss, psi, r, kap))
    return parts


def _catenoid(a, rho, n=33):
    """A catenoid neck of waist a from r = rho to r = rho (kappa = 0): (s, psi, r, kappa),
    psi falling from about pi to about 0 through pi / 2 at the waist."""
    half = math.sqrt(rho**2 - a**2)
    sig = np.linspace(-half, half, n)
    return sig + half, 0.5 * math.pi - np.arctan(sig / a), np.sqrt(a**2 + sig**2), np.zeros(n)


def profile(c, w, rho=1.0, neck=NECK, comps=None):
    """The composition's profile at the unit scale, its necks opened: ({s, psi, r, kappa},
    length). The parts lose their caps within r < 4 neck of each neck, where a catenoid
    of waist `neck` joins them. comps: its closed components (closed_components), if
    already shot."""
    if comps is None:
        k = np.array(c["kappa0"])
        comps = closed_components(k, np.full_like(k, c["p0"]), np.full_like(k, c["p_ext"]),
                                  rho * w**2)
    if any(x is None for x in comps):
        raise ValueError("a component of the composition does not come back to the axis "
                         "when shot with the profile's step")
    parts = _parts(c, comps)
    cut = 4 * neck
    S, PSI, R, KK = [], [], [], []
    off = 0.0
    for i, (ss, psi, r, kap) in enumerate(parts):
        # the runs of samples within r < cut of the part's ends at a neck
        wide = np.flatnonzero(r >= cut)
        lo = wide[0] if i > 0 else 0
        hi = wide[-1] + 1 if i < len(parts) - 1 else len(ss)
        ss, psi, r, kap = ss[lo:hi], psi[lo:hi], r[lo:hi], kap[lo:hi]
        S.append(ss - ss[0] + off)
        PSI.append(psi)
        R.append(r)
        KK.append(kap)
        off = S[-1][-1]
        if i < len(parts) - 1:
            cs, cp, cr, ck = _catenoid(neck, cut)
            # the neck starts just after the part's last sample (distinct s)
            S.append(cs + off + 1e-9)
            PSI.append(cp)
            R.append(cr)
            KK.append(ck)
            off = S[-1][-1] + 1e-9
    prof = {"s": np.concatenate(S), "psi": np.concatenate(PSI), "r": np.concatenate(R),
            "kappa": np.concatenate(KK)}
    return prof, float(prof["s"][-1])


def embedded(prof):
    """Whether a profile {s, psi, r} (its necks opened) does not pass through itself: the
    limit of embedded shapes does not (its parts touch at the necks only)."""
    s = prof["s"]
    z = guesses._cumulative(np.sin(prof["psi"]), s)  # z_s = sin psi
    return not diagnostics.shape_report({"s": s, "r": prof["r"], "z": z}, 1.0,
                                        max_points=EMBEDDED_POINTS)["self_intersecting"]


def starts(scene, box=None):
    """(label, guess) pairs: the scene's limit shapes (compositions), necks opened; none
    for a scene this module does not compose (composable)."""
    if not composable(scene):
        return []
    R, bend = scene.radius, scene.c_kappa
    w_unit = scene.w * R**2 / math.sqrt(bend)  # rho w^2 R^4 / c_kappa
    found = compositions(w_unit, scene.reduced_volume, scene.rho, box)
    # every component of every composition shot at once
    k = np.array([x for c in found for x in c["kappa0"]])
    p0 = np.array([c["p0"] for c in found for _ in c["kappa0"]])
    pe = np.array([c["p_ext"] for c in found for _ in c["kappa0"]])
    comps = closed_components(k, p0, pe, scene.rho * w_unit**2) if found else []
    out = []
    first = 0
    for comp in found:
        n = len(comp["kappa0"])
        mine = comps[first:first + n]
        first += n
        if any(c is None for c in mine):
            continue
        prof, L = profile(comp, w_unit, scene.rho, comps=mine)
        if not embedded(prof):
            continue
        unit = {"s": prof["s"] * R, "psi": prof["psi"], "r": prof["r"] * R,
                "kappa": prof["kappa"] / R}
        label = (f"limit shape {comp['arrangement']} p0={comp['p0'] * bend / R**2:.6g} "
                 f"(kappa0 {', '.join(f'{k / R:.4g}' for k in comp['kappa0'])})")
        out.append((label, guesses.from_profile(unit, L * R, comp["p0"] * bend / R**2,
                                                comp["p_ext"] * bend / R**3, scene.w)))
    return out

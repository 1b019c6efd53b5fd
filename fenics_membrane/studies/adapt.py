"""Adaptive meshes for the 1D profile: equidistribution from an a-posteriori estimate.

    from .. import Scene
    from .adapt import adapt
    res = adapt(Scene(reduced_volume=0.48, w=4, cells=32, degree=4), guess, tol=1e-8)
    print(res.cells, res.error_estimate["p0"], res.error_estimate["adapt"]["converged"])

The estimate. The multipliers converge as h^(2k) on P_k (docs/adapt.md), so the same mesh
solved with degree k + 1 is far more accurate than with k, and

    est(q) = |q_k - q_(k+1)|,   q = p0, p_ext (and L, H),

is the error of q_k up to a factor 1 + O(h^2). The tolerance is relative, on the scale
of the cheap estimate of drivers.solve: max(est(p0), R est(p_ext)) / max(|p0|, R |p_ext|,
c_kappa / R^2).

The indicator. On each cell K the P_(k+1) solution's coefficient a_K of the Legendre
polynomial of degree k + 1 (on the reference cell) is what a P_k approximation misses
there: a_K ~ h_K^(k+1) u^(k+1) / c. Taken over psi, kappa and r (each relative to its
largest value), m_K = (a_K / h_K^(k+1))^2 is the local size of the squared (k+1)-th
derivative, and the error of the multipliers (a product of the primal and the dual
error, each h^k) is modelled as

    E = C int m(t) h(t)^(2k) dt.

For N cells this is least on the mesh of density rho ~ m^(1 / (2k + 1)) (equidistribution
of m^(1 / (2k + 1)) dt), where E = C N^(-2k) (int m^(1 / (2k + 1)) dt)^(2k + 1). C is
calibrated from the estimate on the current mesh; the next mesh has the N that brings E
to half the tolerance, equidistributed (the density is limited to change by a factor
GRADE_RATIO between neighbouring cells). Each mesh is solved from the previous solution,
interpolated as its piecewise polynomials (a start within h^(k+1)). The loop ends when
the estimate is below the tolerance and agrees with the change from the previous mesh, or
flags the result not converged when the budget of cells or steps is spent.

Measured (benchmarks/accuracy/adapt.py, docs/adapt.md): P4 to 1e-8 on bead chains at
w = 4, Vhat = 0.48 with 64 to 256 cells where uniform meshes need 128 to 8192, and on the
w = 128 disc with 23 (uniform 64); the estimate was 0.96 to 1.4 times the true error.
"""

import math
import time

import numpy as np
from mpi4py import MPI

from . import arguments, drivers
from ..core.scene import MAX_DEGREE, InputError, Scene
from ..core.solver import ShapeSolver

# How much the cell density may change from one cell to the next.
GRADE_RATIO = 1.5
# The target of the next mesh, as a fraction of the tolerance.
SAFETY = 0.5
# A step grows the mesh at most by this factor (the model is calibrated on the current one).
MAX_GROWTH = 4.0
MAX_STEPS = 10
# An estimate is trusted when the change from the last mesh is at most this times the
# sum of the two meshes' estimates.
CONSISTENCY = 3.0
MAX_CELLS = 4096
FIELDS = ("psi", "kappa", "r")
QUANTITIES = ("p0", "p_ext", "length", "bending_energy")


def vertices_of(res):
    """The mesh vertices in t = s / L of a result: every degree-th node of its profile."""
    s = np.asarray(res.profile["s"], dtype=float)
    return s[:: res.degree] / s[-1]


def relative_error(res, est, scene):
    """The estimate's size relative to the multipliers' scale (as drivers.solve's estimate)."""
    R = scene.radius
    size = max(abs(res.p0), abs(res.p_ext) * R, scene.c_kappa / R**2, 1e-300)
    return max(est["p0"], est["p_ext"] * R) / size


def piecewise_guess(res):
    """res as a start for any mesh: its fields as the exact piecewise polynomials of its
    own mesh (functions of t), with its L, p0, p_ext and w."""
    k = res.degree
    s = np.asarray(res.profile["s"], dtype=float)
    t = s / s[-1]
    verts = t[::k]
    n = len(verts) - 1
    nodes = np.stack([t[c * k: c * k + k + 1] for c in range(n)])  # (cells, k + 1)

    def field(values):
        vals = np.stack([values[c * k: c * k + k + 1] for c in range(n)])

        def f(x):
            x = np.asarray(x, dtype=float)
            c = np.clip(np.searchsorted(verts, x, side="right") - 1, 0, n - 1)
            nd, vl = nodes[c], vals[c]
            out = np.zeros_like(x)
            for j in range(k + 1):  # the Lagrange basis of cell c's nodes
                lj = np.ones_like(x)
                for m in range(k + 1):
                    if m != j:
                        lj *= (x - nd[:, m]) / (nd[:, j] - nd[:, m])
                out += vl[:, j] * lj
            return out
        return f

    g = {"t": None, "L": float(res.length), "p0": float(res.p0), "p_ext": float(res.p_ext),
         "w": float(res.w)}
    for key in FIELDS:
        g[key] = field(np.asarray(res.profile[key], dtype=float))
    return g


def indicator(res):
    """Per cell of res's mesh: the size of the highest Legendre coefficient of psi, kappa
    and r (each relative to its largest value): |a_K| ~ h_K^(degree) u^(degree)."""
    k = res.degree
    s = np.asarray(res.profile["s"], dtype=float)
    n = (len(s) - 1) // k
    total = np.zeros(n)
    for key in FIELDS:
        v = np.asarray(res.profile[key], dtype=float)
        scale = max(np.abs(v).max(), 1e-300)
        for c in range(n):
            sc, vc = s[c * k: c * k + k + 1], v[c * k: c * k + k + 1]
            x = 2 * (sc - sc[0]) / (sc[-1] - sc[0]) - 1
            a = np.polynomial.legendre.legfit(x, vc, k)[-1]
            total[c] += (a / scale) ** 2
    return np.sqrt(total)


def next_mesh(verts, eta, degree, est, target, max_cells):
    """The vertices of the mesh that brings the model error to target (see the module's
    docstring). verts, eta: the current mesh and the degree-(k + 1) indicator on it;
    est: the current (relative) estimate. Returns (vertices, predicted estimate)."""
    k = degree
    h = np.diff(verts)
    m = (np.maximum(eta, 1e-300) / h ** (k + 1)) ** 2
    # calibrate E = C int m h^(2k) on the current mesh
    C = est / max(float(np.sum(m * h ** (2 * k + 1))), 1e-300)
    rho = _limit_grading(m ** (1.0 / (2 * k + 1)))
    mass = float(np.sum(rho * h))  # int rho dt
    n_now = len(h)

    def predicted(N):  # the model on the equidistributed mesh of N cells, h = mass / (N rho)
        return C * float(np.sum(m * (mass / (N * rho)) ** (2 * k) * h))

    N = n_now
    if predicted(N) > target:
        N = int(math.ceil(N * (predicted(N) / target) ** (1.0 / (2 * k))))
    N = max(2, min(N, int(MAX_GROWTH * n_now), max_cells))
    # equidistribute: vertex i where int_0^t rho = i mass / N
    cum = np.concatenate([[0.0], np.cumsum(rho * h)])
    new = np.interp(np.linspace(0.0, mass, N + 1), cum, verts)
    new[0], new[-1] = 0.0, 1.0
    return new, predicted(N)


def _limit_grading(rho):
    """rho raised where needed so that it changes by at most GRADE_RATIO between
    neighbouring cells."""
    rho = np.array(rho, dtype=float)
    for i in range(1, len(rho)):
        rho[i] = max(rho[i], rho[i - 1] / GRADE_RATIO)
    for i in range(len(rho) - 2, -1, -1):
        rho[i] = max(rho[i], rho[i + 1] / GRADE_RATIO)
    return rho


def first_mesh(guess, cells):
    """The first mesh for a sampled guess (a profile {t, psi, ...}): cells vertices
    equidistributing 1 + |psi_t| / mean |psi_t| (half of them by the turning of the
    tangent, which puts cells of width eps into a neck of radius eps). None for a guess
    given as functions (the spheroids): the scene's own mesh."""
    t = guess.get("t")
    if t is None or callable(guess.get("psi")):
        return None
    t, psi = np.asarray(t, dtype=float), np.asarray(guess["psi"], dtype=float)
    keep = np.concatenate([[True], np.diff(t) > 0])
    t, psi = t[keep], psi[keep]
    if len(t) < 3:
        return None
    slope = np.abs(np.diff(psi) / np.diff(t))
    h = np.diff(t)
    mean = max(float(slope @ h), 1e-300)
    rho = _limit_grading(1.0 + slope / mean)
    cum = np.concatenate([[0.0], np.cumsum(rho * h)])
    new = np.interp(np.linspace(0.0, cum[-1], cells + 1), cum, t)
    new[0], new[-1] = 0.0, 1.0
    return new if (np.diff(new) > 0).all() else None


def estimate(scene, res, verts, comm):
    """(estimate dict, relative estimate, the degree-(k + 1) result) on res's mesh."""
    hi_scene = scene.with_(degree=scene.degree + 1, cells=len(verts) - 1, grading=0.0)
    hi = drivers.solve(hi_scene, piecewise_guess(res), comm=comm,
                   solver=ShapeSolver(hi_scene, comm, vertices=verts))
    if not hi.converged:
        return None, math.nan, hi
    est = {q: abs(getattr(res, q) - getattr(hi, q)) for q in QUANTITIES}
    return est, relative_error(res, est, scene), hi


def adapt(scene: Scene, guess="oblate", tol=1e-8, amplitude=0.1, comm=MPI.COMM_WORLD,
          max_cells=MAX_CELLS, max_steps=MAX_STEPS):
    """Solve scene on meshes adapted until the estimated relative error of p0 and p_ext is
    below tol (see the module's docstring). The first mesh has the scene's cells: for a
    start from a profile (a Result or a sampled dict) fitted to it by first_mesh (twice
    the cells, up to four times, when Newton fails there), else the scene's own (uniform or
    graded). Returns the Result on the last mesh: its cells, error_estimate (the
    degree-(k + 1) difference) with error_estimate["adapt"] = {tol, converged, estimate
    (relative), cells, steps: [{cells, estimate, change}], estimator, seconds (wall, the
    whole adaptation)}; converged is False (reason
    ADAPT_FAILED (...)) when the tolerance was not reached within max_cells and max_steps.
    """
    arguments.check(scene=scene, guess=guess, amplitude=amplitude, comm=comm,
                    max_steps=max_steps)
    if isinstance(tol, bool) or not (isinstance(tol, (int, float)) and tol > 0 and
                                     math.isfinite(tol)):
        raise InputError(f"tol (--adapt) must be a positive tolerance, got {tol!r}")
    if scene.degree >= MAX_DEGREE:
        raise InputError(f"--adapt estimates with degree + 1: take --degree below {MAX_DEGREE}")
    if not (isinstance(max_cells, int) and scene.cells <= max_cells):
        raise InputError(f"the adaptive mesh budget {max_cells!r} must be at least --cells "
                         f"{scene.cells}")
    # a start from a profile (a Result, a sampled dict) gets a first mesh fitted to it;
    # the named guesses start on the scene's own mesh
    t0 = time.perf_counter()
    fitted = not isinstance(guess, str) and not scene.grading
    start = drivers.initial_guess(scene, guess, amplitude) if fitted else None
    first, retried = scene, []
    while True:
        verts = first_mesh(start, first.cells) if fitted else None
        res = drivers.solve(first, guess, amplitude, comm,
                        None if verts is None else ShapeSolver(first, comm, vertices=verts))
        if res.converged or 2 * first.cells > max_cells or first.cells >= 4 * scene.cells:
            break
        # a mesh too coarse for the start (a thin neck): twice the cells, at most twice
        retried.append(f"adapt: the first solve on {first.cells} cells did not converge "
                       f"({res.reason}); solved again on {2 * first.cells}")
        first = first.with_(cells=2 * first.cells)
    res.notes.extend(retried)
    steps = []
    why = None
    est = {q: math.nan for q in QUANTITIES}
    if scene.reduced_volume == 1 and scene.p_ext is None:
        return res  # the sphere: nothing to adapt (drivers.solve reports it exactly)
    previous = None
    while True:
        if not res.converged:
            why = f"the solve on {res.cells} cells did not converge ({res.reason})"
            est = {q: math.nan for q in QUANTITIES}
            break
        verts = vertices_of(res)
        found, rel, hi = estimate(scene, res, verts, comm)
        if found is None:
            why = (f"the degree-{scene.degree + 1} solve on {res.cells} cells did not converge "
                   f"({hi.reason})")
            est = {q: math.nan for q in QUANTITIES}
            break
        est = found
        step = {"cells": res.cells, "estimate": rel}
        if previous is not None:
            step["change"] = relative_error(res, {q: abs(getattr(res, q) - getattr(previous, q))
                                                  for q in ("p0", "p_ext")}, scene)
        steps.append(step)
        # accepted when below tol, and consistent with the last mesh: the change from it is
        # at most CONSISTENCY times the two estimates (on a mesh that does not resolve a
        # neck, P_k and P_(k+1) can agree on a wrong answer: measured 20x below the error
        # on 32 cells of a chain whose neck is 0.003 R)
        consistent = "change" in step and \
            step["change"] <= CONSISTENCY * (rel + steps[-2]["estimate"])
        if rel <= tol and consistent:
            break
        if len(steps) >= max_steps:
            why = f"{max_steps} adaptive steps"
            break
        if res.cells >= max_cells and rel > tol:
            why = f"the budget of {max_cells} cells"
            break
        target = SAFETY * tol
        if "change" in step and not consistent:  # the estimates are not yet reliable
            target = min(target, rel / 2 ** (2 * scene.degree))  # at least twice the cells
        new, _ = next_mesh(verts, indicator(hi), scene.degree, rel, target, max_cells)
        here = scene.with_(cells=len(new) - 1, grading=0.0)
        solver = ShapeSolver(here, comm, vertices=new)
        previous, res = res, drivers.solve(here, piecewise_guess(res), amplitude, comm, solver)
        if not res.converged and not isinstance(guess, str):  # again from the start
            res = drivers.solve(here, guess, amplitude, comm, solver)
    record = {"tol": tol, "converged": why is None, "cells": res.cells,
              "estimate": steps[-1]["estimate"] if steps else math.nan, "steps": steps,
              "estimator": f"|q(P{scene.degree}) - q(P{scene.degree + 1})| on the same mesh",
              "seconds": comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)}
    res.error_estimate = dict(est, adapt=record)
    if why is None:
        res.notes.append(f"adapted mesh: {res.cells} P{res.degree} cells in {len(steps)} "
                         f"steps, estimated relative error {record['estimate']:.1e} <= {tol:g}")
    else:
        res.notes.insert(0, f"adaptation stopped at {why}: estimated relative error "
                            f"{record['estimate']:.1e} is not below {tol:g}")
        if res.converged:
            res.converged, res.reason = False, f"ADAPT_FAILED ({res.reason})"
    return res


def adapt_results(results, scene, tol, comm=MPI.COMM_WORLD, max_cells=MAX_CELLS):
    """Every converged result solved again by adapt, started from itself (its first mesh
    is its own cell count, fitted to its profile), at its own parameter values (w, and
    Vhat unless the scene fixes p_ext). Results that did not converge, and the sphere,
    stay as they are. Returns (the results, True if every converged one adapted)."""
    out, ok = [], True
    for p in results:
        if not p.converged or p.reason == "SPHERE_AT_VHAT_1":
            out.append(p)
            continue
        here = scene.with_(reduced_volume=p.reduced_volume if scene.p_ext is None
                           else scene.reduced_volume, w=p.w, cells=p.cells, degree=p.degree,
                           grading=0.0)
        res = adapt(here, p, tol, comm=comm, max_cells=max(max_cells, p.cells))
        res.notes[:0] = [n for n in p.notes if n not in res.notes]  # where it came from
        ok &= res.converged
        out.append(res)
    return out, ok


def distinct(results, rtol):
    """results without repeats: two solutions of one scene on their own adapted meshes
    (whose profiles cannot be compared node by node) are one if p0, p_ext and the length
    agree to rtol relative. Keeps the first of each."""
    out = []
    for r in results:
        scale = max(1.0, abs(r.p0), abs(r.p_ext))
        if not any(r.converged and q.converged and abs(r.p0 - q.p0) <= rtol * scale
                   and abs(r.p_ext - q.p_ext) <= rtol * scale
                   and abs(r.length - q.length) <= rtol * r.length for q in out):
            out.append(r)
    return out


def adapt_branch(br, scene, tol, comm=MPI.COMM_WORLD, max_cells=MAX_CELLS):
    """branch --adapt (and diagram --adapt, per branch): adapt_results on every point;
    the branch is completed only if it was and every point adapted."""
    from ..io.results import Branch
    points, ok = adapt_results(br.points, scene, tol, comm, max_cells)
    return Branch(parameter=br.parameter, completed=bool(ok and br.completed), points=points,
                  folds=br.folds)

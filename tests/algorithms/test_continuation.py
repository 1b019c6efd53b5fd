"""Continuation in every named parameter, through the problem interface.

Each branch is checked against an independent route to the same shapes: the w and Vhat
branches, a solver of its own at each point (its own units), the paper's Table 1. A
branch that natural continuation cannot follow further says where and why it stopped.
"""

import math

import numpy as np
import pytest
from conftest import assert_parameter_derivatives
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver, branch, paper_tables, solve
from fenics_membrane.studies import drivers
from fenics_membrane.geometry import guesses
from fenics_membrane.core.scene import InputError
from fenics_membrane.core.solver import PARAMETERS


COMM = MPI.COMM_SELF


def _close(a, b, tol):
    return abs(a - b) <= tol * max(1.0, abs(b))


# -- the interface: dF/d(parameter) is the derivative of the residual ------------------------

SCENES = {  # one scene per variant, each with every term its parameters touch
    "given w, V": Scene(reduced_volume=0.7, w=1.5, c0=0.4, cells=12, degree=3),
    "given p_ext": Scene(reduced_volume=0.7, w=1.5, c0=0.4, p_ext=-12.0, cells=12, degree=3),
    "given J": Scene(reduced_volume=0.7, w=1.5, c0=0.4, angular_momentum=3.0, area=9.0,
                     cells=12, degree=3),
}


@pytest.mark.parametrize("variant", SCENES)
def test_parameter_derivative_is_the_residuals(variant):
    """derivative(name) = (F(p + h) - F(p - h)) / 2h at a fixed state, for every parameter
    the variant can vary (central differences: error h^2 of a smooth residual)."""
    sc = SCENES[variant]
    s = ShapeSolver(sc, COMM)
    s.set_guess(guesses.make("oblate", sc))
    X = s.state()
    names = [n for n in PARAMETERS if s.continuable(n) is None]
    assert len(names) == 6, names  # 8 minus the two the variant fixes as outcomes
    assert_parameter_derivatives(s, X, names)


def test_inner_product_does_not_grow_with_the_mesh():
    """<X, X> is the L2 norm on [0, 1] plus the reals: the same state on 16 and 64 cells
    has the same norm (to the interpolation error), unlike a vector's l2 norm."""
    norms = []
    for cells in (16, 64):
        s = ShapeSolver(Scene(cells=cells, degree=2), COMM)
        s.set_guess(guesses.make("oblate", s.scene))
        X = s.state()
        norms.append((s.norm(X), X.norm()))
    assert _close(norms[0][0], norms[1][0], 1e-3)
    assert norms[1][1] > 1.5 * norms[0][1]


def test_inner_product_is_the_fields_l2_product_plus_the_reals():
    """<X, Y> (one mat-vec in the states' layout) against the forms: int (psi_X psi_Y +
    kappa_X kappa_Y + r_X r_Y) dt, assembled from the two states as Functions, plus the
    dot product of the reals; symmetric; and a NaN comes back as NaN, without a warning."""
    import warnings

    import numpy as np
    import ufl
    from dolfinx import fem

    from fenics_membrane.core import compat
    s = ShapeSolver(Scene(cells=16, degree=2, w=2.0), COMM)
    rng = np.random.default_rng(7)
    X, Y = s.state(), s.state()
    X.getArray()[:] += rng.standard_normal(X.getLocalSize())
    Y.getArray()[:] = rng.standard_normal(Y.getLocalSize())
    u, v = fem.Function(s.W), fem.Function(s.W)
    for f, V in ((u, X), (v, Y)):
        f.x.array[: s.n_owned] = V.getArray(readonly=True)[: s.n_owned]
        f.x.scatter_forward()
    fields = COMM.allreduce(fem.assemble_scalar(compat.form(ufl.inner(u, v) * ufl.dx)))
    reals = float(np.dot(s._bcast_reals(X), s._bcast_reals(Y)))
    assert _close(s.inner(X, Y), fields + reals, 1e-13)
    assert s.inner(X, Y) == pytest.approx(s.inner(Y, X), rel=1e-14)
    X.getArray()[0] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(s.inner(X, Y))


def test_a_parameter_the_scene_fixes_as_an_outcome_is_refused():
    with pytest.raises(InputError, match="outcome"):
        drivers.branch(Scene(p_ext=-10.0), "reduced-volume", 0.7, 0.6, 0.1)
    with pytest.raises(InputError, match="given pressure"):
        drivers.branch(Scene(), "p-ext", -10.0, -11.0, 0.5)
    with pytest.raises(InputError, match="unknown continuation parameter"):
        drivers.branch(Scene(), "kappa", 1.0, 0.5, 0.1)


# -- branches in each parameter --------------------------------------------------------------

@pytest.mark.heavy
def test_c_kappa_to_zero_reaches_the_pure_fluid_of_table1():
    """From the elastic oblate shape at w = 1, Vhat = 0.67, c_kappa down to 0: the
    pure-fluid oblate of Table 1 (p0 -1.07, p_ext 0.36), the same to 1e-9 as the
    pure-fluid branch in Vhat from 0.95 (the route of demos/demo_pure_fluid.py)."""
    sc = Scene(reduced_volume=0.67, w=1.0, cells=32, degree=4, grading=0.8)
    _, (elastic,) = drivers.points_at(sc, [0.67], start=0.95, guess="oblate", comm=COMM)
    br = drivers.branch(sc, "c-kappa", 1.0, 0.0, 0.1, guess=elastic, comm=COMM)
    assert br.completed and all(p.converged for p in br.points)
    end = br.points[-1]
    assert end.c_kappa == 0.0
    table = paper_tables()["table1_fluid_oblate"]
    i = table["Vhat"].index(0.67)
    assert f"{end.p0:.3g}" == f"{table['p0'][i]:.3g}"
    assert f"{end.p_ext:.2g}" == f"{table['p_ext'][i]:.2g}"
    _, (fluid,) = drivers.points_at(sc.with_(c_kappa=0.0), [0.67], start=0.95, guess="oblate",
                                comm=COMM)
    assert _close(end.p0, fluid.p0, 1e-9) and _close(end.p_ext, fluid.p_ext, 1e-9)


@pytest.mark.heavy
def test_angular_momentum_branch_is_the_w_branch():
    """J from J0 (w = 0.5) to 3 J0 at Vhat = 0.75: every point has its J, and solved at its
    w with w given it has the same p0, p_ext and J to 1e-9."""
    sc = Scene(reduced_volume=0.75, cells=24, degree=4)
    start = solve(sc.with_(w=0.5), comm=COMM)
    J0 = start.angular_momentum
    targets = [J0, 1.5 * J0, 2 * J0, 3 * J0]
    Jsc = sc.with_(angular_momentum=J0, w=start.w)
    br = drivers.branch(Jsc, "angular-momentum", None, None, None, guess=start, comm=COMM,
                    values=targets)
    assert br.completed and len(br.points) == len(targets)
    for p, J in zip(br.points[1:], targets[1:]):
        assert _close(p.angular_momentum, J, 1e-9)
        q = solve(sc.with_(w=p.w), guess=p, comm=COMM)
        assert q.converged
        for k in ("p0", "p_ext", "angular_momentum"):
            assert _close(getattr(p, k), getattr(q, k), 1e-9), (k, getattr(p, k), getattr(q, k))
    assert br.points[-1].w > 2 * start.w  # it spun up


@pytest.mark.heavy
def test_p_ext_branch_passes_where_vhat_turns():
    """At a given pressure the stomatocyte branch passes its fold in Vhat (0.66085, where
    a branch in Vhat turns back) without a turn: Vhat rises and falls along it, and every
    point is the Vhat branch's shape at that Vhat (p0, p_ext to 1e-9)."""
    sc = Scene(reduced_volume=0.62, cells=48, degree=4)
    cup = solve(sc, guesses.sphere_harmonics({2: -0.2, 3: 0.2}, sc.area), comm=COMM)
    assert cup.converged
    arc = drivers.arclength(sc, "reduced-volume", 0.62, 0.8, 0.01, guess=cup, bounds=(0.55, 0.8),
                        max_points=40, comm=COMM)
    fold = arc.folds[0]
    at_fold = arc.points[fold["index"]]
    # p_ext is monotone through the fold: continue in it across the fold's value
    pe = [p.p_ext for p in arc.points]
    lo, hi = at_fold.p_ext - 1.0, at_fold.p_ext + 1.0
    assert min(pe) < lo and max(pe) > hi
    start = min((p for p in arc.points[: fold["index"]]), key=lambda p: abs(p.p_ext - lo))
    psc = sc.with_(p_ext=start.p_ext)
    br = drivers.branch(psc, "p-ext", start.p_ext, hi, 0.25, guess=start, comm=COMM)
    assert br.completed and all(p.converged for p in br.points)
    v = np.array([p.reduced_volume for p in br.points])
    top = int(np.argmax(v))
    assert 0 < top < len(v) - 1  # Vhat rises, then falls: it turned
    assert abs(v[top] - fold["reduced_volume"]) < 1e-3
    for p in br.points[1::2]:
        q = solve(sc.with_(reduced_volume=p.reduced_volume), guess=p, comm=COMM)
        assert q.converged
        assert _close(p.p0, q.p0, 1e-9) and _close(p.p_ext, q.p_ext, 1e-9)


@pytest.mark.heavy
def test_area_and_rho_branches_keep_the_scaling_laws():
    """A branch in the area (Vhat, w fixed) runs in the first scene's units; each point is
    what a solver built for that area finds (its own units). In rho at fixed w, each point
    is what a fresh solve at that rho gives. Both to 1e-9."""
    sc = Scene(reduced_volume=0.75, w=1.0, cells=24, degree=4)
    for name, stop, step in (("area", 2 * sc.area, sc.area / 2), ("rho", 3.0, 1.0)):
        br = drivers.arclength(sc, name, getattr(sc, name), stop, step, comm=COMM, max_points=12)
        assert br.completed, name
        for p in br.points[1:]:
            q = solve(sc.with_(**{name: getattr(p, name)}), guess=p, comm=COMM)
            assert q.converged
            assert _close(p.p0, q.p0, 1e-9) and _close(p.p_ext, q.p_ext, 1e-9), name


@pytest.mark.heavy
def test_arclength_in_c0_matches_natural_continuation():
    """The corrector of the extended system and Newton at a fixed parameter give the same
    shapes: an arclength branch in c0, each point solved again at its c0."""
    sc = Scene(reduced_volume=0.8, cells=24, degree=4)
    br = drivers.arclength(sc, "c0", 0.0, 1.0, 0.25, comm=COMM, max_points=12)
    assert br.completed and br.points[-1].c0 == 1.0
    for p in br.points[1:-1]:
        q = solve(sc.with_(c0=p.c0), guess=p, comm=COMM)
        assert _close(p.p0, q.p0, 1e-9) and _close(p.bending_energy, q.bending_energy, 1e-9)
    assert math.isfinite(br.points[-1].p0)


def test_branch_stop_is_diagnosed():
    """The first dumbbell branch at w = 4 stretches into a long tube as Vhat falls (L = 37
    at Vhat = 0.08); on a coarse mesh natural continuation stops where the mesh no longer
    resolves it, and the branch says where and why. Its open necks are measured."""
    scene = Scene(cells=32)
    pro = branch(scene, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate")
    spun = branch(scene.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=pro.points[-1])
    down = branch(scene.with_(w=4.0), "reduced_volume", 0.48, 0.05, 0.02, guess=spun.points[-1])
    assert not down.completed and not down.points[-1].converged
    assert all(p.converged for p in down.points[:-1])
    last = down.points[-2].reduced_volume
    assert "continuation stopped" in down.points[-1].notes[0] and f"{last:.10g}" in \
        down.points[-1].notes[0]
    at40 = [p for p in down.points if abs(p.reduced_volume - 0.40) < 1e-9][0]
    assert at40.necks and min(n["r"] for n in at40.necks) > 0.2 and not at40.notes

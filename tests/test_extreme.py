"""Stiff and extreme cases: each solved correctly or stopped with a clear diagnosis."""

import math

import numpy as np
import pytest
from conftest import TABLES, exact_vhat, matches_printed

from fenics_membrane import Scene, branch, points_at, solve
from fenics_membrane.diagnostics import shape_report


def test_vhat_1_is_the_sphere_with_undetermined_multipliers():
    res = solve(Scene(reduced_volume=1.0, cells=64))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1"
    assert abs(res.length - math.pi) < 1e-12 and abs(res.bending_energy - 8 * math.pi) < 1e-6
    assert res.p_ext == -2 * res.p0 and "p_ext = -2 p0 / R" in res.notes[0]


def test_vhat_1_rotating_has_no_equilibrium():
    res = solve(Scene(reduced_volume=1.0, w=1.0, cells=64))
    assert not res.converged and res.reason == "NO_EQUILIBRIUM_AT_VHAT_1"
    assert "not an equilibrium" in res.notes[0]


@pytest.mark.parametrize("w", [0.0, 2.0])
@pytest.mark.parametrize("shape", ["oblate", "prolate"])
def test_vhat_0999_direct_equals_continuation(shape, w):
    """Near the sphere the Jacobian is nearly singular; a direct solve from the spheroid
    and a branch from Vhat = 0.95 must find the same shape."""
    scene = Scene(reduced_volume=0.999, w=w, cells=64, degree=3)
    direct = solve(scene, shape)
    rest = branch(scene.with_(w=0.0), "reduced_volume", 0.95, 0.999, 0.01, guess=shape)
    cont = branch(scene, "w", 0, w, 1, guess=rest.points[-1]).points[-1] if w else rest.points[-1]
    assert direct.converged and cont.converged
    assert abs(direct.p0 - cont.p0) < 1e-9 * abs(cont.p0)
    assert abs(direct.p_ext - cont.p_ext) < 1e-9 * abs(cont.p_ext)
    assert (direct.p0 > 6) == (shape == "oblate") or w  # at w = 0: oblate above 6


def test_self_intersection_of_the_rotating_oblate_branch():
    """The oblate branch at w = 4 passes through itself between Vhat = 0.41 and 0.40."""
    scene = Scene(cells=128)
    rest = branch(scene, "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
    spun = branch(scene.with_(reduced_volume=0.51), "w", 0, 4, 1, guess=rest.points[-1])
    down = branch(scene.with_(w=4.0), "reduced_volume", 0.51, 0.40, 0.01, guess=spun.points[-1])
    assert rest.completed and spun.completed and down.completed
    at = {round(p.reduced_volume, 6): p for p in down.points}
    assert not at[0.41].self_intersecting and not at[0.41].notes
    assert at[0.40].self_intersecting and "intersects itself" in at[0.40].notes[0]
    # the poles have passed each other: the top of the dimple is below its bottom
    assert at[0.40].profile["z"][0] > at[0.40].profile["z"][-1]


def test_neck_detection():
    """A closing neck is reported; the open necks of the w = 4 dumbbell are measured."""
    # two unit spheres joined by a neck of radius 0.01 (an analytic profile)
    th = np.linspace(0, 2 * np.pi, 4001)
    r = np.abs(np.sin(th)) + 0.01 * np.exp(-((th - np.pi) / 0.05) ** 2)
    r[0] = r[-1] = 0
    z = -np.cos(th % np.pi) + 2 * (th > np.pi)
    rep = shape_report({"s": th, "r": r, "z": z}, radius=1.0)
    assert len(rep["necks"]) == 1 and abs(rep["necks"][0]["r"] - 0.01) < 2e-3
    assert "neck closing" in rep["notes"][0]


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


def test_fig5_first_dumbbell_branch():
    """Fig. 5: w = 0 prolate at Vhat = 0.48, spun up to w = 4, then continued in Vhat."""
    t = TABLES["fig5_dumbbell_I"]
    scene = Scene()
    pro = branch(scene, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate")
    spun = branch(scene.with_(reduced_volume=0.48), "w", 0, t["w"], 0.5, guess=pro.points[-1])
    completed, points = points_at(scene.with_(w=t["w"]), exact_vhat(t["Vhat"]), 0.48,
                                  spun.points[-1])
    assert pro.completed and spun.completed and completed
    for p, p0, pe in zip(points, t["p0"], t["p_ext"]):
        assert matches_printed(p.p0, p0), (p.reduced_volume, p.p0, p0)
        assert matches_printed(p.p_ext, pe), (p.reduced_volume, p.p_ext, pe)


def test_grading_restores_the_rate_at_steep_pole_layers():
    """Pure-fluid prolate at Vhat = 0.4 (psi_s(0) = 7.2): uniform P4 meshes see the pole
    layer late; grading 0.8 gives h^8 from 16 cells on."""
    base = points_at(Scene(w=1, c_kappa=0, cells=128, degree=3), [0.4], 0.95, "prolate")[1][0]
    ref = solve(Scene(reduced_volume=0.4, w=1, c_kappa=0, cells=256, degree=4, grading=0.8), base)
    err = {}
    for a in (0.0, 0.8):
        for n in (16, 32):
            res = solve(Scene(reduced_volume=0.4, w=1, c_kappa=0, cells=n, degree=4, grading=a),
                        base)
            err[a, n] = abs(res.p0 - ref.p0) / ref.p0
    assert math.log2(err[0.8, 16] / err[0.8, 32]) > 6.5
    assert err[0.8, 32] < 1e-2 * err[0.0, 32]

"""At and near the sphere (Vhat -> 1): the sphere with its undetermined multipliers, no rotating
equilibrium at Vhat = 1, the same shape directly and by continuation at 0.999 where the
Jacobian is nearly singular, and the paper's start (sphere + 0.1 S2) picking the branch,
with p_ext -> -2 p0."""

import math

import pytest

from fenics_membrane import Scene, branch, solve


def test_vhat_1_is_the_sphere_with_undetermined_multipliers():
    res = solve(Scene(reduced_volume=1.0, cells=64))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1"
    assert abs(res.length - math.pi) < 1e-12 and abs(res.bending_energy - 8 * math.pi) < 1e-6
    assert res.p_ext == -2 * res.p0 and "p_ext = -2 p0 / R" in res.notes[0]


def test_sphere_on_a_coarse_mesh_is_not_a_spurious_solution():
    """solve --reduced-volume 1 --cells 8: the sphere is exact (no Newton step); its
    interpolation's closure residual, 1.6e-5 on P2/8, is not 'Newton converged to a
    spurious discrete solution' (which would make it NOT CONVERGED, CLOSURE_FAILED,
    exit 1)."""
    from fenics_membrane import Scene, solve
    res = solve(Scene(reduced_volume=1.0, cells=8, degree=2))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1", res.summary()
    assert not any("spurious" in n for n in res.notes), res.notes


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


VALUES = [0.99, 0.995, 0.999, 0.9999]


@pytest.mark.parametrize("amplitude, p0_099", [(-0.1, 6.17), (0.1, 5.74)])
def test_sphere_s2_start_picks_the_branch(amplitude, p0_099):
    br = branch(Scene(), "reduced_volume", None, None, None, guess="sphere-s2",
                amplitude=amplitude, values=VALUES)
    assert br.completed
    first = br.points[0]
    assert abs(first.p0 - p0_099) < 0.005
    # oblate: flatter than the sphere, so the height is below the equatorial diameter
    height = max(first.profile["z"]) - min(first.profile["z"])
    width = 2 * max(first.profile["r"])
    assert (height < width) == (amplitude < 0)
    # p_ext + 2 p0 tends to 0 (on the sphere p_ext = -2 p0 / R), linearly in 1 - Vhat
    gaps = [abs(p.p_ext + 2 * p.p0) for p in br.points]
    assert all(a > b for a, b in zip(gaps, gaps[1:]))
    assert gaps[-1] < 13 * (1 - VALUES[-1])

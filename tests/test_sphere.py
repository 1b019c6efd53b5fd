"""Near the sphere: the paper's start (sphere + 0.1 S2) picks the branch, and p_ext -> -2 p0."""

import pytest

from fenics_membrane import Scene, branch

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

"""Rotation and the pure fluid: Table 1's pure-fluid rows and Fig. 4's sweep in w."""

import math

import numpy as np
import pytest
from conftest import TABLES, exact_vhat, matches_printed, printed_tolerance

from fenics_membrane import Scene, branch, points_at, solve

@pytest.mark.parametrize("name, guess", [("table1_fluid_oblate", "oblate"),
                                         ("table1_fluid_prolate", "prolate")])
def test_table1_pure_fluid(name, guess):
    t = TABLES[name]
    scene = Scene(w=t["w"], c_kappa=t["c_kappa"])
    completed, points = points_at(scene, exact_vhat(t["Vhat"]), 0.95, guess)
    assert completed and "bending" not in points[0].terms
    for p, p0, pe in zip(points, t["p0"], t["p_ext"]):
        assert matches_printed(p.p0, p0), (p.reduced_volume, p.p0, p0)
        assert matches_printed(p.p_ext, pe), (p.reduced_volume, p.p_ext, pe)


@pytest.fixture(scope="module")
def disc_at_rest():
    """The oblate-biconcave (disc) shape at Vhat = 0.51, w = 0, from Vhat = 0.95."""
    br = branch(Scene(cells=64, degree=4), "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
    assert br.completed
    return br.points[-1]


def test_fig4_disc_continued_in_w(disc_at_rest):
    """Fig. 4: the disc branch at Vhat = 0.51 from w = 0 to 128, within 1% of the paper.

    The paper's finite differences lose digits at large w: our P4/64 values agree
    with P4/128 to 3e-9 relative up to w = 128 (p0 = -16775.160, p_ext = 3078.11; the
    paper prints 3081 there).
    """
    t = TABLES["fig4_disc_w_sweep"]
    br = branch(Scene(reduced_volume=0.51, cells=64, degree=4), "w", 0, 128, 4,
                guess=disc_at_rest, values=sorted(set(np.arange(0, 129, 4.0)) | set(t["w"])))
    assert br.completed
    at = {p.w: p for p in br.points}
    for w, p0, pe in zip(t["w"], t["p0"], t["p_ext"]):
        # 1%, or half a unit in the last printed digit where fewer digits are printed
        # (p_ext = -18 at w = 4 is ours -18.257)
        for ours, paper in ((at[w].p0, p0), (at[w].p_ext, pe)):
            assert abs(ours - paper) <= max(0.01 * abs(paper), printed_tolerance(paper)), \
                (w, ours, paper)
    assert abs(at[128].p0 + 16775.160) < 0.01 and "centrifugal" in at[128].terms


@pytest.mark.parametrize("area", [1e-3, 1e3])
def test_scaling_remark_with_rotation(area):
    """Gamma -> Gamma/R, p0 -> R^2 p0, p_ext -> R^3 p_ext, w -> R^2 w (the paper's remark)."""
    R = math.sqrt(area / (4 * math.pi))
    unit = solve(Scene(reduced_volume=0.8, w=4.0, cells=64, degree=3), "oblate")
    scaled = solve(Scene(reduced_volume=0.8, w=4.0 / R**2, area=area, cells=64, degree=3),
                   "oblate")
    assert unit.converged and scaled.converged
    assert abs(scaled.p0 * R**2 / unit.p0 - 1) < 1e-10
    assert abs(scaled.p_ext * R**3 / unit.p_ext - 1) < 1e-10
    assert abs(scaled.length / R / unit.length - 1) < 1e-10
    assert abs(scaled.moment_of_inertia / R**4 / unit.moment_of_inertia - 1) < 1e-10

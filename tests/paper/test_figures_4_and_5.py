"""The paper's rotating shapes: Fig. 4's disc at Vhat = 0.51 continued in w to 128, and Fig. 5's
first dumbbell branch at w = 4."""

import numpy as np
import pytest
from conftest import TABLES, exact_vhat, matches_printed, printed_tolerance

from fenics_membrane import Scene, branch, points_at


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

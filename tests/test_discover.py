"""Deflation finds distinct solutions at one (w, Vhat); two of them are the paper's."""

import numpy as np
import pytest
from conftest import TABLES, matches_printed

from fenics_membrane import Scene, points_at, solve
from fenics_membrane.deflation import discover


@pytest.fixture(scope="module")
def found():
    return discover(Scene(reduced_volume=0.85, w=4.0, cells=128))


def test_discover_finds_several_distinct_solutions(found):
    assert len(found) >= 4
    p0 = np.array([r.p0 for r in found])
    assert np.min(np.abs(p0[:, None] - p0[None, :]) + np.eye(len(p0)) * 1e9) > 1e-3
    for r in found:  # each is a solution of the undeflated problem too
        again = solve(Scene(reduced_volume=0.85, w=4.0, cells=128), r)
        assert again.converged and again.newton_iterations <= 2
        assert abs(again.p0 - r.p0) < 1e-8 * max(1, abs(r.p0))


def _continued_to(found, table, vhat):
    """The found solution whose continuation from 0.85 matches the table at vhat."""
    t = TABLES[table]
    sc = Scene(reduced_volume=0.85, w=4.0, cells=128)
    for r in found:
        ok, pts = points_at(sc, vhat, 0.85, r)
        if ok and all(matches_printed(p.p0, t["p0"][t["Vhat"].index(v)]) and
                      matches_printed(p.p_ext, t["p_ext"][t["Vhat"].index(v)])
                      for p, v in zip(pts, vhat)):
            return r
    return None


def test_the_sand_watch_of_fig7_is_among_them(found):
    """The solution from the prolate spheroid, continued in Vhat, is Fig. 7's sand watch
    at Vhat = 0.666 to 0.804. Two entries differ, ours converged to 1e-5 (P4/64 = P4/128):
    at 0.85 p_ext = -35.834 (printed -35.9); at 0.62 p0 = 2.8653 (printed 2.88), where the
    neck is nearly closed (r = 0.034), p0 changes by 25 per unit Vhat and the neck
    pinches off at Vhat = 0.6143."""
    assert _continued_to(found, "fig7_sand_watch", [0.804, 0.758, 0.712, 0.666]) is not None


def test_the_first_oblique_shape_of_fig8_is_among_them(found):
    """A solution from the sphere plus S4, continued in Vhat, is Fig. 8's first oblique
    branch from Vhat = 0.95 down to 0.55. Below, the shape grows more necks (four at 0.45,
    six at 0.35) and ours differ from the printed values: at 0.45 p_ext = -95.81 (printed
    -95.7), at 0.35 p0 = 29.14 (printed 29.0)."""
    assert _continued_to(found, "fig8_oblique_I", [0.95, 0.75, 0.65, 0.55]) is not None

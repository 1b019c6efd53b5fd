"""What the shape diagnostics report (fenics_membrane/geometry/diagnostics.py): necks (one neck
however its lowest point is sampled, a closing one noted) and a branch's self-intersection."""

import numpy as np

from fenics_membrane import Scene, branch
from fenics_membrane.geometry.diagnostics import shape_report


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


def test_a_neck_whose_lowest_point_falls_between_two_nodes_is_one_neck():
    """diagnostics._necks: an up-down symmetric neck sampled with its bottom between two
    nodes has two equal minima and round-off's bump between them: one neck (a four-neck
    prolate at w = 0, Vhat = 0.6 was reported with five, and the completeness check missed
    it); a slightly asymmetric sampling of it is one neck too, and two necks separated by
    a real rise stay two."""
    from fenics_membrane.geometry.diagnostics import NECK_DEPTH, _necks
    s = np.linspace(0.0, 1.0, 401)
    r = np.sin(np.pi * s) * (1 - 0.8 * np.exp(-((s - 0.5) / 0.05) ** 2))
    i = 200  # the neck's bottom: replace it by two equal nodes and a tiny bump between
    twin = np.concatenate([r[:i], [r[i], r[i] + 1e-14, r[i]], r[i + 1:]])
    assert len(_necks(r, 1.0)) == 1
    assert len(_necks(twin, 1.0)) == 1
    tilted = twin.copy()
    tilted[i + 2] += 1e-15
    assert len(_necks(tilted, 1.0)) == 1
    two = np.sin(np.pi * s) * (1 - 0.8 * np.exp(-((s - 0.4) / 0.04) ** 2)
                               - 0.8 * np.exp(-((s - 0.6) / 0.04) ** 2))
    assert len(_necks(two, 1.0)) == 2 and NECK_DEPTH < 0.1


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

"""Pseudo-arclength continuation passes folds; the stomatocyte branch and its energy."""

import pytest

from fenics_membrane import Scene, branch, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.drivers import arclength
from fenics_membrane.studies.energy import crossings


SCENE = Scene(reduced_volume=0.59, cells=48, degree=4)


@pytest.fixture(scope="module")
def stomatocyte():
    """An up-down asymmetric start (sphere - 0.2 S2 + 0.2 S3) gives the stomatocyte."""
    res = solve(SCENE, guesses.sphere_harmonics({2: -0.2, 3: 0.2}, SCENE.area))
    assert res.converged and abs(res.p0 - 2.5174316) < 1e-6
    z = res.profile["z"]
    assert z[-1] - z[0] < 0.2 * (max(z) - min(z))  # the inner pole sits low: a cup
    return res


@pytest.fixture(scope="module")
def through_fold(stomatocyte):
    br = arclength(SCENE, "reduced_volume", 0.59, 0.8, 0.01, guess=stomatocyte,
                   bounds=(0.55, 0.8), max_points=60)
    assert all(p.converged for p in br.points)
    return br


# The located fold of the stomatocyte branch (P4/48), not the largest sampled point at step
# 0.01 (0.6529): natural continuation converges up to 0.6608 on this branch.
FOLD = 0.66085032


def test_arclength_passes_the_stomatocyte_fold(through_fold):
    """The stomatocyte branch turns at Vhat = 0.66085; pseudo-arclength turns with it
    (natural continuation in Vhat cannot: beyond the fold it jumps to another branch)."""
    (fold,) = through_fold.folds
    assert fold["located"] and abs(fold["reduced_volume"] - FOLD) < 1e-5
    upper, lower = through_fold.pieces()
    assert upper.values("reduced_volume").max() == pytest.approx(fold["reduced_volume"])
    # past the fold the branch runs back to smaller Vhat with lower energy
    assert lower.points[-1].reduced_volume < 0.6 and \
        lower.points[-1].bending_energy < upper.points[0].bending_energy - 1
    # each point is a solution of the natural problem at its own Vhat
    p = lower.points[2]
    again = solve(SCENE.with_(reduced_volume=p.reduced_volume), p)
    assert again.converged and abs(again.p0 - p.p0) < 1e-8 * max(1, abs(p.p0))


def test_fold_located_independently_of_the_step(stomatocyte, through_fold):
    """The fold is a turning point of Vhat along the branch, located by solves around the
    sampled extreme (continuation.locate_fold), not a sampled point: steps 0.01 and 0.005 give the
    same fold to 1e-5, above every sampled Vhat; natural continuation converges just below
    it on the same branch."""
    fine = arclength(SCENE, "reduced_volume", 0.59, 0.8, 0.005, guess=stomatocyte,
                     bounds=(0.585, 0.8), max_points=80)
    (a,), (b,) = through_fold.folds, fine.folds
    assert a["located"] and b["located"]
    assert abs(a["reduced_volume"] - b["reduced_volume"]) < 1e-5
    sampled = [p.reduced_volume for i, p in enumerate(fine.points) if i != b["index"]]
    assert b["reduced_volume"] > max(sampled)
    f = fine.points[b["index"]]
    below = solve(SCENE.with_(reduced_volume=f.reduced_volume - 1e-4), f)
    assert below.converged and abs(below.bending_energy - f.bending_energy) < 1e-2


def test_oblate_stomatocyte_energy_crossing(through_fold):
    """Seifert et al. (1991): the oblate and stomatocyte energies cross at Vhat = 0.592; this
    project and two independent codes give 0.5912 (0.591189: P4 on 48 and 96 cells agree to
    3e-8 when both branches are sampled every 5e-4 around the crossing; the cubic through
    the arclength points at ds = 0.01 is within 1e-6 of that, at ds = 0.005 within 5e-5)."""
    oblate = branch(SCENE, "reduced_volume", 0.95, 0.55, 0.01, guess="oblate")
    found = [v for piece in through_fold.pieces() for v in crossings(oblate, piece)]
    assert len(found) == 1 and abs(found[0] - 0.592) < 0.002
    assert abs(found[0] - 0.5912) < 5e-5  # to the four digits of the independent references


def test_arclength_matches_natural_continuation_away_from_folds():
    sc = Scene(cells=48, degree=4)
    arc = arclength(sc, "w", 0.0, 4.0, 0.5, guess=solve(sc.with_(reduced_volume=0.75)),
                    bounds=(0.0, 4.0))
    assert arc.completed and not arc.folds and arc.points[-1].w == pytest.approx(4.0)
    nat = solve(sc.with_(reduced_volume=0.75, w=4.0), arc.points[-2])
    assert abs(arc.points[-1].p0 - nat.p0) < 1e-9 * abs(nat.p0)

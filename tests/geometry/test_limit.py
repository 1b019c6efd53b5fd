"""The limit pass (fenics_membrane/geometry/limit.py): closed components, their compositions
(limit shapes) and the starts they give, against exact spheres and the independent shooting
scan (fenics_membrane/references/scan.py) at w = 4, Vhat = 0.48, where the scan's p0 = 31.704
(necks of 0.002 R) is an embedded solution that of discover's passes only this one reaches."""

import math

import numpy as np
import pytest
from conftest import NECK_PAIR_BOX
from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.geometry import limit


W, VHAT = 4.0, 0.48

# a part of limit.BOX about the neck-pair chain's limit shape (the whole box costs ~12 s)
BOX = {"kappa0": limit.BOX["kappa0"], "p0": (28.0, 36.0, 5), "p_ext": (-160.0, -130.0, 4)}


@pytest.mark.parametrize("a", [0.5, 0.8])
def test_a_sphere_shot_from_its_pole_closes(a):
    """At rest a sphere of radius a solves the shape equation when p_ext = -2 p0 / a (its
    bending terms cancel): shot from its pole with kappa(0) = 2 / a it comes back to the
    axis closed (h = 0 to the Runge-Kutta error) with the sphere's area and volume;
    kappa(0) 1% off either way does not close, and h takes both signs there."""
    p0 = 3.0
    k = 2 / a * np.array([1.0, 0.99, 1.01])
    T = limit.shoot(k, np.full(3, p0), np.full(3, -2 * p0 / a), 0.0)
    assert T["valid"].all()
    h = T["h"]
    assert abs(h[0]) < 1e-6
    assert h[1] * h[2] < 0 and min(abs(h[1:])) > 100 * abs(h[0])
    assert abs(T["A"][0] / (4 * math.pi * a**2) - 1) < 1e-4
    assert abs(T["V"][0] / (4 / 3 * math.pi * a**3) - 1) < 1e-4


def test_only_the_plain_helfrich_scenes_at_fixed_volume_are_composed():
    assert limit.composable(Scene(reduced_volume=VHAT, w=W))
    for other in (dict(c0=1.0), dict(reduced_area_difference=1.05), dict(p_ext=-10.0),
                  dict(angular_momentum=2.0), dict(c_kappa=0.0)):
        sc = Scene(reduced_volume=VHAT, w=W, **other)
        assert not limit.composable(sc) and limit.starts(sc, box=BOX) == []


@pytest.fixture(scope="module")
def neck_pair_chain():
    """The scan's p0 = 31.704 at (4, 0.48), scanned once for the tests that use it."""
    pytest.importorskip("scipy")
    from fenics_membrane.references.scan import scan
    return next(t for t in scan(W, VHAT, box=NECK_PAIR_BOX)[0]
                if t["embedded"] and abs(t["p0"] - 31.704) < 1e-2)


def test_the_scanned_neck_pair_chain_is_near_its_limit_shape(neck_pair_chain):
    """The scan's p0 = 31.704 (an up-down symmetric solution of the scan's own shooting,
    necks of 0.002 R) is, but for its necks, a pear-like end, a squat middle piece and the
    end's mirror image: among the compositions found there is an X + Y + X' whose p0 and
    p_ext lie within 0.2% of the scan's, whose X has the scan's pole curvature within 2%,
    and whose X and Y have the areas of the scan's pieces between its necks within 1%."""
    s = neck_pair_chain
    prof = s["profile"]
    necks = [i for i in range(1, len(prof["r"]) - 1) if prof["r"][i] < 0.01
             and prof["r"][i] <= prof["r"][i - 1] and prof["r"][i] <= prof["r"][i + 1]]
    assert len(necks) == 2
    ds = np.diff(prof["s"])
    dA = 2 * math.pi * 0.5 * (prof["r"][1:] + prof["r"][:-1]) * ds
    area_end, area_mid = dA[:necks[0]].sum(), dA[necks[0]:necks[1]].sum()
    found = [c for c in limit.compositions(W, VHAT, box=BOX) if c["arrangement"] == "X+Y+X'"
             and abs(c["p0"] / s["p0"] - 1) < 2e-3 and abs(c["p_ext"] / s["p_ext"] - 1) < 2e-3
             and abs(c["kappa0"][0] / s["kappa0"] - 1) < 2e-2]
    assert len(found) == 1
    comps = limit.closed_components(np.array(found[0]["kappa0"]), np.full(2, found[0]["p0"]),
                                    np.full(2, found[0]["p_ext"]), W**2)
    for (cs, _, cr, _), area in zip(comps, (area_end, area_mid)):
        A = (2 * math.pi * 0.5 * (cr[1:] + cr[:-1]) * np.diff(cs)).sum()
        assert abs(A / area - 1) < 1e-2


def test_the_limit_pass_finds_the_neck_pair_chain(neck_pair_chain):
    """From the limit shape's start (its necks opened) Newton on discover's mesh (P2, 256
    cells) lands on the scan's solution's image there (the FEM solved from the scanned
    profile: p0 = 31.961, the neck unresolved); and that solution, adapted
    (fenics_membrane/studies/adapt.py, P4 to 1e-8), is the scan's own: p0 = 31.704242 to 1e-6."""
    from fenics_membrane.algorithms import deflation
    from fenics_membrane.geometry import guesses
    from fenics_membrane import solve
    from fenics_membrane.studies.adapt import adapt
    from fenics_membrane.core.solver import ShapeSolver
    s = neck_pair_chain
    scene = Scene(reduced_volume=VHAT, w=W, cells=256, degree=2)
    ref = solve(scene, guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], W))
    assert ref.converged
    starts = limit.starts(scene, box=BOX)
    assert starts and all(label.startswith("limit shape ") for label, _ in starts)
    solver = ShapeSolver(scene, MPI.COMM_SELF)
    found = []
    deflation.search(solver, deflation.Deflation(solver), starts, 1, 40,
                     lambda res, X, label: found.append(res) or True, plain=True)
    hit = [r for r in found if abs(r.p0 - ref.p0) <= 1e-6 * ref.p0
           and len(r.necks) == len(ref.necks)]
    assert len(hit) == 1 and not (hit[0].self_intersecting or hit[0].crosses_axis)
    fine = adapt(scene.with_(cells=64, degree=4), hit[0], tol=1e-8, comm=MPI.COMM_SELF)
    assert fine.converged
    assert abs(fine.p0 - s["p0"]) <= 1e-6 * s["p0"]
    assert abs(min(n["r"] for n in fine.necks) / s["neck_r"] - 1) < 1e-3

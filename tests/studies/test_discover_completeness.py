"""discover against the independent shooting scan (fenics_membrane/references/scan.py), at two scenes.

The scan (SciPy only) runs here on a box of (kappa(0), p0, p_ext) at each scene; every
embedded solution it finds must be among discover's results: solved in the FEM from its
scanned profile on discover's mesh (the reference there; a thin neck's p0 differs from
the scan's by the mesh error), it agrees with one of them in p0 to 1e-6 and in its
necks. The full boxes are benchmarks/accuracy/completeness.py (docs/discover.md's counts). For time the
sand watches (DiscoverOptions' sand_watch) are left out, and the seeded rippled starts
(its ripples) are cut to the first 50 draws of the second set at w = 4 and left
out at w = 0; the rest of the search is discover's own: the named
starts, the bead chains and the waves of psi with their tensions, plain Newton then
deflation from each, the eigenmode rounds, the limit pass and the fold pass. At rest a
second box holds sand watches (p0 = 13.79, 16.41) that no start left here reaches: the
fold pass (discover.fold_starts) finds 13.79 from 16.41 through their fold at Vhat =
0.620. At w = 4 the box about p0 = 31.704 (necks of 0.002 R) holds what only the limit
pass (fenics_membrane/geometry/limit.py) reaches.

The crinkled three-neck chains at w = 4 (p0 = 44.316 and 61.280), which no start at w = 4
reaches, are one branch in w (a fold at w = 15.21); the rotation pass
(discover.rotation_starts) reaches both from discover's starts at w = 8. In Vhat each is
a segment without folds between two neck pinches (benchmarks/trace_missed.py).
"""

import pytest
from conftest import NECK_PAIR_BOX
from mpi4py import MPI


pytest.importorskip("scipy")

from fenics_membrane.references.scan import match, scan  # noqa: E402

from fenics_membrane import DiscoverOptions, Scene  # noqa: E402
from fenics_membrane.studies import discover  # noqa: E402
from fenics_membrane.algorithms import deflation  # noqa: E402

# the seeded rippled starts cut to the first 50 draws of the second set (for time)
CUT_RIPPLES = tuple((50,) + r[1:] for r in DiscoverOptions().ripples[1:])

CELLS, DEGREE = 256, 2

# boxes around Fig. 5's dumbbell and the three-bulb chains at w = 4 (the scan's Newton
# leaves the box: what it finds is what is checked), and Table 1's prolate and the sand
# watches at w = 0
BOXES = {(4.0, 0.48): [{"kappa0": (4.5, 6.5, 11), "p0": (14.0, 19.0, 11),
                        "p_ext": (-90.0, -65.0, 11)}],
         (0.0, 0.6): [{"kappa0": (4.0, 8.5, 19), "p0": (8.5, 10.0, 16), "p_ext": (-32.0, -29.0, 13)},
                      {"kappa0": (-3.0, -0.5, 11), "p0": (11.5, 17.5, 13),
                       "p_ext": (-58.0, -38.0, 11)}]}


def _check(w, vhat, ripples, also=()):
    """also: more scanned solutions to find."""
    scanned = list(also)
    for box in BOXES[(w, vhat)]:  # the solutions of all boxes, each once
        scanned += [s for s in scan(w, vhat, box=box)[0]
                    if not any(abs(s["p0"] - t["p0"]) <= 1e-8 * max(1, abs(s["p0"])) for t in scanned)]
    embedded = [s for s in scanned if s["embedded"]]
    assert len(embedded) >= 2
    options = DiscoverOptions(ripples=ripples, sand_watch=())
    # for time without the rotation pass (which none of these boxes needs; it is checked
    # by test_rotation_pass_reaches_the_crinkled_chains)
    found = discover.discover(Scene(reduced_volume=vhat, w=w, cells=CELLS, degree=DEGREE),
                               comm=MPI.COMM_SELF, passes=("eigenmodes", "rest", "limit", "fold"),
                               options=options)
    membranes = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    rows = match(scanned, membranes, w, vhat, CELLS, DEGREE)
    for s, ref, hit in rows:
        print(f"scan p0 {s['p0']:.6f} ({s['necks']} necks) FEM {ref.p0:.6f}: "
              f"{'found' if hit else 'MISSED'}")
    assert all(ref.converged for _, ref, _ in rows)
    assert [s["p0"] for s, _, hit in rows if hit is None] == []
    for r in found:  # each a converged solution of the scene
        assert deflation.valid(r, Scene(reduced_volume=vhat, w=w))


@pytest.mark.heavy
def test_discover_finds_the_scanned_solutions_at_w4():
    # and the neck-pair chain p0 = 31.704, which only the limit pass reaches (the scan's
    # Newton leaves its box for p0 = 24.526 too, which these cut rippled starts miss)
    neck_pair = [t for t in scan(4.0, 0.48, box=NECK_PAIR_BOX)[0]
                 if t["embedded"] and abs(t["p0"] - 31.704) < 1e-2]
    assert len(neck_pair) == 1
    _check(4.0, 0.48, CUT_RIPPLES, also=neck_pair)


@pytest.mark.heavy
def test_discover_finds_the_scanned_solutions_at_rest():
    _check(0.0, 0.6, ())


# The crinkled three-neck chains discover misses at w = 4, Vhat = 0.48 (docs/discover.md:
# p0 = 44.316 and 61.280), each in a small box of the scan: (kappa(0), p0, p_ext) ranges.
MISSED_BOXES = {"44.316": {"kappa0": (10.5, 12.0, 7), "p0": (43.0, 45.5, 7),
                           "p_ext": (-201.0, -196.0, 7)},
                "61.280": {"kappa0": (-12.0, -10.5, 7), "p0": (60.0, 62.5, 7),
                           "p_ext": (-272.0, -266.0, 7)}}


@pytest.mark.parametrize("label", sorted(MISSED_BOXES))
def test_missed_chain_is_a_segment_between_pinches(label):
    """Why no continuation from a known branch reaches the crinkled chains: the scanned
    solution, solved in the FEM from its profile and followed by pseudo-arclength in Vhat
    both ways within [0.40, 0.70], has no fold there, and at both ends of its embedded
    stretch a neck closes (narrower than diagnostics.NECK_CLOSED R, or the branch
    pinches off through the axis): a segment between two limit shapes, joined to no
    other branch of embedded membranes by a fold. In w it runs to w = 0 without a fold
    and embedded (benchmarks/trace_missed.py prints the branches)."""
    from fenics_membrane.studies import drivers
    from fenics_membrane.geometry import guesses
    from fenics_membrane import solve
    from fenics_membrane.geometry.diagnostics import NECK_CLOSED
    w, vhat = 4.0, 0.48
    s = [t for t in scan(w, vhat, box=MISSED_BOXES[label])[0] if t["embedded"]]
    assert len(s) == 1 and s[0]["necks"] == 3
    s = s[0]
    scene = Scene(reduced_volume=vhat, w=w, cells=CELLS, degree=DEGREE)
    res = solve(scene, guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], w))
    assert res.converged and abs(res.p0 - s["p0"]) < 1e-4 * s["p0"]
    R = scene.radius
    for stop in (0.70, 0.40):
        br = drivers.arclength(scene, "reduced_volume", vhat, stop, 0.005, res, comm=MPI.COMM_SELF,
                           max_points=120, bounds=(0.40, 0.70))
        assert not br.folds
        pts = [p for p in br.points if p.converged and not p.self_intersecting]
        end = pts[-1]
        pinched = any("pinched off" in n for n in br.points[-1].notes)
        assert pinched or min(n["r"] for n in end.necks) < NECK_CLOSED * R, stop
        # and between, the necks are open: the branch is embedded all along
        assert all(not p.crosses_axis for p in pts)
    br = drivers.arclength(scene, "w", w, 0.0, 0.05, res, comm=MPI.COMM_SELF, max_points=120,
                       bounds=(0.0, w + 4))
    assert br.completed and not br.folds
    assert all(p.converged and not (p.self_intersecting or p.crosses_axis) for p in br.points)


@pytest.mark.heavy
def test_rotation_pass_reaches_the_crinkled_chains():
    """The rotation pass (discover.rotation_starts) reaches the two crinkled chains that
    discover's starts at w = 4 miss: the scan's solutions in MISSED_BOXES, solved in the
    FEM from their scanned profiles on discover's mesh, are among the solutions Newton
    finds at w = 4 from the pass's starts (generic starts at w = 8, the rippled ones cut
    to the first 50 draws of the second set and no sand watches, as above; each solution
    found there continued in w back to 4)."""
    from fenics_membrane.core.solver import ShapeSolver
    w, vhat = 4.0, 0.48
    scanned = [s for box in MISSED_BOXES.values() for s in scan(w, vhat, box=box)[0]
               if s["embedded"]]
    assert len(scanned) == 2
    options = DiscoverOptions(ripples=CUT_RIPPLES, sand_watch=())
    scene = Scene(reduced_volume=vhat, w=w, cells=CELLS, degree=DEGREE)
    starts = discover.rotation_starts(scene, options=options)
    solver = ShapeSolver(scene, MPI.COMM_SELF)
    found = []
    deflation.search(solver, deflation.Deflation(solver), starts, 4, 40,
                     lambda res, X, label: found.append(res) or True, plain=True)
    membranes = [r for r in found if not (r.self_intersecting or r.crosses_axis)]
    rows = match(scanned, membranes, w, vhat, CELLS, DEGREE)
    assert all(ref.converged for _, ref, _ in rows)
    assert [s["p0"] for s, _, hit in rows if hit is None] == []
    for r in found:
        assert deflation.valid(r, Scene(reduced_volume=vhat, w=w))


def test_rotation_pass_reaches_the_neck_pair_chain_only_from_its_point_at_8():
    """Why the rotation pass misses the scan's p0 = 31.704 (the limit pass finds it:
    tests/geometry/test_limit.py) while its return leg
    would reach it. The scanned solution, solved in the FEM from its profile on discover's
    mesh (the reference) and followed in w by pseudo-arclength, opens its necks to at most
    0.13 R, at a fold between w = 9.5 and 10.5 (not at w = 8 or 12: the branch never
    reaches w = 12), and crosses the pass's w' = 8 before it. From that crossing as the one
    start at w' (rotation_starts' own search and continuation back in w), Newton at w = 4
    lands on the reference: only the basin at w' is missing. The shape at w' = 8 lies
    outside the box of discover's rippled starts: |a_2| of its tangent angle's sine series
    (psi - pi t = sum_k a_k sin 2 k pi t) exceeds every amplitude of DiscoverOptions' ripples."""
    import numpy as np

    from fenics_membrane.studies import drivers
    from fenics_membrane.geometry import guesses
    from fenics_membrane import solve
    from fenics_membrane.core.solver import ShapeSolver
    w, vhat = 4.0, 0.48
    # the scan's Newton leaves the box too (to p0 = 24.526): the one near 31.704
    s = [t for t in scan(w, vhat, box=NECK_PAIR_BOX)[0]
         if t["embedded"] and abs(t["p0"] - 31.704) < 1e-2]
    assert len(s) == 1 and s[0]["necks"] == 3
    s = s[0]
    scene = Scene(reduced_volume=vhat, w=w, cells=CELLS, degree=DEGREE)
    ref = solve(scene, guesses.from_profile(s["profile"], s["length"], s["p0"], s["p_ext"], w))
    assert ref.converged and abs(ref.p0 - s["p0"]) < 0.02 * s["p0"]
    R = scene.radius
    br = drivers.arclength(scene, "w", w, 20.0, 0.05, ref, comm=MPI.COMM_SELF, max_points=120,
                       bounds=(2.0, 20.0))
    located = [f for f in br.folds if f.get("located")]
    assert located and 9.5 < located[0]["w"] < 10.5
    pts = [p for p in br.points if p.converged]
    assert max(p.w for p in pts) < 12.0
    assert max(min(n["r"] for n in p.necks) for p in pts) < 0.13 * R
    at8 = discover.crossings(br, "w", 8.0)
    assert at8 and at8[0].w < located[0]["w"]
    g = at8[0].guess()
    tt = np.linspace(0, 1, 4001)
    dev = np.interp(tt, g["t"], g["psi"]) - np.pi * tt
    trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 deprecates trapz (1.24 lacks trapezoid)
    a2 = 2 * trapz(dev * np.sin(4 * np.pi * tt), tt)
    assert abs(a2) > max(r[2] for r in DiscoverOptions().ripples)
    starts = discover.rotation_starts(scene, starts=[("the branch at w = 8", g)])
    assert starts
    solver = ShapeSolver(scene, MPI.COMM_SELF)
    found = []
    deflation.search(solver, deflation.Deflation(solver), starts, 1, 4,
                     lambda res, X, label: found.append(res) or True, plain=True)
    assert any(abs(r.p0 - ref.p0) <= 1e-6 * ref.p0 and len(r.necks) == len(ref.necks)
               for r in found)

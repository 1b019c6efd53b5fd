"""Branch points on m = 0 and branch switching (fenics_membrane/studies/bifurcation.py), P4 on 32
cells: the symmetry-breaking pitchfork of Fig. 5's branch (w = 4) and the asymmetric pair
it starts; at w = 0 the oblate branch's pitchfork, whose new branch is the stomatocyte
branch, and that branch's fold, classified as a fold; at w = 0 with spontaneous curvature
the prolate branch's pear pitchfork (none at c0 = 0), found again by BC and ADE. On 2 MPI
ranks the branch points, the switched pair and the parity spectrum equal serial (every
assert there is collective).

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import math

import numpy as np
import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import Branch, Scene, branch, solve
from fenics_membrane.studies import bifurcation as bif


C = MPI.COMM_SELF


@pytest.mark.heavy
def test_parity_and_turns():
    """The classification's two tests on exact samples: u(L - s) = -+ u(s), and a turn of
    the sampled parameter."""
    s = np.linspace(0.0, 3.0, 41)
    assert bif.parity(s, np.cos(math.pi * s / 3)) == "odd"  # cos(pi - x) = -cos x
    assert bif.parity(s, np.sin(math.pi * s / 3)) == "even"
    assert bif.parity(s, np.cos(math.pi * s / 3) + 0.01) == "none"
    v = np.array([0.60, 0.62, 0.64, 0.63, 0.61])
    assert bif._turns(v, 1, 2) == 2 and bif._turns(v, 2, 3) == 2  # the extreme sample
    assert bif._turns(v, 0, 1) is None and bif._turns(v, 3, 4) is None  # monotone around


@pytest.fixture(scope="module")
def fig5_branch():
    """Fig. 5's dumbbell branch (w = 4) from 0.58 to 0.63, P4/32, by the demo's route (the
    prolate at rest at Vhat = 0.48, spun up to w = 4, then continued in Vhat)."""
    coarse = Scene(cells=32, degree=4)
    rest = branch(coarse, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate", comm=C)
    spun = branch(coarse.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1],
                  comm=C)
    scene = coarse.with_(reduced_volume=0.48, w=4.0)
    near = branch(scene, "reduced_volume", None, None, None, guess=spun.points[-1], comm=C,
                  values=[0.48, 0.53, 0.58, 0.59, 0.60, 0.61, 0.62, 0.63])
    assert rest.completed and spun.completed and near.completed
    near.points = near.points[2:]  # 0.58 .. 0.63
    return scene, near


@pytest.fixture(scope="module")
def fig5_pitchfork(fig5_branch):
    scene, br = fig5_branch
    return scene, br, bif.branch_points(br, scene=scene, comm=C)


@pytest.mark.heavy
def test_fig5_pitchfork_detected_and_classified(fig5_pitchfork):
    """One index change on Fig. 5's branch from 0.58 to 0.63: the m = 0 index goes 0 -> 1 at
    Vhat = 0.6184458 (docs/stability.md, P4 on 32 and 64 cells), a symmetry-breaking pitchfork (the
    null vector is up-down odd; the parameter does not turn). Checked independently of
    the regula falsi: the index on either side of the located value, 1e-6 away."""
    scene, br, events = fig5_pitchfork
    assert len(events) == 1
    e = events[0]
    print(f"Fig. 5 branch: {e['kind']} at Vhat = {e['value']:.9f} (index {e['index_before']} "
          f"-> {e['index_after']}, null vector {e['symmetry']}, eigenvalue {e['eigenvalue']:.1e})")
    assert (e["kind"], e["symmetry"], e["index_before"], e["index_after"]) == (
        "pitchfork", "odd", 0, 1)
    assert abs(e["value"] - 0.6184458) < 1e-7 and e["between"] == [3, 4]
    u, s = np.array(e["null_vector"]["u"]), np.array(e["null_vector"]["s"])
    # at the branch point the Jacobian is singular in the odd direction: Newton leaves an
    # odd component of 1e-7 in the shape, and 3e-6 of even part in the null vector
    assert np.max(np.abs(u + np.interp(s[-1] - s, s, u))) < bif.PARITY_TOL
    assert np.max(np.abs(u - np.interp(s[-1] - s, s, u))) > 0.5
    assert bif.asymmetry(e["solution"]) < 1e-6
    side = {}
    for dv in (-1e-6, 1e-6):
        res = solve(scene.with_(reduced_volume=e["value"] + dv), guess=e["solution"], comm=C)
        assert res.converged
        side[dv] = bif.m0_indices([res], comm=C)[0]
    assert side == {-1e-6: 0, 1e-6: 1}
    assert bif.jsonable(events)[0]["solution"]["converged"] is True


@pytest.mark.heavy
def test_fig5_switched_pair(fig5_pitchfork):
    """The new branch: below the pitchfork, a pair of up-down asymmetric dumbbells (not the
    symmetric solution of the same Vhat), mirror images of each other (the same p0 and
    p_ext, r_+(s) = r_-(L - s)), each converged (SNES and the result's own checks); the
    asymmetry grows as sqrt(Vhat* - Vhat) (the pitchfork's normal form); at Vhat = 0.60
    p0 = 11.8036 (an independent estimate: 11.80; P4/64 gives the same to 1e-8)."""
    scene, br, events = fig5_pitchfork
    side, pair = bif.switch(scene, events[0], comm=C)
    assert side == -1
    halves = bif.follow(scene, side, pair, 0.60, ds=0.005, comm=C)
    vstar = events[0]["value"]
    sym = {round(p.reduced_volume, 9): p for p in br.points}
    for h in halves:
        assert h.completed and not h.folds and all(p.converged for p in h.points)
        assert all(bif.asymmetry(p) > 1e-2 for p in h.points)
        # the pitchfork's normal form: asymmetry^2 proportional to Vhat* - Vhat nearby
        c = [bif.asymmetry(p) ** 2 / (vstar - p.reduced_volume) for p in h.points[:2]]
        print(f"asymmetry^2 / (Vhat* - Vhat) = {c[0]:.4f}, {c[1]:.4f}")
        assert abs(c[0] / c[1] - 1) < 0.05
    plus, minus = halves[0].points[-1], halves[1].points[-1]
    print(f"asymmetric pair at Vhat = 0.60: p0 = {plus.p0:.8f}, {minus.p0:.8f} (independently "
          f"11.80), p_ext = {plus.p_ext:.8f}; symmetric branch p0 = {sym[0.6].p0:.8f}")
    assert abs(plus.reduced_volume - 0.6) < 1e-9 and abs(minus.reduced_volume - 0.6) < 1e-9
    assert abs(plus.p0 - minus.p0) < 1e-9 * plus.p0
    assert abs(plus.p_ext - minus.p_ext) < 1e-9 * abs(plus.p_ext)
    assert abs(plus.p0 - 11.80) < 0.005 and abs(plus.p0 - sym[0.6].p0) > 0.1
    s, r = (np.array(plus.profile[k]) for k in ("s", "r"))
    r_minus = np.interp(s[-1] - s, np.array(minus.profile["s"]), np.array(minus.profile["r"]))
    assert np.max(np.abs(r - r_minus)) < 1e-8 and np.max(np.abs(r - r[::-1])) > 1e-2


@pytest.mark.heavy
def test_w0_oblate_pitchfork_to_the_stomatocyte_fold():
    """w = 0: the oblate branch loses stability at Vhat = 0.51044 to an up-down odd mode
    (the docs' stability table: 0.5104), a pitchfork; the branch switched from it is the
    stomatocyte branch (the docs', through p0 = 2.5174 at 0.59), which turns at its fold
    (0.66085032 on P4/48, docs/stability.md), found here without a start file and classified as a
    fold (index 1 -> 0, parameter turning), not a branch point."""
    scene = Scene(cells=32, degree=4)
    ob = branch(scene, "reduced_volume", None, None, None, guess="oblate", comm=C,
                values=[0.95, 0.75, 0.6, 0.55, 0.53, 0.51, 0.49])
    assert ob.completed
    events = bif.branch_points(ob, scene=scene, comm=C)
    assert [(e["kind"], e["symmetry"], e["index_before"], e["index_after"]) for e in events] \
        == [("pitchfork", "odd", 0, 1)]
    vstar = events[0]["value"]
    print(f"w = 0 oblate branch: pitchfork at Vhat = {vstar:.8f}")
    assert abs(vstar - 0.5104) < 1e-4
    side, pair = bif.switch(scene, events[0], comm=C)
    assert side == 1 and all(p.klass == "stomatocyte" for p in pair)
    sto = bif.follow(scene, side, pair[:1], 0.8, ds=0.01, comm=C, max_points=20,
                     max_ds=0.01)[0]
    assert len(sto.folds) == 1 and sto.folds[0]["located"]
    folds = bif.branch_points(sto, scene=scene, comm=C)
    print(f"stomatocyte branch: {folds}")
    assert len(folds) == 1
    f = folds[0]
    assert (f["kind"], f["index_before"], f["index_after"], f["symmetry"]) == ("fold", 1, 0, "none")
    # docs/stability.md: 0.66085032 (P4/48, from the harmonics start); P4/32 from that start: 0.66085027
    assert f["value"] == sto.folds[0]["reduced_volume"] and abs(f["value"] - 0.6608503) < 1e-6
    # without the located fold (a branch given as samples), the turn of the sampled
    # parameter still makes it a fold, at the extreme sample
    k = sto.folds[0]["index"]
    bare = Branch(sto.parameter, sto.completed, sto.points[:k] + sto.points[k + 1:])
    (g,) = bif.branch_points(bare, scene=scene, comm=C)
    assert (g["kind"], g["located"], g["index_before"], g["index_after"]) == ("fold", False, 1, 0)
    assert g["value"] == max(p.reduced_volume for p in bare.points)
    # the docs' stomatocyte (its start at 0.59: p0 = 2.51743157, P4/48): the same branch
    at59 = solve(scene.with_(reduced_volume=0.59), comm=C,
                 guess=min(sto.points[:k], key=lambda p: abs(p.reduced_volume - 0.59)))
    assert at59.converged and abs(at59.p0 - 2.51743157) < 1e-7


@pytest.mark.heavy
def test_cli_branch_points(tmp_path):
    """branch --branch-points: one line per index change, and "branch_points" in the JSON
    (each with its solution), which Branch.load still reads; refused where the m = 0
    operator at fixed w is not the one (exit 2, one line)."""
    import json
    import subprocess
    import sys
    from conftest import ROOT
    out = tmp_path / "oblate.json"
    run = lambda *a: subprocess.run([sys.executable, "-m", "fenics_membrane", "branch", *a],
                                    capture_output=True, text=True, cwd=ROOT, timeout=600)
    p = run("--from", "0.95", "--to", "0.49", "--step", "0.08", "--cells", "24", "--degree", "4",
            "--branch-points", "--json", str(out))
    assert p.returncode == 0, p.stderr
    lines = [line for line in p.stdout.splitlines() if line.startswith("m = 0 index")]
    assert len(lines) == 1 and "symmetry-breaking pitchfork at reduced_volume = 0.5104" in lines[0]
    d = json.loads(out.read_text())
    (e,) = d["branch_points"]
    assert (e["kind"], e["symmetry"], e["index_before"], e["index_after"]) == ("pitchfork", "odd", 0, 1)
    assert abs(e["value"] - 0.51044) < 1e-4 and e["solution"]["converged"] is True
    back = Branch.load(str(out))
    assert len(back.points) == len(d["points"]) and back.extra["branch_points"] == d["branch_points"]
    p = run("--from", "0.95", "--to", "0.9", "--step", "0.05", "--c-kappa", "0", "--w", "1",
            "--branch-points")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--branch-points" in p.stderr
    # BC and ADE are taken (their m = 0 operator: tests/algorithms/test_ade_stability_fd.py;
    # their pitchforks: test_bc_and_ade_find_the_sc_pitchfork)
    p = run("--from", "0.95", "--to", "0.93", "--step", "0.01", "--area-difference", "1.025",
            "--alpha", "3", "--guess", "prolate", "--cells", "16", "--degree", "4",
            "--branch-points")
    assert p.returncode == 0, p.stderr
    assert "no change of the m = 0 index along the branch" in p.stdout


# -- pears: the prolate branch at w = 0 with spontaneous curvature -------------------------

PEAR_C0 = 2.5  # c0 R; benchmarks/accuracy/pear.py tabulates c0 R = 0 .. 4


@pytest.mark.heavy
def test_no_pear_pitchfork_at_c0_zero():
    """c0 = 0, w = 0: the prolate branch's lowest up-down odd m = 0 eigenvalue stays far from
    zero (benchmarks/accuracy/pear.py: its minimum along 0.99 .. 0.5 is 24.52 at Vhat = 0.819 on P4/32
    and P4/64), so no pear branch starts on it; every eigenvector is odd or even."""
    from fenics_membrane.core.solver import ShapeSolver
    from fenics_membrane.algorithms.stability import Stability
    scene = Scene(cells=24, degree=4)
    br = branch(scene, "reduced_volume", None, None, None, guess="prolate", comm=C,
                values=[0.99, 0.95, 0.9, 0.85, 0.82, 0.78, 0.7, 0.6, 0.5])
    assert br.completed
    solver, st, low = ShapeSolver(scene, C), None, []
    for p in br.points:
        assert solve(scene.with_(reduced_volume=p.reduced_volume), p, comm=C,
                     solver=solver).converged
        st = st or Stability(solver)
        st.update()
        sp = bif.parity_spectrum(st, 4)
        assert all(q in ("odd", "even") for _, q in sp), sp
        low.append(min(x for x, q in sp if q == "odd"))
    print("lowest odd m = 0 eigenvalue along the c0 = 0 prolate branch:", np.round(low, 3))
    assert min(low) > 20 and abs(min(low) - 24.52) < 0.1


@pytest.fixture(scope="module")
def pear_pitchforks():
    """c0 R = 2.5: the prolate branch from 0.98 to 0.71 and its index changes, P4 on 16, 32
    and 64 cells."""
    out = {}
    for cells in (16, 32, 64):
        scene = Scene(c0=PEAR_C0, cells=cells, degree=4)
        br = branch(scene, "reduced_volume", 0.98, 0.71, 0.01, guess="prolate", comm=C)
        assert br.completed
        out[cells] = scene, br, bif.branch_points(br, scene=scene, tol=1e-10, comm=C)
    return out


@pytest.mark.heavy
def test_pear_pitchfork_detected_converged_and_switched(pear_pitchforks):
    """One index change along the c0 R = 2.5 prolate branch: a pitchfork (odd null vector,
    index 0 -> 1 downward) at Vhat* = 0.7211142 whose location converges with the mesh
    (P4/16, 32, 64: the 32-cell value within 1e-8 of the 64-cell one, 100 times closer than
    the 16-cell value); checked by the index on either side 1e-6 away. Its new branch lies
    above Vhat*: a mirror pair of pears (the same p0, r+(s) = r-(L - s)), up-down asymmetric
    with asymmetry^2 proportional to Vhat - Vhat* (the normal form)."""
    values = {}
    for cells, (_, _, events) in pear_pitchforks.items():
        assert [(e["kind"], e["symmetry"], e["index_before"], e["index_after"])
                for e in events] == [("pitchfork", "odd", 0, 1)], (cells, events)
        values[cells] = events[0]["value"]
    print("c0 R = 2.5 pitchfork Vhat on P4/16, 32, 64:", values)
    d16, d32 = abs(values[16] - values[64]), abs(values[32] - values[64])
    assert d32 < 1e-8 and d32 < d16 / 100, (d16, d32)
    assert abs(values[64] - 0.7211142) < 1e-6
    scene, br, (e,) = pear_pitchforks[32]
    side = {}
    for dv in (-1e-6, 1e-6):
        res = solve(scene.with_(reduced_volume=e["value"] + dv), guess=e["solution"], comm=C)
        assert res.converged and bif.asymmetry(res) < 1e-6
        side[dv] = bif.m0_indices([res], comm=C)[0]
    assert side == {-1e-6: 1, 1e-6: 0}
    up, pair = bif.switch(scene, e, comm=C)
    assert up == 1 and all(p.klass == "pear" for p in pair)
    plus, minus = pair
    assert abs(plus.p0 - minus.p0) < 1e-9 * abs(plus.p0)
    s, r = (np.array(plus.profile[k]) for k in ("s", "r"))
    r_minus = np.interp(s[-1] - s, np.array(minus.profile["s"]), np.array(minus.profile["r"]))
    assert np.max(np.abs(r - r_minus)) < 1e-8 and np.max(np.abs(r - r[::-1])) > 1e-2
    (h,) = bif.follow(scene, up, pair[:1], e["value"] + 0.01, ds=0.002, comm=C)
    assert h.completed and not h.folds
    vstar = e["value"]
    c = [bif.asymmetry(p) ** 2 / (p.reduced_volume - vstar) for p in h.points[:2]]
    print(f"pear: asymmetry {bif.asymmetry(plus):.4f} at Vhat* + {plus.reduced_volume - vstar:.4f}, "
          f"asymmetry^2 / (Vhat - Vhat*) = {c[0]:.4f}, {c[1]:.4f}")
    assert all(bif.asymmetry(p) > 0.05 for p in h.points) and abs(c[0] / c[1] - 1) < 0.05


@pytest.mark.heavy
def test_bc_and_ade_find_the_sc_pitchfork(pear_pitchforks):
    """BC and ADE (c0 = 0) through the SC pitchfork shape: an SC shape at c0 is the BC (and
    ADE) shape of its own area difference with mu = c_kappa c0, and an odd mode changes
    neither A, V nor M, so the three models' odd m = 0 spectra agree there and --branch-
    points must find the same pitchfork, on their own branches (at fixed Delta a0): it does,
    to 1e-9 in Vhat, with pears on its upper side as in SC."""
    import math
    scene, br, (e,) = pear_pitchforks[32]
    vstar = e["value"]
    shape = solve(scene.with_(reduced_volume=vstar), e["solution"], comm=C)
    da, k = shape.reduced_area_difference, 2.0 * math.pi / (4 * scene.area)  # alpha = 2
    for model, extra in (("BC", dict(reduced_area_difference=da)),
                         ("ADE", dict(reduced_area_difference=da + PEAR_C0 / k / (8 * math.pi),
                                      alpha=2.0))):
        sc = Scene(cells=32, degree=4, **extra)
        g = shape.guess()
        g["mu"], g["p0"] = PEAR_C0, g["p0"] - PEAR_C0**2 / 2
        start = solve(sc.with_(reduced_volume=vstar - 0.01), g, comm=C)
        assert start.converged and start.model == model
        own = branch(sc, "reduced_volume", None, None, None, guess=start, comm=C,
                     values=[vstar - 0.01, vstar - 0.005, vstar + 0.005, vstar + 0.01])
        (x,) = bif.branch_points(own, comm=C)  # the scene from its points: the model kept
        print(f"{model}: {bif.summary(x)}; SC {vstar:.10f}")
        assert (x["kind"], x["symmetry"]) == ("pitchfork", "odd")
        assert abs(x["value"] - vstar) < 1e-9
        assert abs(x["solution"].area_difference_multiplier - PEAR_C0) < 1e-5
        up, pair = bif.switch(sc, x, comm=C)
        assert up == 1 and all(0.05 < bif.asymmetry(p) < 0.2 for p in pair)
        assert all(p.model == model for p in pair)


def _pitchfork(comm):
    """The w = 0 oblate branch's pitchfork and the first points of its new branch."""
    scene = Scene(cells=24, degree=4)
    ob = branch(scene, "reduced_volume", None, None, None, guess="oblate", comm=comm,
                values=[0.95, 0.75, 0.6, 0.55, 0.53, 0.51, 0.49])
    ob.points = ob.points[4:]  # 0.53, 0.51, 0.49
    events = bif.branch_points(ob, scene=scene, comm=comm)
    side, pair = bif.switch(scene, events[0], comm=comm)
    return events, side, pair


def _on_both(f):
    """f on all ranks, then on each rank alone; a failure on one rank must not hang the
    other."""
    try:
        return f(MPI.COMM_WORLD), f(MPI.COMM_SELF)
    except Exception as e:
        assert_collective(False, msg=f"{type(e).__name__}: {e}")
        raise


@pytest.mark.mpi
def test_branch_points_on_two_ranks_equal_serial():
    par, ser = _on_both(_pitchfork)
    (ep, sp, pp), (es, ss, ps) = par, ser
    same = len(ep) == len(es) == 1 and sp == ss
    a, b = ep[0], es[0]
    same &= all(a[k] == b[k] for k in ("kind", "symmetry", "index_before", "index_after", "between"))
    same &= abs(a["value"] - b["value"]) < 1e-10
    same &= all(x.converged and y.converged and abs(x.p0 - y.p0) < 1e-9 * abs(y.p0)
                and abs(bif.asymmetry(x) - bif.asymmetry(y)) < 1e-8 for x, y in zip(pp, ps))
    assert_collective(same, msg=f"parallel {a['value']} {[p.p0 for p in pp]} != serial "
                                f"{b['value']} {[p.p0 for p in ps]}")


def _parity_spectrum(comm):
    """The lowest m = 0 eigenvalues with their parities on the c0 R = 2.5 prolate at 0.75."""
    from fenics_membrane import solve
    from fenics_membrane.core.solver import ShapeSolver
    from fenics_membrane.algorithms.stability import Stability
    scene = Scene(c0=2.5, cells=24, degree=4)
    br = branch(scene, "reduced_volume", None, None, None, guess="prolate", comm=comm,
                values=[0.98, 0.9, 0.8, 0.75])
    solver = ShapeSolver(scene.with_(reduced_volume=0.75), comm)
    assert solve(solver.scene, br.points[-1], comm=comm, solver=solver).converged
    return bif.parity_spectrum(Stability(solver), 4)


@pytest.mark.mpi
def test_parity_spectrum_on_two_ranks_equals_serial():
    """bif.parity_spectrum (eigenvectors gathered from every rank) on 2 ranks equals serial."""
    par, ser = _on_both(_parity_spectrum)
    same = [q for _, q in par] == [q for _, q in ser] and {"odd", "even"} <= {q for _, q in ser}
    same &= all(abs(a - b) < 1e-8 * abs(b) for (a, _), (b, _) in zip(par, ser))
    assert_collective(same, msg=f"parallel {par} != serial {ser}")

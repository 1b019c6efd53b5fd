"""The phase diagram (fenics_membrane/studies/phase.py): the rule at one grid point
(point_state), the lazy stability that picks what full stability picks, and the resting line
(Seifert et al.'s prolate, oblate, stomatocyte), with a row's steps between coarse grid points
and the carry pass that brings a state to the next row."""

from types import SimpleNamespace

import pytest

from fenics_membrane.studies.phase import point_state


def _sol(klass, H, w, I, stable_w, stable_J, index_w=(0, 0), index_J=(0, 0), embedded=True):
    modes = [0, 1]
    return SimpleNamespace(
        converged=True, self_intersecting=not embedded, crosses_axis=False, klass=klass,
        bending_energy=H, energy=H, w=w, moment_of_inertia=I, angular_momentum=w * I,
        effective_energy=H - w**2 / 2 * I, p0=1.0, p_ext=-2.0,
        stability={"modes": modes, "stable_fixed_w": stable_w, "stable_fixed_J": stable_J,
                   "fixed_w": {str(m): {"index": n} for m, n in zip(modes, index_w)},
                   "fixed_J": {str(m): {"index": n} for m, n in zip(modes, index_J)}})


def test_lowest_energy_among_the_stable_and_the_energy_of_each_ensemble():
    """At fixed w the state minimises F_w = H - w^2 I / 2 over the solutions stable at fixed
    w; at fixed J it minimises E_J = H + w^2 I / 2 over those stable at fixed J: with
    w = 1 the two rules pick different shapes here."""
    a = _sol("oblate", H=40.0, w=1.0, I=10.0, stable_w=True, stable_J=True)   # F 35, E 45
    b = _sol("prolate", H=38.0, w=1.0, I=8.0, stable_w=True, stable_J=True)   # F 34, E 42
    c = _sol("pear", H=30.0, w=1.0, I=9.0, stable_w=False, stable_J=False,
             index_w=(1, 0), index_J=(1, 0))                                    # lowest, unstable
    d = _sol("bead chain", H=20.0, w=1.0, I=9.0, stable_w=True, stable_J=True, embedded=False)
    at_w = point_state([a, b, c, d], "w", 1.0, 0.7)
    assert at_w["class"] == "prolate" and at_w["energy"] == 34.0
    assert at_w["solutions"] == 3 and at_w["stable_solutions"] == 2
    a2 = _sol("oblate", H=40.0, w=1.0, I=2.0, stable_w=True, stable_J=True)   # F 39, E 41
    at_J = point_state([a2, b, c], "angular_momentum", 8.0, 0.7)
    assert at_J["class"] == "oblate" and at_J["energy"] == 41.0
    at_w2 = point_state([a2, b, c], "w", 1.0, 0.7)
    assert at_w2["class"] == "prolate"


def test_no_stable_state_names_the_lowest_unstable_mode():
    c = _sol("pear", H=30.0, w=1.0, I=9.0, stable_w=False, stable_J=False,
             index_w=(0, 2), index_J=(0, 1))
    e = _sol("oblate", H=50.0, w=1.0, I=9.0, stable_w=False, stable_J=True, index_w=(1, 0))
    p = point_state([c, e], "w", 1.0, 0.6)
    assert p["class"] == "pear" and p["unstable_mode"] == 1 and "non-axisymmetric" in p["note"]
    q = point_state([c, e], "angular_momentum", 9.0, 0.6)
    assert q["class"] == "oblate" and q["stable_fixed_J"] and "unstable_mode" not in q
    assert point_state([], "w", 1.0, 0.6)["converged"] is False


@pytest.mark.heavy
def test_w0_line_prolate_oblate_stomatocyte():
    """At rest the ground state is prolate above the oblate/prolate energy crossing (0.6511),
    oblate down to the oblate/stomatocyte crossing (0.5912) and a stomatocyte below
    (Seifert, Berndl and Lipowsky 1991 print 0.652 and 0.592): found without a start file,
    each stable (P4/48: on 32 cells the stomatocyte past its fold is not resolved below
    0.581)."""
    from mpi4py import MPI

    from fenics_membrane import Scene
    from fenics_membrane.studies.phase import phase
    ph = phase(Scene(cells=48, degree=4), [0.7, 0.62, 0.57], w_values=[0.0],
               comm=MPI.COMM_SELF, modes=2, search_every=1)
    got = {p["reduced_volume"]: (p["class"], p["stable_fixed_w"]) for p in ph["points"]}
    assert got == {0.7: ("prolate", True), 0.62: ("oblate", True), 0.57: ("stomatocyte", True)}


def test_a_coarse_grid_row_steps_in_between():
    """From the grid 0.8, 0.6, 0.5 at rest, the row's diagram also stops at 0.7
    (PhaseOptions().row_step = 0.1), and the line is Seifert's: prolate, oblate, stomatocyte, each
    stable. Without the step between (row_step = 0.2) the row has no stomatocyte at 0.5,
    and its state there is the prolate (P4/48)."""
    from mpi4py import MPI

    from fenics_membrane import Scene
    from fenics_membrane.studies import phase as P
    assert P.row_values([0.8, 0.6, 0.5]) == pytest.approx([0.8, 0.7, 0.6, 0.5], abs=1e-15)
    assert P.row_values([0.7, 0.65, 0.6]) == [0.7, 0.65, 0.6]
    ph = P.phase(Scene(cells=48, degree=4), [0.8, 0.6, 0.5], w_values=[0.0],
                 comm=MPI.COMM_SELF, modes=2)
    assert len(ph["row_values"]) == 4
    got = [(p["reduced_volume"], p["class"], p["stable_fixed_w"]) for p in ph["points"]]
    assert got == [(0.8, "prolate", True), (0.6, "oblate", True), (0.5, "stomatocyte", True)]


@pytest.mark.heavy
def test_the_carry_pass_brings_the_resting_stomatocyte_to_w_1():
    """The rows of a phase diagram are independent diagrams: from Vhat = 0.95 down, the
    w = 1 row finds no stomatocyte at 0.5, and its state there was the oblate (P4/48).
    the docs' earlier table). The w = 0 row holds the stomatocyte; continued to w = 1 at
    Vhat = 0.5 by the carry pass (phase._carry_sweeps) it is stable there, with less F
    than the oblate, and is the state."""
    from mpi4py import MPI

    from fenics_membrane import Scene
    from fenics_membrane.studies.phase import phase
    vhats = [round(0.95 - 0.05 * i, 2) for i in range(10)]
    ph = phase(Scene(cells=48, degree=4), vhats, w_values=[0.0, 1.0], comm=MPI.COMM_SELF,
               modes=2)
    at = {(p["w"], p["reduced_volume"]): p for p in ph["points"]}
    assert (at[0.0, 0.5]["class"], at[0.0, 0.5]["stable_fixed_w"]) == ("stomatocyte", True)
    p = at[1.0, 0.5]
    assert (p["class"], p["stable_fixed_w"]) == ("stomatocyte", True) and p["carried"] >= 1
    assert ph["carry_sweeps"] >= 1


def _picks(rows):
    return [(r["class"], r["energy"], r["stable_fixed_w"], r["stable_fixed_J"],
             r.get("unstable_mode")) for r in rows]


class _Fake:
    """A Lazy whose attach sets the stored stability and whose index says nothing (or,
    with index=True, the lowest unstable mode of the stored stability)."""

    def __init__(self, index=False):
        self.use_index, self.calls = index, []

    def attach(self, p):
        p.stability = p.truth
        self.calls.append(p)

    def index(self, p, fixed):
        if not self.use_index:
            return None
        bad = [m for m in p.truth["modes"] if p.truth["fixed_" + fixed][str(m)]["index"] > 0]
        return bad[0] if bad else -1

    def attached(self, p):
        return False

    def release(self):
        pass


def test_lazy_stability_picks_what_full_stability_picks_in_energy_order():
    """point_state with lazy: stability in order of the axis's energy up to the first
    stable one gives the pick of stability on all; here the lowest is unstable, so two are
    checked of three (three at fixed J, where only the highest is stable), and where none
    is stable all are and the least-energy one is reported with its full stability."""
    def make():
        a = _sol("oblate", H=40.0, w=1.0, I=10.0, stable_w=True, stable_J=True)
        b = _sol("prolate", H=38.0, w=1.0, I=8.0, stable_w=True, stable_J=False,
                 index_J=(0, 1))
        c = _sol("pear", H=30.0, w=1.0, I=9.0, stable_w=False, stable_J=False,
                 index_w=(1, 0), index_J=(1, 0))
        for p in (a, b, c):
            p.truth = p.stability
        return [a, b, c]
    for axis in ("w", "angular_momentum"):
        full = point_state(make(), axis, 1.0, 0.7)
        for index in (False, True):
            fake = _Fake(index)
            lazy = point_state(make(), axis, 1.0, 0.7, fake)
            assert _picks([lazy]) == _picks([full])
            assert lazy["checked"] == (2 if axis == "w" else 3)
            # with the index, the unstable ones need no full stability
            assert len(fake.calls) == (1 if index else lazy["checked"])
            unstable = [p for p in make() if not p.truth["stable_fixed_w"]]
            assert _picks([point_state(unstable, axis, 1.0, 0.7, _Fake(index))]) == \
                _picks([point_state(unstable, axis, 1.0, 0.7)])


def test_lazy_stability_equals_full_stability_on_a_diagram():
    """The identity on real solutions: a rest diagram over Vhat 0.75, 0.6 (P4/24, the
    deflated Newton capped at 20 iterations), stability attached to every embedded solution
    at the grid points and lazily: the same state at both points, the lazy one checking
    fewer; and Lazy.index (the inertia count alone) names, for every solution, the lowest
    unstable mode of the full stability at both fixed w and fixed J."""
    from mpi4py import MPI

    from fenics_membrane import Scene
    from fenics_membrane.studies import diagram
    from fenics_membrane.studies.phase import Lazy, _embedded, attach_all
    vs = [0.75, 0.6]
    d = diagram.diagram(Scene(cells=24, degree=4, reduced_volume=0.75), "reduced_volume", vs,
                        comm=MPI.COMM_SELF, max_it=20, rounds=0)
    at = {v: [p for b in d["branches"] for p in b["points"] if abs(p.reduced_volume - v) < 1e-9]
          for v in vs}
    lz = Lazy(2, 0.0)
    full = []
    for v in vs:
        attach_all(at[v], 2, 0.0)
        full.append(point_state(at[v], "w", 0.0, v))
        for p in _embedded(at[v]):
            for fixed in ("w", "J"):
                bad = [m for m in range(3) if p.stability["fixed_" + fixed][str(m)]["index"]]
                assert lz.index(p, fixed) == (bad[0] if bad else -1)
    lazy = [point_state(at[v], "w", 0.0, v, Lazy(2, 0.0)) for v in vs]
    assert _picks(lazy) == _picks(full)
    ahead = Lazy(2, 0.0)  # the likely picks of both points attached in one call first
    ahead.prefetch([at[v] for v in vs], "w")
    assert _picks([point_state(at[v], "w", 0.0, v, ahead) for v in vs]) == _picks(full)
    assert all(r["solutions"] >= 2 for r in full)
    assert sum(r["checked"] for r in lazy) < sum(r["solutions"] for r in full)

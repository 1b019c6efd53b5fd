"""The phase diagram's rule at one grid point (fenics_membrane/phase.py: point_state)."""

from types import SimpleNamespace

import pytest

from fenics_membrane.phase import point_state


def _sol(klass, H, w, I, stable_w, stable_J, index_w=(0, 0), index_J=(0, 0), embedded=True):
    modes = [0, 1]
    return SimpleNamespace(
        converged=True, self_intersecting=not embedded, crosses_axis=False, klass=klass,
        bending_energy=H, w=w, moment_of_inertia=I, angular_momentum=w * I,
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
    from fenics_membrane.phase import phase
    ph = phase(Scene(cells=48, degree=4), [0.7, 0.62, 0.57], w_values=[0.0],
               comm=MPI.COMM_SELF, modes=2, search_every=1)
    got = {p["reduced_volume"]: (p["class"], p["stable_fixed_w"]) for p in ph["points"]}
    assert got == {0.7: ("prolate", True), 0.62: ("oblate", True), 0.57: ("stomatocyte", True)}

"""Shape classes (fenics_membrane/geometry/classify.py) on solver results and synthetic profiles."""

import math

import numpy as np
import pytest

from fenics_membrane import Scene, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.geometry.classify import shape_class


def _solve(vhat, guess, w=0.0, cells=32):
    sc = Scene(reduced_volume=vhat, w=w, cells=cells, degree=4)
    if isinstance(guess, dict) and "harmonics" in guess:
        guess = guesses.sphere_harmonics(guess["harmonics"], sc.area)
    res = solve(sc, guess)
    assert res.converged
    return res


@pytest.mark.parametrize("vhat, guess, w, expected", [
    (0.75, "oblate", 0.0, "oblate"),
    (0.75, "prolate", 0.0, "prolate"),
    (0.59, {"harmonics": {2: -0.2, 3: 0.2}}, 0.0, "stomatocyte"),  # the docs' command
    (0.85, "oblate", 4.0, "oblate"),
])
def test_solver_results_carry_their_class(vhat, guess, w, expected, tmp_path):
    res = _solve(vhat, guess, w, cells=48 if vhat < 0.6 else 32)
    assert res.klass == expected
    res.save(tmp_path / "r.json")
    text = (tmp_path / "r.json").read_text()
    assert f'"class": "{expected}"' in text
    assert type(res).load(tmp_path / "r.json").klass == expected


def test_the_biconcave_disc_is_oblate():
    """The oblate branch continued to Vhat = 0.6: dimpled poles, still "oblate"."""
    from fenics_membrane import branch
    br = branch(Scene(reduced_volume=0.75, cells=32, degree=4), "reduced_volume", 0.75, 0.6,
                0.05, guess="oblate")
    last = br.points[-1]
    assert br.completed and min(last.profile["psi"]) < -0.05  # biconcave: psi < 0 at the pole
    assert last.klass == "oblate"


def _profile(r, z, n=2001):
    """A profile {s, r, z, psi, kappa} from a parametric closed curve sampled densely."""
    ds = np.hypot(np.diff(r), np.diff(z))
    s = np.concatenate([[0], np.cumsum(ds)])
    psi = np.unwrap(np.arctan2(np.gradient(z, s), np.gradient(r, s)))
    return {"s": s, "r": r, "z": z, "psi": psi, "kappa": np.zeros_like(s)}


def _revolution(radius_of_z, z0, z1, n=4001):
    """The closed profile of a body of revolution r = f(z) on [z0, z1], pole to pole."""
    t = np.linspace(0, math.pi, n)
    z = z0 + (z1 - z0) * (1 - np.cos(t)) / 2
    return _profile(radius_of_z(z), z)


def test_synthetic_profiles():
    ell = lambda a, c: _revolution(lambda z: a * np.sqrt(np.clip(1 - (z / c) ** 2, 0, 1)), -c, c)
    assert shape_class(ell(1.3, 0.6), 0.7, 1.0)[0] == "oblate"
    assert shape_class(ell(0.7, 1.8), 0.7, 1.0)[0] == "prolate"
    assert shape_class(ell(1.0, 1.0), 1.0, 1.0)[0] == "sphere"
    # k beads of radius b in a row along the axis, joined by necks: a bead chain with
    # k - 1 necks; two beads: a dumbbell when tall, a sand watch when each half is flat
    for k in (3, 5):
        f = lambda z, k=k: 0.4 * np.sqrt(np.clip(1 - (z / (k * 0.4)) ** 2, 0, 1)) * (
            0.6 + 0.4 * np.abs(np.cos(math.pi * k * z / (2 * k * 0.4))))
        name, feat = shape_class(_revolution(f, -k * 0.4, k * 0.4), 0.5, 1.0)
        assert (name, feat["necks"]) == ("bead chain", k - 1)
    two = lambda a, c: _revolution(lambda z: a * np.sqrt(np.clip(1 - (z / c) ** 2, 0, 1))
                                   * (0.6 + 0.4 * np.sin(math.pi * np.abs(z) / c)), -c, c)
    assert shape_class(two(0.5, 2.0), 0.6, 1.0)[0] == "prolate"
    assert shape_class(two(1.0, 1.2), 0.6, 1.0)[0] == "sand watch"
    # a pear: an egg, wider near one pole
    egg = _revolution(lambda z: np.sqrt(np.clip(1 - z**2, 0, 1)) * (1 + 0.3 * z), -1, 1)
    assert shape_class(egg, 0.95, 1.0)[0] == "pear"

"""The public functions of the front door (fenics_membrane/__init__.py) check their
arguments before any work (fenics_membrane/studies/arguments.py): a wrong type, a number
that is not finite or out of its range, an unknown guess or pass is an InputError whose
message begins with the argument's name, never an AttributeError or TypeError from inside."""

import math

import pytest
from mpi4py import MPI

import fenics_membrane as fm
from fenics_membrane import InputError, Scene

COMM = MPI.COMM_SELF
S = Scene(reduced_volume=0.8, cells=8)
NAN, INF = math.nan, math.inf


CASES = [
    (fm.solve, ("scene",), {}, "scene"),
    (fm.solve, (None,), {}, "scene"),
    (fm.solve, (S,), dict(guess="banana"), "guess"),
    (fm.solve, (S,), dict(guess=5), "guess"),
    (fm.solve, (S,), dict(guess={"psi": None}), "guess"),
    (fm.solve, (S,), dict(guess="sphere-s2", amplitude=NAN), "amplitude"),
    (fm.solve, (S,), dict(comm=None), "comm"),
    (fm.solve, (S,), dict(solver="x"), "solver"),
    (fm.solve, (S,), dict(check="yes"), "check"),
    (fm.branch, (S, "reduced_volume", 0.8, NAN, 0.05), {}, "stop"),
    (fm.branch, (S, "reduced_volume", INF, 0.7, 0.05), {}, "start"),
    (fm.branch, (S, "reduced_volume", 0.8, 0.7, "0.05"), {}, "step"),
    (fm.branch, (S, "reduced_volume", 0.8, 0.7, -0.05), {}, "step"),
    (fm.branch, (S, ["w"], 0.8, 0.7, 0.05), {}, "parameter"),
    (fm.branch, (S, "reduced_volume", None, None, None), dict(values=[0.8, NAN]), "values"),
    (fm.branch, (S, "reduced_volume", 0.8, 0.7, 0.05), dict(max_points=1.5), "max_points"),
    (fm.branch, (S, "reduced_volume", 0.8, 0.7, 0.05), dict(progress=3), "progress"),
    (fm.arclength, (S, "reduced_volume", 0.8, INF, 0.05), {}, "stop"),
    (fm.arclength, (S, "reduced_volume", 0.8, 0.7, 0.0), {}, "ds"),
    (fm.arclength, (S, "reduced_volume", 0.8, 0.7, 0.01), dict(bounds=(0.6, NAN)), "bounds"),
    (fm.points_at, (S, [0.7, NAN]), {}, "targets"),
    (fm.points_at, (S, "0.7"), {}, "targets"),
    (fm.points_at, (S, [0.7]), dict(start=None), "start"),
    (fm.discover, (S,), dict(max_solutions="3"), "max_solutions"),
    (fm.discover, (S,), dict(per_start=0), "per_start"),
    (fm.discover, (S,), dict(passes=5), "passes"),
    (fm.discover, (S,), dict(passes=["banana"]), "passes"),
    (fm.discover, (S,), dict(starts="oblate"), "starts"),
    (fm.discover, (S,), dict(options=fm.PhaseOptions()), "options"),
    (fm.diagram, (S, "reduced_volume", [0.8, NAN]), {}, "values"),
    (fm.diagram, (S, "reduced_volume", []), {}, "values"),
    (fm.diagram, (S, "reduced_volume", [0.8]), dict(max_branches=0), "max_branches"),
    (fm.diagram, (S, "reduced_volume", [0.8]), dict(generic=1), "generic"),
    (fm.phase, (S, [0.8]), dict(w_values=[NAN]), "w_values"),
    (fm.phase, (S, [0.8]), dict(angular_momenta="1"), "angular_momenta"),
    (fm.phase, (S, [0.8, True]), dict(w_values=[0.0]), "reduced_volumes"),
    (fm.phase, (S, [0.8]), {}, "phase takes w_values or angular_momenta"),
    (fm.phase, (S, [0.8]), dict(w_values=[0.0], modes=-1), "modes"),
    (fm.sweep, (S, [0, NAN], [0.8]), {}, "w_values"),
    (fm.sweep, (S, [0], [0.8]), dict(guess="banana"), "guess"),
    (fm.adapt, (S,), dict(tol="1e-8"), "tol"),
    (fm.adapt, (S,), dict(comm=0), "comm"),
    (fm.attach_stability, ("x",), {}, "obj"),
    (fm.load, (None,), {}, "path"),
    (fm.load_start, (5,), {}, "--start: path"),
]


@pytest.mark.parametrize("function, args, kwargs, name", CASES,
                         ids=[f"{c[0].__name__}-{c[3]}-{i}" for i, c in enumerate(CASES)])
def test_a_bad_argument_is_an_input_error_naming_it(function, args, kwargs, name):
    kwargs = dict({"comm": COMM} if function not in (fm.load, fm.load_start) else {}, **kwargs)
    with pytest.raises(InputError) as e:
        function(*args, **kwargs)
    assert str(e.value).startswith(name), str(e.value)


def test_a_result_as_a_guess_is_checked_as_a_start(good):
    """A Result guess whose profile cannot start a solve (here mirrored to r < 0) is
    refused as --start refuses it, naming the guess."""
    res, _ = good
    bad = fm.Result.from_dict(dict(res.as_dict(), profile=dict(
        res.profile, r=[-x for x in res.profile["r"]])))
    with pytest.raises(InputError, match="^guess: its profile is not a surface of its area"):
        fm.solve(S, bad, comm=COMM)
    assert fm.solve(Scene(reduced_volume=0.8, cells=16), res, comm=COMM).converged

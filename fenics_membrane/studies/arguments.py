"""The arguments of the public functions (the front door, fenics_membrane/__init__.py: solve,
branch, arclength, points_at, discover, diagram, phase, sweep, adapt, attach_stability)
checked before any work: a wrong type, a number that is not finite or out of its range, or
an unknown guess is an InputError naming the argument, not an AttributeError or TypeError
from inside the solver.

Each argument is checked by its name (RULES): check(name=value, ...) checks each, and
optional(...) each that is not None (an argument whose None means "the default")."""

import math
import numbers

from mpi4py import MPI

from ..core.scene import InputError, Scene, values_of
from ..core.solver import ShapeSolver
from ..io.results import Result, start_problem

GUESSES = ("oblate", "prolate", "sphere-s2")  # the named guesses (guesses.make)
GUESS_KEYS = ("psi", "kappa", "r", "L")  # what a guess dict holds at least (set_guess)


def _shown(value):
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InputError(f"{name} must be a finite number, got {_shown(value)}")


def _positive(value, name):
    _number(value, name)
    if not value > 0:
        raise InputError(f"{name} must be positive, got {value!r}")


def _integer(low):
    def rule(value, name):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
            raise InputError(f"{name} must be an integer >= {low}, got {_shown(value)}")
    return rule


def _flag(value, name):
    if not isinstance(value, bool):
        raise InputError(f"{name} must be True or False, got {_shown(value)}")


def _instance(cls, what):
    def rule(value, name):
        if not isinstance(value, cls):
            raise InputError(f"{name} must be {what}, got {_shown(value)}")
    return rule


def _function(value, name):
    if not callable(value):
        raise InputError(f"{name} must be a function, got {_shown(value)}")


def _values(distinct):
    return lambda value, name: values_of(value, name, distinct)


def _guess(value, name):
    """A named guess, a Result that can start a solve (start_problem), or a guess dict."""
    if isinstance(value, str):
        if value not in GUESSES:
            raise InputError(f"{name} {value!r} is not a named guess (one of "
                             f"{', '.join(GUESSES)})")
    elif isinstance(value, Result):
        why = start_problem(value)
        if why:
            raise InputError(f"{name}: {why}")
    elif isinstance(value, dict):
        missing = [k for k in GUESS_KEYS if k not in value]
        if missing:
            raise InputError(f"{name} (a guess dict) has no {', '.join(missing)}")
    else:
        raise InputError(f"{name} must be a named guess ({', '.join(GUESSES)}), a Result or "
                         f"a guess dict, got {_shown(value)}")


def _results(value, name):
    """A Result, or a Branch (anything whose points are a list of Results)."""
    points = getattr(value, "points", None)
    if not isinstance(value, Result) and not (
            isinstance(points, list) and all(isinstance(p, Result) for p in points)):
        raise InputError(f"{name} must be a Result or a Branch, got {_shown(value)}")


def _bounds(value, name):
    if not (isinstance(value, (tuple, list)) and len(value) == 2):
        raise InputError(f"{name} must be a pair (low, high) of numbers, got {_shown(value)}")
    for v in value:
        _number(v, name)


def _starts(value, name):
    """(label, guess) pairs: a list or tuple of them checked each, any other iterable (a
    generator, read once by the search) as it comes."""
    pair = lambda s: isinstance(s, (list, tuple)) and len(s) == 2 and isinstance(s[0], str)  # noqa: E731
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__") or (
            isinstance(value, (list, tuple)) and not all(pair(s) for s in value)):
        raise InputError(f"{name} must be (label, guess) pairs, got {_shown(value)}")


RULES = {
    "scene": _instance(Scene, "a Scene"), "comm": _instance(MPI.Comm, "an MPI communicator"),
    "guess": _guess, "amplitude": _number, "parameter": _instance(str, "a parameter's name"),
    "start": _number, "stop": _number, "step": _positive, "ds": _positive,
    "min_step": _positive, "min_ds": _positive, "max_ds": _positive, "tol": _positive,
    "grading": _number, "bounds": _bounds, "starts": _starts,
    "values": _values(False), "targets": _values(False),
    "reduced_volumes": _values(True), "w_values": _values(True),
    "angular_momenta": _values(True), "vhat_values": _values(True),
    "max_points": _integer(2), "max_solutions": _integer(1), "per_start": _integer(1),
    "max_branches": _integer(1), "max_it": _integer(1), "max_cells": _integer(1),
    "max_steps": _integer(1), "n_eigs": _integer(1), "modes": _integer(0),
    "search_every": _integer(0), "rounds": _integer(0),
    "check": _flag, "estimate": _flag, "lazy": _flag, "generic": _flag,
    "progress": _function, "after_point": _function,
    "obj": _results,
    "solver": _instance(ShapeSolver, "a ShapeSolver"),
}


def check(**given):
    """Each argument by its rule (RULES); InputError naming the first that breaks it."""
    for name, value in given.items():
        RULES[name](value, name)


def optional(**given):
    """As check, for the arguments that are not None."""
    check(**{name: value for name, value in given.items() if value is not None})


def options(value, cls, name="options"):
    """None or an instance of the options class cls (DiscoverOptions, PhaseOptions)."""
    if value is not None and not isinstance(value, cls):
        raise InputError(f"{name} must be a {cls.__name__} or None, got {_shown(value)}")

"""fenics-membrane: equilibrium shapes of inextensible fluid membranes with FEniCSx.

Axisymmetric shape equation of Olshanskii et al. (surface Navier-Stokes with
Helfrich bending; at equilibrium a rigid rotation w about the axis), split
into mixed (psi, kappa, r) weak forms with the reals L, p0, p_ext, solved
by PETSc SNES.
"""

import os as _os

# forms/ is installed as fenics_membrane/forms; in a checkout it sits beside this package.
if not _os.path.isdir(_os.path.join(__path__[0], "forms")):
    __path__.append(_os.path.dirname(_os.path.abspath(__path__[0])))

# The public names are imported on first use (PEP 562), so that `python3 -m
# fenics_membrane` can initialise MPI and import ufl its own faster way first
# (fenics_membrane/startup.py) before anything imports them.
_LAZY = {"Branch": "results", "Result": "results", "branch": "api", "load_start": "api",
         "points_at": "api", "save_json": "api", "solve": "api",
         "InputError": "scene", "Scene": "scene", "ShapeSolver": "solver",
         "paper_tables": "tables"}

__version__ = "0.1.0"
__all__ = list(_LAZY)


def __getattr__(name):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_LAZY))

"""Public names of a package imported on first use (PEP 562).

Each subpackage's __init__ names its public objects and the module that holds each;
nothing is imported until a name is asked for, so that `python3 -m fenics_membrane` can
initialise MPI and import ufl its own faster way (fenics_membrane/core/startup.py)
before anything imports them, and a NumPy-only module (the geometry, the references)
does not pull in dolfinx.
"""

import importlib


def exports(package, names):
    """(__getattr__, __dir__, __all__) for `package` whose public `names` map each name
    to the module (relative to the package) that defines it, or to "module:attribute"
    where the module calls it otherwise."""

    def __getattr__(name):
        if name in names:
            module, _, attribute = names[name].partition(":")
            value = getattr(importlib.import_module(f".{module}", package), attribute or name)
            importlib.import_module(package).__dict__[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(importlib.import_module(package).__dict__) | set(names))

    return __getattr__, __dir__, sorted(names)

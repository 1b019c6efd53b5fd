"""The core: a scene, the problem interface, the discrete shape problem and its solver.

    scene        Scene (the physics, the model and the discretisation of one problem),
                 InputError, the parameter names and their limits
    problem      Problem: the interface every algorithm sees (a typing.Protocol)
    solver       ShapeSolver: the mixed (psi, kappa, r) forms with the reals, PETSc SNES
    bordering    Keller's bordered linear solve at the cost of the field block's LU
    ranks        which ranks solve a problem (serial below a size, shared above it)
    compat       the differences between the dolfinx releases supported
    startup      MPI and ufl start-up for the command line
    interrupt    whether Ctrl-C or SIGTERM has arrived
    lazy         public names imported on first use

Imports nothing above it but the UFL forms (fenics_membrane.forms).
"""

from .lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "Scene": "scene",
    "InputError": "scene",
    "Problem": "problem",
    "ShapeSolver": "solver",
})

"""fenics-membrane: equilibrium shapes of inextensible fluid membranes with FEniCSx.

Axisymmetric shape equation of Olshanskii et al. (surface Navier-Stokes with
Helfrich bending; at equilibrium a rigid rotation w about the axis), split
into mixed (psi, kappa, r) weak forms with the reals L, p0, p_ext, solved
by PETSc SNES.

The front door: the names below, imported on first use. The layers beneath it, each
importing only those before it:

    fenics_membrane.forms        the UFL forms, one function per physical term
    fenics_membrane.core         scene, problem interface, solver, bordered linear algebra
    fenics_membrane.geometry     profile geometry on NumPy
    fenics_membrane.io           result files, atomic output, ParaView, figures
    fenics_membrane.algorithms   continuation, deflation, stability
    fenics_membrane.studies      solve and branch drivers, discover, diagrams, phase, ...
    fenics_membrane.references   the paper's tables and the independent baselines
    fenics_membrane.cli          the command line, one module per command
"""

import os as _os

# forms/ is installed as fenics_membrane/forms; in a checkout it sits beside this package.
if not _os.path.isdir(_os.path.join(__path__[0], "forms")):
    __path__.append(_os.path.dirname(_os.path.abspath(__path__[0])))

from .core.lazy import exports as _exports  # noqa: E402

__version__ = "0.1.0"
__getattr__, __dir__, __all__ = _exports(__name__, {
    "Scene": "core.scene", "InputError": "core.scene", "Problem": "core.problem",
    "ShapeSolver": "core.solver",
    "Result": "io.results", "Branch": "io.results", "load": "io.results",
    "load_start": "io.results", "save_json": "io.results", "save_csv": "io.results",
    "solve": "studies.drivers", "branch": "studies.drivers", "arclength": "studies.drivers",
    "points_at": "studies.drivers", "discover": "studies.discover",
    "DiscoverOptions": "studies.options", "PhaseOptions": "studies.options",
    "diagram": "studies.diagram", "phase": "studies.phase", "sweep": "studies.sweep",
    "adapt": "studies.adapt", "attach_stability": "studies.spectra:attach",
    "paper_tables": "references.tables",
})

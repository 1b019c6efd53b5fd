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

from .api import Branch, Result, branch, load_start, points_at, save_json, solve  # noqa: F401
from .scene import InputError, Scene  # noqa: F401
from .solver import ShapeSolver  # noqa: F401
from .tables import paper_tables  # noqa: F401

__version__ = "0.1.0"

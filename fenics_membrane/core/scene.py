"""A scene: the physical parameters of one equilibrium problem and its discretisation."""

import math
import numbers
from dataclasses import asdict, dataclass, replace

FOUR_PI = 4 * math.pi
# Bounds beyond which the numbers overflow or the problem cannot be set up: areas
# (the 1e-16 .. 1e16 hold), the unit-scale magnitudes (w R^2, p_ext R^3, J / R^2,
# rho w^2 R^4, c_kappa, rho), the mesh (memory: 64000 P2 cells take 1.7 GB) and degree.
AREA_RANGE = (1e-30, 1e30)
# how far round-off may put a computed value outside its input range (Scene.derived)
DERIVED_RTOL = 1e-9
MAGNITUDE = 1e100
# |c0| R at most this: measured at Vhat = 0.75 (P4/16), the volume holds to 3e-13 at
# c0 R = 1e3, to 6e-10 at 1e4 and 1e5, and is off by 1e-6 at 1e7
C0_LIMIT = 1e3
MAX_CELLS, MAX_DEGREE, MAX_UNKNOWNS = 1_000_000, 8, 2_000_000


# The scalars of a scene that continuation can vary by name (fenics_membrane/core/solver.py:
# ShapeSolver.derivative, fenics_membrane/algorithms/continuation.py).
PARAMETERS = ("reduced_volume", "w", "rho", "c_kappa", "area", "p_ext", "angular_momentum", "c0",
              "reduced_area_difference", "alpha")

# discover's passes after its search from the starts, in the order they run
# (fenics_membrane/studies/discover.py): rounds from the unstable eigenmodes of what each search
# finds, the rest pass, the rotation pass, the limit pass (fenics_membrane/geometry/limit.py) and
# the fold pass. (Here, not in deflation.py, so that the CLI checks --passes without
# importing dolfinx.)
DISCOVER_PASSES = ("eigenmodes", "rest", "rotation", "limit", "fold")


def discover_passes(passes):
    """passes as a tuple of names of DISCOVER_PASSES; ValueError naming an unknown one.
    None: all of them; a string: comma-separated names (as discover --passes takes them),
    "none" for no pass."""
    if isinstance(passes, str):
        passes = () if passes.strip() == "none" else [p.strip() for p in passes.split(",")]
    passes = DISCOVER_PASSES if passes is None else tuple(passes)
    unknown = [p for p in passes if p not in DISCOVER_PASSES]
    if unknown:
        raise ValueError(f"unknown discover pass {unknown[0]!r} (the passes are "
                         f"{', '.join(DISCOVER_PASSES)})")
    return passes


def why_no_stability(c_kappa):
    """None, or why the stability of a scene's equilibria is not computed (the one rule,
    for the CLI's --stability and phase and for Python's phase alike)."""
    if c_kappa == 0:
        return ("needs c-kappa > 0: without bending the discrete second variation has "
                "spurious modes (its index depends on the mesh)")
    return None


class InputError(ValueError):
    """Bad input, reported to the user as one line (exit status 2)."""


MAX_VALUES = 10000  # the most values a list of grid values (sweep, phase) may hold


def values_of(values, name, distinct=True):
    """values (a list or tuple of finite real numbers, at least one, at most MAX_VALUES) as
    floats; InputError naming `name` otherwise. distinct: each value once (a repeated
    value is refused, not computed twice or dropped)."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__") \
            or not hasattr(values, "__iter__"):
        raise InputError(f"{name} must be a list of numbers, got {values!r:.80}")
    if not 1 <= len(values) <= MAX_VALUES:
        raise InputError(f"{name} must hold 1 to {MAX_VALUES} values, got {len(values)}")
    out, seen = [], set()
    for v in values:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise InputError(f"{name} must hold finite numbers, got {v!r:.80}")
        if distinct and float(v) in seen:
            raise InputError(f"{name} gives {float(v)!r} twice: give each value once")
        out.append(float(v))
        seen.add(float(v))
    return out


@dataclass(frozen=True)
class Scene:
    """What to solve.

    reduced_volume: Vhat = 3 V / (4 pi R^3) with R = sqrt(A / (4 pi)); 1 is the sphere.
    w: angular velocity of the rigid rotation about the symmetry axis.
    rho: surface density. c_kappa: bending rigidity (0 is the pure fluid).
    area: the membrane's area A (the paper uses 4 pi).
    cells, degree: the 1D mesh in scaled arc length and the Lagrange degree of
    psi, kappa and r. P2 on 256 cells gives p0 to about 1e-8 on moderate shapes.

    grading a in [0, 1) moves the mesh vertices to t = xi - a sin(2 pi xi) / (2 pi): cells
    at the poles are 1 - a times the uniform size (for steep pole layers).

    Variants: p_ext given fixes the pressure in place of the volume (reduced_volume
    then only shapes the initial guess); angular_momentum given fixes J = w I with
    I = rho int r^2 dA, and w becomes an unknown (w is then its initial guess).

    c0: the spontaneous curvature (the energy is c_kappa/2 int (kappa - c0)^2 dA, kappa
    the sum of the principal curvatures, 2/R on a sphere); a length^-1 (c0 R at the unit
    scale). 0 is the plain Helfrich energy.

    The vesicle model (docs/models.md; `model`): spontaneous curvature (SC) when
    reduced_area_difference is None; bilayer coupling (BC) when it is set and alpha is
    None: the reduced area difference Delta a = M / (8 pi R), M = int kappa dA (1 on the
    sphere), is fixed at reduced_area_difference (one more constraint, with its multiplier);
    area-difference elasticity (ADE) when both are set: the energy gains the penalty
    alpha pi c_kappa / (8 A) (M - M0)^2, M0 = 8 pi R reduced_area_difference.
    """

    reduced_volume: float = 0.75
    w: float = 0.0
    rho: float = 1.0
    c_kappa: float = 1.0
    area: float = FOUR_PI
    cells: int = 256
    degree: int = 2
    p_ext: float = None
    angular_momentum: float = None
    grading: float = 0.0
    c0: float = 0.0
    reduced_area_difference: float = None
    alpha: float = None

    def __post_init__(self):
        def finite(name):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{name.replace('_', '-')} must be a finite number, got {v!r}")

        for name in ("reduced_volume", "w", "rho", "c_kappa", "area", "c0"):
            finite(name)
        for name in ("p_ext", "angular_momentum", "reduced_area_difference", "alpha"):
            if getattr(self, name) is not None:
                finite(name)
        if self.alpha is not None and self.reduced_area_difference is None:
            raise InputError("alpha (the ADE stiffness) needs a reduced area difference "
                             "(--area-difference) as its reference value")
        if self.alpha is not None and self.alpha < 0:
            raise InputError(f"alpha must be non-negative, got {self.alpha!r}")
        if self.reduced_area_difference is not None and self.c_kappa == 0:
            raise InputError("the area-difference models (BC, ADE) need c-kappa > 0")
        if not 0 < self.reduced_volume <= 1:
            raise InputError(f"reduced-volume must lie in (0, 1], got {self.reduced_volume!r}")
        if self.area <= 0:
            raise InputError(f"area must be positive, got {self.area!r}")
        if self.rho <= 0:
            raise InputError(f"rho must be positive, got {self.rho!r}")
        if self.c_kappa < 0:
            raise InputError(f"c-kappa must be non-negative, got {self.c_kappa!r}")
        rotating = self.w != 0 if self.angular_momentum is None else self.angular_momentum != 0
        if self.c_kappa == 0 and not rotating:
            raise InputError("c-kappa 0 needs a rotation (w or angular-momentum not 0): with "
                             "no bending and no rotation every shape of the area and volume "
                             "is an equilibrium")
        finite("grading")
        if not 0 <= self.grading < 1:
            raise InputError(f"grading must lie in [0, 1), got {self.grading!r}")
        for name in ("cells", "degree"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(f"{name} must be an integer >= 1, got {v!r}")
        if self.cells * self.degree < 2:
            raise InputError("cells 1 with degree 1 has no interior node: take cells >= 2")
        if self.cells > MAX_CELLS or self.degree > MAX_DEGREE \
                or 3 * self.cells * self.degree > MAX_UNKNOWNS:
            raise InputError(f"cells {self.cells} and degree {self.degree}: at most {MAX_CELLS} "
                             f"cells, degree {MAX_DEGREE}, {MAX_UNKNOWNS} unknowns")
        if not AREA_RANGE[0] <= self.area <= AREA_RANGE[1]:
            raise InputError(f"area must lie in [{AREA_RANGE[0]:g}, {AREA_RANGE[1]:g}], "
                             f"got {self.area!r}")
        R = self.radius
        K = self.c_kappa if self.c_kappa > 0 else 1.0  # the solver divides by it
        unit = {"w": abs(self.w) * R**2, "rho": self.rho / K, "c-kappa": self.c_kappa,
                "p-ext": abs(self.p_ext or 0.0) * R**3 / K,
                "angular-momentum": abs(self.angular_momentum or 0.0) / R**2 / K,
                "c0": abs(self.c0) * R}
        for name, v in unit.items():
            if not v <= MAGNITUDE:
                raise InputError(f"{name} is too large for the problem at the unit scale "
                                 f"(at most {MAGNITUDE:g} there, divided by c-kappa), got "
                                 f"{getattr(self, name.replace('-', '_'))!r}")
        if not unit["c0"] <= C0_LIMIT:
            raise InputError(f"c0 R must be at most {C0_LIMIT:g} in size (the spontaneous "
                             f"curvature radius at least R / {C0_LIMIT:g}), got c0 R = "
                             f"{self.c0 * R:.6g}: beyond it the shape equation's terms (of "
                             f"order (c0 R)^2) leave double precision too few digits to hold "
                             f"the area and volume to 1e-9")
        for flag, v in (("area-difference", self.reduced_area_difference), ("alpha", self.alpha)):
            if v is not None and not abs(v) <= MAGNITUDE:
                raise InputError(f"{flag} must be at most {MAGNITUDE:g} in size, got {v!r}")
        if not unit["rho"] * unit["w"] ** 2 <= MAGNITUDE:
            raise InputError(f"w {self.w!r} with rho {self.rho!r}: rho w^2 R^4 exceeds "
                             f"{MAGNITUDE:g}")

    @property
    def radius(self):
        """R = sqrt(A / (4 pi)), the radius of the sphere of the same area."""
        return math.sqrt(self.area / FOUR_PI)

    @property
    def model(self):
        """The vesicle model: "SC", "BC" or "ADE" (see the class)."""
        if self.reduced_area_difference is None:
            return "SC"
        return "BC" if self.alpha is None else "ADE"

    @property
    def volume(self):
        """The volume V prescribed by the reduced volume."""
        return self.reduced_volume * FOUR_PI / 3 * self.radius**3

    def with_(self, **changes):
        """A copy with some parameters changed (validated again)."""
        return replace(self, **changes)

    @classmethod
    def derived(cls, **values):
        """A scene whose values come from a computed result, not from input: input was
        checked once, before the work, so a measured area or reduced volume that round-off
        put just outside its range (within DERIVED_RTOL) is taken at the range's edge
        instead of refused (the area 1e-30 measured as 0.9999999999999996e-30)."""
        area, vhat = values.get("area"), values.get("reduced_volume")
        if area is not None and AREA_RANGE[0] * (1 - DERIVED_RTOL) <= area < AREA_RANGE[0]:
            values["area"] = AREA_RANGE[0]
        if area is not None and AREA_RANGE[1] < area <= AREA_RANGE[1] * (1 + DERIVED_RTOL):
            values["area"] = AREA_RANGE[1]
        if vhat is not None and 1 < vhat <= 1 + DERIVED_RTOL:
            values["reduced_volume"] = 1.0
        return cls(**values)

    def as_dict(self):
        return asdict(self)

"""The surface of revolution as a closed triangulated surface, for 3D tools: STL and PLY
(through meshio) and a Surface Evolver datafile (.fe).

The surface is swept from the profile's nodes over n_theta angles: each node but the two
poles is a ring of n_theta vertices, each pole is one vertex with a fan of triangles, and
the seam at theta = 0 shares its vertices, so the surface is a closed manifold (every
edge in two triangles) with outward normals. NumPy only; meshio is imported when an STL
or PLY file is written. Files are written atomically on rank 0 (io/output.py).
"""

import math

import numpy as np
from mpi4py import MPI

from ..core.scene import InputError
from .output import on_root, staged, write_text

FORMATS = ("stl", "ply", "fe")
# the poles of the .fe file have n_theta neighbours: Surface Evolver 2.70 loads it with 98
# and refuses 99 ("ERROR 1572: quantity_setup: More than 99 vertices around vertex 1")
EVOLVER_MAX_THETA = 98


def closed_surface(result, n_theta=64):
    """Vertices (n, 3), triangles (m, 3), counter-clockwise seen from outside, and the
    profile node of each vertex, of the surface of revolution of result's profile."""
    r, z = (np.asarray(result.profile[k], dtype=float) for k in ("r", "z"))
    n = len(r)
    th = np.linspace(0, 2 * math.pi, n_theta, endpoint=False)
    ring = np.arange(1, n - 1)  # rings of n_theta vertices; each pole is one vertex
    cos, sin = (np.array([f(t) for t in th]) for f in (math.cos, math.sin))  # as math's
    rings = np.stack([np.outer(r[ring], cos), np.outer(r[ring], sin),
                      np.repeat(z[ring][:, None], n_theta, axis=1)], axis=-1).reshape(-1, 3)
    x = np.vstack([[0.0, 0.0, z[0]], rings, [0.0, 0.0, z[-1]]])
    last = len(x) - 1
    j = np.arange(n_theta)
    idx = lambda i, j: 1 + (i - 1) * n_theta + (j % n_theta)  # noqa: E731
    fans = [np.column_stack([np.zeros(n_theta, dtype=int), idx(1, j + 1), idx(1, j)]),
            np.column_stack([np.full(n_theta, last), idx(n - 2, j), idx(n - 2, j + 1)])]
    a, b = idx(ring[:-1, None], j), idx(ring[:-1, None], j + 1)
    c, d = idx(ring[:-1, None] + 1, j), idx(ring[:-1, None] + 1, j + 1)
    bands = np.stack([np.stack([a, b, c], -1), np.stack([b, d, c], -1)], axis=2).reshape(-1, 3)
    cells = np.vstack([np.stack([fans[0], fans[1]], axis=1).reshape(-1, 3), bands])
    node = np.concatenate([[0], np.repeat(ring, n_theta), [n - 1]])
    return x, cells.astype(np.int64), node


def _meshio():
    try:
        import meshio
    except ImportError:
        raise InputError("--format stl and ply need meshio (Debian: python3-meshio)") from None
    return meshio


def require_meshio():
    """Refuse (InputError, one line) when meshio cannot be imported."""
    _meshio()


def _write_meshio(result, path, n_theta, comm, fmt, **options):
    def write():
        meshio = _meshio()
        x, cells, _ = closed_surface(result, n_theta)
        surface = meshio.Mesh(x, [("triangle", cells.astype(np.int32))])
        staged([path], lambda names: meshio.write(names[0], surface, file_format=fmt, **options))
        return [path]
    return on_root(write, comm, path)


def write_stl(result, path, n_theta=64, comm=MPI.COMM_WORLD):
    """The closed surface as binary STL at path; returns [path]."""
    return _write_meshio(result, path, n_theta, comm, "stl", binary=True)


def write_ply(result, path, n_theta=64, comm=MPI.COMM_WORLD):
    """The closed surface as binary PLY at path; returns [path]."""
    return _write_meshio(result, path, n_theta, comm, "ply", binary=True)


def _edges(cells):
    """The edges (k, 2) of the triangles, each once, and each triangle's three edges as
    signed 1-based Evolver ids (negative: the edge runs the other way)."""
    half = np.concatenate([cells[:, [0, 1]], cells[:, [1, 2]], cells[:, [2, 0]]])
    edges, which = np.unique(np.sort(half, axis=1), axis=0, return_inverse=True)
    sign = np.where(half[:, 0] == edges[which.ravel(), 0], 1, -1)
    signed = (sign * (which.ravel() + 1)).reshape(3, -1).T
    return edges, signed


def _number(v):
    return repr(float(v))


def evolver_text(result, n_theta=64):
    """A Surface Evolver datafile of the closed surface: the body's volume and the surface
    area fixed, the bending energy (and, with w > 0, the rotation's) as named quantities."""
    x, cells, _ = closed_surface(result, n_theta)
    edges, signed = _edges(cells)
    res = result
    F = res.effective_energy if res.effective_energy is not None else res.bending_energy
    model = getattr(res, "model", "SC")
    head = [
        "// fenics-membrane: the surface of revolution of an axisymmetric membrane",
        f"// scene: model {model}, Vhat = {_number(res.reduced_volume)}, w = {_number(res.w)}, "
        f"rho = {_number(res.rho)}, c_kappa = {_number(res.c_kappa)}, c0 = {_number(res.c0)}",
        f"// area A = {_number(res.area)}, volume V = {_number(res.volume)} (fixed here), "
        f"converged: {res.converged}",
        f"// multipliers: p0 = {_number(res.p0)}, p_ext = {_number(res.p_ext)}",
        f"// energies: bending H = c_kappa/2 int kappa^2 dA = {_number(res.bending_energy)}, "
        f"moment of inertia I = rho int r^2 dA = {_number(res.moment_of_inertia)}, "
        f"effective F = H - (w^2/2) I = {_number(F)}",
        f"// mesh: {len(res.profile['r'])} profile nodes times {n_theta} angles, one vertex "
        f"per pole: {len(x)} vertices, {len(edges)} edges, {len(cells)} facets",
        "// kappa is the sum of the principal curvatures (2/R on a sphere); Evolver's mean",
        "// curvature h is their mean, so H = 2 c_kappa int h^2 dA: the modulus is 2 c_kappa.",
        "// The facets have no tension: the area is a fixed quantity, the volume the body's.",
    ]
    if res.c0:
        head.append("// spontaneous curvature: c_kappa/2 int (kappa - c0)^2 dA, h_zero = c0/2")
    if model != "SC":
        head.append(f"// NOT in this file: the {model} model's area difference "
                    f"({'fixed' if model == 'BC' else 'penalty alpha'}); the bending energy here "
                    f"is c_kappa/2 int (kappa - c0)^2 dA alone")
    if "angular_momentum" in res.fixed:
        head.append(f"// the solve fixed J = {_number(res.angular_momentum)}; this file fixes w "
                    f"(the rotation's energy at the solution's w)")
    body = [""] + ([f"parameter h_zero = {_number(res.c0 / 2)}"] if res.c0 else [])
    body += [f"quantity bending energy modulus {_number(2 * res.c_kappa)} "
                f"method star_perp_sq_mean_curvature global",
            f"quantity membrane_area fixed = {_number(res.area)} method facet_area global"]
    if res.w:
        body.append(f"quantity rotation energy modulus {_number(-res.rho * res.w ** 2 / 2)} "
                    f"method facet_scalar_integral global scalar_integrand: x^2 + y^2")
    body += ["", "vertices"] + [f"{i + 1} {_number(p[0])} {_number(p[1])} {_number(p[2])}"
                                  for i, p in enumerate(x)]
    body += ["", "edges"] + [f"{i + 1} {a + 1} {b + 1}" for i, (a, b) in enumerate(edges)]
    body += ["", "faces"] + [f"{i + 1} {e[0]} {e[1]} {e[2]} density 0"
                               for i, e in enumerate(signed)]
    ids = [str(i + 1) for i in range(len(cells))]
    lines = [" ".join(ids[k:k + 16]) for k in range(0, len(ids), 16)]
    body += ["", "bodies", "1 " + " \\\n  ".join(lines) + f" volume {_number(res.volume)}", ""]
    return "\n".join(head + body)


def write_evolver(result, path, n_theta=64, comm=MPI.COMM_WORLD):
    """The Surface Evolver datafile (evolver_text) at path; returns [path]."""
    write_text(path, lambda: evolver_text(result, n_theta), comm)
    return [path]


WRITERS = {"stl": write_stl, "ply": write_ply, "fe": write_evolver}

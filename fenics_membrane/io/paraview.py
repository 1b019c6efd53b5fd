"""ParaView output through dolfinx.io: the surface of revolution and the profile.

The surface is a triangulated 2D mesh in 3D, swept from the profile's nodes over
n_theta angles, with the fields kappa (mean curvature, the sum of the principal
curvatures), K (Gaussian curvature) and the velocity w e_z x X of the rigid rotation.
The profile is a 1D mesh in the (x, z) plane with psi, kappa, r and s. Both are
written as XDMF (every dolfinx) and, where dolfinx has ADIOS2, as VTX (.bp).
They are built on rank 0 from a Result, so a saved JSON can be turned into files later.
"""

import numpy as np
from dolfinx import fem, io, mesh
from mpi4py import MPI

from ..core import compat
from .output import on_root, staged
from .surfaces import closed_surface


def _curvatures(prof):
    """kappa and K = (psi_s sin psi) / r at the nodes; at the poles K = (kappa / 2)^2."""
    s, psi, r, kappa = (np.asarray(prof[k], dtype=float) for k in ("s", "psi", "r", "kappa"))
    psi_s = np.gradient(psi, s, edge_order=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        K = np.where(r > 1e-12 * s[-1], psi_s * np.sin(psi) / r, (kappa / 2) ** 2)
    return kappa, K


def surface_mesh(result, n_theta=64):
    """Vertices (n, 3), triangles (m, 3) and vertex fields of the surface of revolution."""
    kappa, K = _curvatures(result.profile)
    x, cells, node = closed_surface(result, n_theta)  # counter-clockwise seen from outside
    fields = {"kappa": kappa[node], "K": K[node],
              "velocity": result.w * np.column_stack([-x[:, 1], x[:, 0], np.zeros(len(x))])}
    return x, cells, fields


def _functions(msh, x, fields, comm):
    """P1 functions on msh with the given vertex values (matched by coordinates)."""
    V = compat.lagrange_space(msh, 1)
    key = lambda p: tuple(np.round(p, 10))  # noqa: E731
    where = {key(p): i for i, p in enumerate(x)}
    order = np.array([where[key(p[: x.shape[1]])] for p in V.tabulate_dof_coordinates()[:, : x.shape[1]]])
    out = []
    for name, vals in fields.items():
        vals = np.asarray(vals)
        if vals.ndim == 1:
            f = fem.Function(V, name=name)
            f.x.array[:] = vals[order]
        else:
            W = compat.lagrange_space(msh, 1, (vals.shape[1],))
            f = fem.Function(W, name=name)
            f.x.array[:] = vals[order].reshape(-1)
        out.append(f)
    return out


def _write(msh, functions, path, comm):
    """path.xdmf with its path.h5 (and path.bp), written beside and renamed into place."""
    written = [f"{path}.h5", f"{path}.xdmf"] + ([f"{path}.bp"] if compat.has_vtx() else [])

    def produce(names):
        stem = names[1][: -len(".xdmf")]
        with io.XDMFFile(comm, f"{stem}.xdmf", "w") as xdmf:
            xdmf.write_mesh(msh)
            for f in functions:
                xdmf.write_function(f)
        if compat.has_vtx():
            with io.VTXWriter(comm, f"{stem}.bp", functions) as vtx:
                vtx.write(0.0)
    staged(written, produce)
    return written[1:]


def write_surface(result, path, n_theta=64, comm=MPI.COMM_WORLD):
    """Write the surface of revolution to path.xdmf (and path.bp); returns the file names."""
    def write():
        x, cells, fields = surface_mesh(result, n_theta)
        msh = mesh.create_mesh(MPI.COMM_SELF, cells, x, compat.coordinate_domain("triangle", 3))
        return _write(msh, _functions(msh, x, fields, MPI.COMM_SELF), path, MPI.COMM_SELF)
    return on_root(write, comm, f"{path}.xdmf")


def write_profile(result, path, comm=MPI.COMM_WORLD):
    """Write the profile curve with psi, kappa, r and s to path.xdmf (and path.bp)."""
    def write():
        prof = {k: np.asarray(v, dtype=float) for k, v in result.profile.items()}
        x = np.column_stack([prof["r"], np.zeros_like(prof["r"]), prof["z"]])
        n = len(x)
        cells = np.column_stack([np.arange(n - 1), np.arange(1, n)]).astype(np.int64)
        msh = mesh.create_mesh(MPI.COMM_SELF, cells, x, compat.coordinate_domain("interval", 3))
        fields = {k: prof[k] for k in ("psi", "kappa", "r", "s")}
        return _write(msh, _functions(msh, x, fields, MPI.COMM_SELF), path, MPI.COMM_SELF)
    return on_root(write, comm, f"{path}.xdmf")

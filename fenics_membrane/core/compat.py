"""The differences between the dolfinx releases we support, and nothing else.

Debian 12 ships dolfinx 0.5.2 (ufl 2022.2), Debian 13 ships dolfinx 0.9.0 (ufl 2024.2).
"""

import logging
import sys

import dolfinx
import dolfinx.fem.petsc  # noqa: F401  (not imported by dolfinx.fem on every release)
from dolfinx import fem, mesh

DOLFINX_VERSION = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
OLD = DOLFINX_VERSION < (0, 7)

if OLD:
    # ffcx 0.5 compiles with cffi's verbose=True, which sets the root logger to INFO:
    # every form compilation prints the C compiler's command lines. Drop those.
    logging.getLogger().addFilter(lambda record: record.levelno >= logging.WARNING)


def blocks_partitioner(comm, nparts, *args):
    """A cell partitioner for the chain of cells of dolfinx's create_interval: the cell
    with vertices (i, i + 1) goes to rank i * nparts // n, and a cell next to another
    rank's block also to that rank as a ghost (dolfinx finds the vertices shared between
    ranks from these ghosts; without them the halves are not joined). The arguments are
    (comm, nparts, tdim, cells, ghost_mode) in dolfinx 0.5, (comm, nparts, cell_types,
    cells) in 0.9."""
    import numpy as np
    from dolfinx import graph
    cells = args[1].array if OLD else args[1][0]
    i = np.asarray(cells, dtype=np.int64).reshape(-1, 2).min(axis=1)
    n = comm.allreduce(len(i))
    owner = i * nparts // n
    before = np.where(i > 0, (i - 1) * nparts // n, owner)
    after = np.where(i < n - 1, (i + 1) * nparts // n, owner)
    dest = [owner, np.where(before != owner, before, -1), np.where(after != owner, after, -1)]
    dest = np.stack(dest, axis=1)
    keep = dest >= 0
    offsets = np.concatenate([[0], np.cumsum(keep.sum(axis=1))]).astype(np.int32)
    array = dest[keep].astype(np.int32)
    return graph.create_adjacencylist(array, offsets) if OLD else graph.adjacencylist(array, offsets)


def unit_interval(comm, cells):
    """The mesh of [0, 1] with cells cells.

    FFCx 0.5 sets the variant of a mesh's coordinate element to "equispaced", in place,
    whenever it compiles a form on that mesh (a cache miss), and the variant is part of
    every later form's signature: so the forms of a solver got other signatures, and
    missed the cache, depending on whether an earlier form on its mesh had been compiled
    in this process. The mesh is made here with the variant already set.

    On several ranks the cells are dealt out in contiguous blocks (blocks_partitioner):
    the default graph partitioner gives the same halves of the chain but took 16.6 ms of
    a new solver on two ranks (dolfinx 0.5; 9.5 ms on 0.9), the blocks 1.1 ms."""
    msh = mesh.create_interval(comm, cells, [0.0, 1.0], ghost_mode=mesh.GhostMode.none,
                               partitioner=blocks_partitioner)
    if OLD:
        import ufl
        domain = msh.ufl_domain()
        el = domain._ufl_coordinate_element
        if el._sub_element._variant is None:
            domain._ufl_coordinate_element = ufl.VectorElement(ufl.FiniteElement(
                el.family(), el.cell(), el.degree(), el.quadrature_scheme(),
                variant="equispaced"))
    return msh


def mixed_space(msh, degree, n):
    """The space of n P_degree Lagrange fields, as one mixed space."""
    if OLD:
        import ufl
        el = ufl.FiniteElement("Lagrange", msh.ufl_cell(), degree)
        return fem.FunctionSpace(msh, ufl.MixedElement([el] * n))
    import basix.ufl
    el = basix.ufl.element("Lagrange", msh.basix_cell(), degree)
    return fem.functionspace(msh, basix.ufl.mixed_element([el] * n))


def cache_dir(check=False):
    """The project's own directory of compiled forms: $FENICS_MEMBRANE_CACHE, else
    ~/.cache/fenics/membrane. FFCx lists its cache directory once for every form it
    loads, so the time grows with the directory's size: in dolfinx's shared
    ~/.cache/fenics, at 2000 entries, that was 65 ms of a 0.6 s CLI solve; our forms alone
    (fenics-membrane warm) are a few hundred.

    FFCx makes the directory at the first form. A path that is there but not a directory
    is an InputError naming the variable (FFCx's FileExistsError otherwise); with check,
    so is a missing one that cannot be made (FileNotFoundError, NotADirectoryError): its
    missing folders are made and removed again (one process at a time: the CLI checks on
    rank 0)."""
    import os
    import pathlib
    given = os.environ.get("FENICS_MEMBRANE_CACHE")
    path = given or str(pathlib.Path.home() / ".cache" / "fenics" / "membrane")
    if os.path.isdir(path):
        return path
    from .scene import InputError
    what = f"FENICS_MEMBRANE_CACHE={given}" if given else \
        f"the form cache {path} (set FENICS_MEMBRANE_CACHE to another folder)"
    if os.path.lexists(path):
        raise InputError(f"{what}: not a folder")
    missing, made = [], []
    head = os.path.abspath(path)
    while check and not os.path.lexists(head):
        missing.append(head)
        head = os.path.dirname(head)
    try:
        for folder in reversed(missing):
            os.mkdir(folder)
            made.append(folder)
    except OSError as e:
        raise InputError(f"{what}: cannot make the folder ({e.strerror or e})") from None
    finally:
        for folder in reversed(made):
            os.rmdir(folder)
    return path


def collect_garbage(comm):
    """Destroy the PETSc objects dropped on comm (collective). petsc4py 3.18 (Debian 12)
    destroys a dropped Vec or Mat only here: without it every copied state stayed in
    memory (14 KB a copy at 256 P2 cells; discover grew by 60 MB a start, 19 GB at w = 0,
    Vhat = 0.6). Called before every Newton solve, SNES's (ShapeSolver.solve) and
    deflation's (Deflation.solve)."""
    from petsc4py import PETSc
    PETSc.garbage_cleanup(comm)


def finalize_petsc(comm):
    """End SLEPc and PETSc on every rank at once, before the interpreter exits (several
    ranks). At exit petsc4py 3.18 (Debian 12) cleans up garbage rank by rank, and a rank that
    holds some duplicates a communicator there, a collective that the other ranks, already
    in MPI_Finalize, never join: `phase` on 2 ranks with one w value (rank 1 computes no row)
    hung after writing its table. Their own finalization, called by all ranks together,
    ends cleanly. For the command's entry point only (cli.console): nothing PETSc works
    afterwards."""
    if comm.size == 1:
        return
    from petsc4py import PETSc
    comm.Barrier()
    slepc = sys.modules.get("slepc4py.SLEPc")
    if slepc is not None and hasattr(slepc, "_finalize"):
        slepc._finalize()
    if hasattr(PETSc, "_finalize"):
        PETSc._finalize()


def _loaded_once(original):
    """FFCx's get_cached_module, for a compiled module in the cache: loaded by its path, and
    once per process.

    FFCx (0.5 and 0.9 alike) builds a new FileFinder of the cache directory for every form it
    loads, which lists the directory: at the 1900 entries of a cache that holds every model
    and degree that was 1.2 ms a form, 25 ms of a new solver's 53. The module's file name is
    FFCx's own (module_name + an extension suffix, ready when module_name.c.cached exists);
    anything else (a module still to compile, or being compiled) goes to FFCx."""
    import importlib.machinery
    import importlib.util
    import pathlib
    loaded = {}

    def get_cached_module(module_name, object_names, cache_dir, timeout):
        key = (str(cache_dir), module_name)
        mod = loaded.get(key)
        if mod is None and pathlib.Path(cache_dir, module_name + ".c.cached").exists():
            for suffix in importlib.machinery.EXTENSION_SUFFIXES:
                path = pathlib.Path(cache_dir, module_name + suffix)
                if path.exists():
                    spec = importlib.util.spec_from_file_location(module_name, path)
                    mod = importlib.util.module_from_spec(spec)
                    spec.loader.exec_module(mod)
                    loaded[key] = mod
                    break
        if mod is None:
            return original(module_name, object_names, cache_dir, timeout)
        return [getattr(mod.lib, name) for name in object_names], mod

    get_cached_module.original = original
    return get_cached_module


def _install_loader():
    from ffcx.codegeneration import jit
    if not hasattr(jit.get_cached_module, "original"):
        jit.get_cached_module = _loaded_once(jit.get_cached_module)


_install_loader()


def form(a, jit=None):
    """Compile a UFL form; jit holds the JIT options (cache dir, C flags; the cache dir
    defaults to cache_dir())."""
    jit = dict({"cache_dir": cache_dir()}, **(jit or {}))
    key = "jit_params" if OLD else "jit_options"
    return fem.form(a, **{key: jit})


def interpolate(u, f):
    """u.interpolate(f) for a callable f(x) on all cells. dolfinx's Function.interpolate
    first offers f to the C++ overloads for Functions and Expressions, and pybind11's
    TypeError message formats the repr of the cell array: about 1 ms a call at 256 cells,
    three times a set_guess. Here the interpolation points go straight to f."""
    import numpy as np
    V = u.function_space
    imap = V.mesh.topology.index_map(V.mesh.topology.dim)
    cells = np.arange(imap.size_local + imap.num_ghosts, dtype=np.int32)
    geometry = V.mesh._mesh if OLD else V.mesh.geometry._cpp_object
    x = dolfinx.cpp.fem.interpolation_coords(V.element, geometry, cells)
    u._cpp_object.interpolate(np.asarray(f(x), dtype=u.x.array.dtype), cells)


def scatter_forward(u):
    """Update the ghost values of a Function from their owners."""
    u.x.scatter_forward()


def has_vtx():
    """VTXWriter needs ADIOS2, which Debian 12's dolfinx 0.5.2 lacks."""
    try:
        from dolfinx.io import VTXWriter  # noqa: F401
    except ImportError:
        return False
    return True


def lagrange_space(msh, degree=1, shape=None):
    """A Lagrange space on msh: scalar, or vector valued with the given shape."""
    if OLD:
        if shape is None:
            return fem.FunctionSpace(msh, ("Lagrange", degree))
        return fem.VectorFunctionSpace(msh, ("Lagrange", degree), dim=shape[0])
    return fem.functionspace(msh, ("Lagrange", degree) + ((tuple(shape),) if shape else ()))


def coordinate_domain(cell, gdim):
    """The ufl.Mesh of affine `cell` ("interval", "triangle") cells in gdim dimensions."""
    import ufl
    if OLD:
        return ufl.Mesh(ufl.VectorElement("Lagrange", ufl.Cell(cell, geometric_dimension=gdim), 1,
                                          dim=gdim))
    import basix.ufl
    return ufl.Mesh(basix.ufl.element("Lagrange", cell, 1, shape=(gdim,)))

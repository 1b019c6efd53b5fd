"""Start-up costs of the command line that are ours to avoid (benchmarks/performance/startup.py).

Measured on a warm solve (`python3 -m fenics_membrane solve --reduced-volume 0.75`,
Debian 12): MPI_Init of a process started without mpirun, 0.32 .. 0.5 s, of
which Open MPI's singleton server (an orted it forks) and its network transports are
most; ufl's and ffcx's `pkg_resources.get_distribution`, 0.14 .. 0.27 s, only to read
their version strings.
"""

import os
import sys

# A process that mpirun did not start is a singleton: one rank, talking to itself only.
SINGLETON_MPI = {"OMPI_MCA_ess_singleton_isolated": "1",  # no orted
                 "OMPI_MCA_pml": "ob1", "OMPI_MCA_btl": "self"}


def launched_by_mpirun():
    return any(k in os.environ for k in ("OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK",
                                         "PMI_SIZE", "MPI_LOCALNRANKS"))


def init_mpi():
    """Initialise MPI; a singleton without the server and transports it does not use.

    The variables are set only for MPI_Init and restored after it, so that processes
    this one starts (mpirun in the benchmarks) see the environment unchanged. Settings
    the user made (any of these variables already set) are kept.
    """
    if launched_by_mpirun() or any(k in os.environ for k in SINGLETON_MPI):
        from mpi4py import MPI  # noqa: F401
        return
    os.environ.update(SINGLETON_MPI)
    try:
        from mpi4py import MPI  # noqa: F401
    finally:
        for k in SINGLETON_MPI:
            os.environ.pop(k, None)


class _Distribution:
    def __init__(self, name):
        from importlib import metadata
        self.version = metadata.version(name)


def import_fenics():
    """Import ufl and ffcx with importlib.metadata standing in for pkg_resources, which
    they (ufl 2022.2, ffcx 0.5) import only for get_distribution(...).version; the
    stand-in is removed afterwards, so a later `import pkg_resources` is the real one."""
    if "pkg_resources" in sys.modules:
        import ufl  # noqa: F401
        return
    import types
    stub = types.ModuleType("pkg_resources")
    stub.get_distribution = _Distribution
    sys.modules["pkg_resources"] = stub
    try:
        import ufl  # noqa: F401
        try:
            import ffcx  # noqa: F401
        except ImportError:
            pass
    finally:
        if sys.modules.get("pkg_resources") is stub:
            del sys.modules["pkg_resources"]

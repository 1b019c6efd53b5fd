import sys

from .core import startup

startup.init_mpi()  # noqa: E402  (before anything imports mpi4py)
startup.import_fenics()

from .cli import console  # noqa: E402

sys.exit(console())

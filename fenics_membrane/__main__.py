import signal
import sys

# Ctrl-C (or SIGTERM, SIGUSR1) in the start-up below is noted, and acted on after it by
# cli.console (a KeyboardInterrupt inside MPI_Init or an import is a traceback)
_noted = []
for _sig in (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1):
    signal.signal(_sig, lambda signum, frame: _noted.append(signum))

from .core import startup  # noqa: E402

startup.init_mpi()  # noqa: E402  (before anything imports mpi4py)
startup.import_fenics()

from .cli import console  # noqa: E402

sys.exit(console(_noted))

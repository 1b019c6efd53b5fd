"""Ctrl-C and SIGTERM: serially an interrupt at once; on several ranks a mark, acted on by
every rank together at the next safe point (fenics_membrane/core/interrupt.py marks it for
the solver)."""

import os
import signal


_PENDING = [False]  # a signal arrived on this rank (several ranks: not yet acted on)


def _interrupt(signum, frame):
    """Serial: Ctrl-C at once. On several ranks an exception in one rank while another
    waits in a collective would hang both, so the first signal only marks the rank, and
    the run stops at the next point of a branch, on every rank together (_stop_here);
    a second signal stops at once."""
    from mpi4py import MPI

    from ..core import interrupt
    if MPI.COMM_WORLD.size == 1 or _PENDING[0]:
        interrupt.pending = True
        raise KeyboardInterrupt
    _PENDING[0] = True
    _drop_terminal_stdout()


def _drop_terminal_stdout():
    """Under mpirun a rank's stdout is a pseudo-terminal that mpirun stops reading once it
    passes on Ctrl-C: the rank's next write (a -snes_monitor line) then blocks until the
    kill, short of the point where it would save (measured: Open MPI 4 with -snes_monitor,
    3 runs in 8 saved nothing, each stuck in write(1)). So from the first signal on, a
    terminal stdout goes to /dev/null; a file or a pipe is kept (stderr, where the run
    says it was interrupted, is a pipe under mpirun, and is read to the end)."""
    if not os.isatty(1):  # (no flush first: that write could block too)
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
    finally:
        os.close(null)


def _stop_here(comm):
    """A safe point (after a branch point): KeyboardInterrupt on every rank if any rank
    was signalled."""
    from mpi4py import MPI
    if comm.size > 1 and comm.allreduce(_PENDING[0], op=MPI.LOR):
        raise KeyboardInterrupt


def _on_sigterm():
    """SIGTERM (what mpirun sends its ranks on Ctrl-C, and kill's default) is handled as
    Ctrl-C, and SIGINT by the same handler (see _interrupt; it also marks the interrupt for
    the solver, interrupt.py): a branch saves its converged points. Returns the previous
    handlers."""
    from ..core import interrupt
    _PENDING[0] = interrupt.pending = False
    sigs = [signal.SIGTERM, signal.SIGINT]
    try:
        return {s: signal.signal(s, _interrupt) for s in sigs}
    except ValueError:  # not the main thread
        return None

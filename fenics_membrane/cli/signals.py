"""Ctrl-C, SIGTERM and SIGUSR1: serially an interrupt at once; on several ranks a mark, acted
on by every rank together at the next safe point (fenics_membrane/core/interrupt.py marks it
for the solver); during the command's start-up and exit only noted (_noting, _act_on)."""

import os
import signal


_PENDING = [False]  # a signal arrived on this rank (several ranks: not yet acted on)
# SIGUSR1 as well: mpirun passes it on to its ranks at once and kills none of them (Ctrl-C:
# SIGTERM, then SIGKILL; docs/cli.md), so that every rank has the time to save
_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGUSR1)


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
    if signum != signal.SIGUSR1:  # mpirun goes on reading the ranks' output after SIGUSR1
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
    """A safe point (after a branch point, and before a result replaces a file):
    KeyboardInterrupt on every rank if any rank was signalled (collective)."""
    if _signalled(comm):
        raise KeyboardInterrupt


def _signalled(comm):
    """Whether any rank was signalled and the run has not stopped for it (on every rank
    alike: collective on several ranks; serially the signal has raised already)."""
    from mpi4py import MPI
    return comm.size > 1 and comm.allreduce(_PENDING[0], op=MPI.LOR)


def _on_sigterm():
    """SIGTERM (what mpirun sends its ranks on Ctrl-C, and kill's default) and SIGUSR1 (what
    mpirun passes on at once) are handled as Ctrl-C, and SIGINT by the same handler (see
    _interrupt; it also marks the interrupt for the solver, interrupt.py): a branch saves
    its converged points. Returns the previous handlers."""
    from ..core import interrupt
    _PENDING[0] = interrupt.pending = False
    try:
        return {s: signal.signal(s, _interrupt) for s in _SIGNALS}
    except ValueError:  # not the main thread
        return None


def _noting(noted):
    """The start-up and the exit of the command (cli.console): a signal is only appended to
    the list noted, to be acted on after it (_act_on). A KeyboardInterrupt raised inside an
    import comes out as an ImportError (MPI_Init's, dolfinx.cpp's: 'initialization
    failed', a traceback), and one inside MPI_Finalize at exit as a traceback."""
    def note(signum, frame):
        noted.append(signum)
    for s in _SIGNALS:
        signal.signal(s, note)


def _act_on(noted):
    """The start-up is over: from here on a signal raises KeyboardInterrupt (until main
    installs _interrupt), and one noted during the start-up does so now."""
    def stop(signum, frame):
        raise KeyboardInterrupt
    for s in _SIGNALS:
        signal.signal(s, stop)
    if noted:
        raise KeyboardInterrupt

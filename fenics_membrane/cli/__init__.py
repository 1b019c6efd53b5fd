"""The command line, fenics-membrane COMMAND [options] [-petsc_option ...]: its entry points
(console, main, run) and the dispatcher that runs a command from its module.

commands (one module each):
  solve     one equilibrium shape            branch    a branch, natural or pseudo-arclength
  discover  distinct solutions by deflation  sweep     a (w, Vhat) grid over the MPI ranks
  plot      figures of a saved result        export    ParaView files and CSV of a result
  diagram   every branch over a parameter, by deflated continuation (no start needed)
  phase     the lowest-energy stable state over (w, Vhat) or (J, Vhat), over the MPI ranks
  warm      the forms compiled into the form cache

and beside them: parser (the options and --help), validate (input checked before any
work), petsc (PETSc's options), signals (Ctrl-C and SIGTERM), common (what several
commands share). A command's module, which imports what the command solves with (dolfinx
among it), is imported only after the parser's and validate's checks.
"""

import importlib
import os
import signal
import sys

from ..core.scene import InputError
from .common import _say
from .petsc import _APART, _drop_failed_solvers, _one_line, _split_petsc
from .signals import _act_on, _noting, _on_sigterm
from .validate import _inputs

from .common import _outputs
from .parser import parser
from .petsc import _check_petsc, _failed_alike
from .validate import _validate


def run(argv):
    """Parse, validate and run one command; the PETSc options it inserted are removed
    again at the end (so that run can be called repeatedly in one process)."""
    ours, petsc = _split_petsc(argv)
    args = parser().parse_args(ours)
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    _validate(args, comm)
    from petsc4py import PETSc
    opts = PETSc.Options()
    before = opts.getAll()  # restored at the end (a value given here replaces one set)
    # several ranks with PETSc options: a communicator of their own to agree on a failure
    agree = comm.Dup() if petsc and comm.size > 1 else None
    try:
        if petsc:
            opts.insertString(" ".join(petsc))
            _check_petsc(petsc)
        try:
            code = _run(args, comm)
            if petsc:  # a solve inside may have failed with them and been recovered from
                _drop_failed_solvers(comm)  # (deflation's damped Newton): its objects now
            return code
        except Exception as e:  # options PETSc takes, that this solver cannot run with
            if not petsc:
                raise
            why = _one_line(e) if isinstance(e, PETSc.Error) else None
            if agree is not None:
                why = _failed_alike(agree, why)
                if why is _APART:  # a rank did not fail: main ends them all
                    agree = None
                    raise
            if why is None:
                raise
        _drop_failed_solvers(comm)
        raise InputError(f"PETSc options {' '.join(petsc)}: the solve failed with them "
                         f"({why})")
    finally:
        for key, value in opts.getAll().items():
            if key not in before:
                opts.delValue(key)
            elif value != before[key]:
                opts.setValue(key, before[key])
        if agree is not None:
            agree.Free()


def console(noted=None):
    """The command's entry point: main, then SLEPc and PETSc ended on every rank at once
    (compat.finalize_petsc: petsc4py's exit could hang one rank). A signal in the start-up
    (MPI_Init, the imports of dolfinx) or at the exit is noted, not raised inside them
    (signals._noting); one noted in the start-up ends the command after it: exit status
    130, one line. noted: the signals a caller's own start-up noted (__main__)."""
    noted = [] if noted is None else noted
    _noting(noted)
    from mpi4py import MPI
    try:
        from ..core import compat
        _act_on(noted)
        code = main()
        compat.finalize_petsc(MPI.COMM_WORLD)
    except KeyboardInterrupt:  # in the start-up, or after main
        _say(MPI.COMM_WORLD, "interrupted")
        code = 130
    finally:  # (--help and --version too) the interpreter's exit, MPI_Finalize, from here on
        _noting([])
    return code


def main(argv=None):
    """Run the CLI; errors are one line on stderr, printed once (by rank 0)."""
    from mpi4py import MPI
    comm = MPI.COMM_WORLD
    argv = sys.argv[1:] if argv is None else argv
    previous = _on_sigterm()
    try:
        return run(argv)
    except InputError as e:  # raised on every rank alike (validation, output.on_root)
        _say(comm, f"error: {e}")
        return 2
    except KeyboardInterrupt:
        _say(comm, "interrupted")
        return 130
    except Exception as e:  # a failure of ours: one line, unless debugging
        if os.environ.get("FENICS_MEMBRANE_DEBUG"):
            raise
        where = f" on rank {comm.rank}" if comm.size > 1 else ""
        if comm.rank == 0 or comm.size > 1:
            print(f"fenics-membrane: internal error{where}: {type(e).__name__}: "
                  f"{_one_line(e)} (set FENICS_MEMBRANE_DEBUG=1 for a traceback)",
                  file=sys.stderr)
        if comm.size > 1:  # the other ranks may wait in a collective: end them
            sys.stderr.flush()
            comm.Abort(1)
        return 1
    finally:
        for sig, handler in (previous or {}).items():
            signal.signal(sig, handler)


def _run(args, comm):
    """One command: its outputs checked writable and its input checked, then its module
    imported and run."""
    from ..io import output
    output.check_writable(_outputs(args), comm)
    inputs = _inputs(args, comm)
    return _command(args.command).run(args, comm, *inputs)


def _command(name):
    """The module of a command (fenics_membrane/cli/NAME.py)."""
    return importlib.import_module(f"{__name__}.{name}")

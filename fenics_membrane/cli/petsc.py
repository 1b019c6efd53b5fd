"""PETSc options on the command line: told apart from ours, checked before any work, and
what follows when a solve fails with them (the ranks agree that all failed; PETSc's
objects of the failed solve destroyed quietly; its error on one line)."""

import math
import re
import sys

from ..core.scene import InputError


def _is_number(token):
    try:
        float(token)
        return True
    except ValueError:
        return False


def _is_petsc(token):
    """-name, not --name, and not a number such as -inf or -1e3 (an option's value)."""
    return token.startswith("-") and not token.startswith("--") and token[1:2].isalpha() \
        and not _is_number(token)


def _split_petsc(argv):
    """Split argv into ours (--long) and PETSc's (-single_dash, each with its value if any).

    A negative number after one of our flags (--w -inf, --guess-amplitude -0.2,
    --w-values -1,2) is that flag's value, joined as --flag=value so that argparse takes
    it so too.
    """
    ours, petsc, i = [], [], 0
    while i < len(argv):
        if _is_petsc(argv[i]):
            has_value = i + 1 < len(argv) and not argv[i + 1].startswith("--") \
                and not _is_petsc(argv[i + 1])
            petsc += argv[i:i + 1 + has_value]
            i += 1 + has_value
        elif argv[i].startswith("--") and "=" not in argv[i] and i + 1 < len(argv) \
                and argv[i + 1].startswith("-") and not argv[i + 1].startswith("--") \
                and not _is_petsc(argv[i + 1]):
            ours.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            ours.append(argv[i])
            i += 1
    return ours, petsc



def _check_petsc(petsc):
    """Refuse PETSc options that PETSc rejects or that make no sense (InputError)."""
    from mpi4py import MPI
    from petsc4py import PETSc
    opts = PETSc.Options()

    def trial():
        snes = PETSc.SNES().create(MPI.COMM_SELF)
        try:
            snes.setFromOptions()
            snes.getKSP().setFromOptions()
            rtol, atol, stol, max_it = snes.getTolerances()
            if max_it < 0 or not all(math.isfinite(v) and v >= 0 for v in (rtol, atol, stol)):
                return "tolerances must be finite and >= 0, -snes_max_it >= 0"
            opts.getInt("membrane_serial_below", 0)  # ours (solver.work_comm): an integer
        except PETSc.Error as e:
            kind = {56: "not supported", 62: "invalid argument", 63: "out of range or not "
                    "a number", 86: "unknown type"}.get(e.ierr, "rejected")
            return f"{kind}: PETSc error {e.ierr}"
        finally:
            snes.destroy()
        return None

    if trial() is None:
        return
    # find the culprit: each option alone
    pairs, i = [], 0
    while i < len(petsc):
        has_value = i + 1 < len(petsc) and not _is_petsc(petsc[i + 1])
        pairs.append(petsc[i:i + 1 + has_value])
        i += 1 + has_value
    every = dict(opts.getAll())
    for k in every:
        opts.delValue(k)
    try:
        for pair in pairs:
            opts.insertString(" ".join(pair))
            why = trial()
            for k in dict(opts.getAll()):
                opts.delValue(k)
            if why:
                raise InputError(f"PETSc option {' '.join(pair)}: invalid ({why})")
        raise InputError(f"PETSc options {' '.join(petsc)}: invalid together")
    finally:
        for k, v in every.items():
            opts.setValue(k, v)



# how long the ranks wait for each other to agree that all failed (_failed_alike)
AGREE_SECONDS = 10.0
_APART = object()


def _failed_alike(agree, why):
    """After the solve raised on this rank (several ranks, PETSc options given): rank 0's
    why (its PETSc error on one line, or None for an error of another kind) on every rank
    if every rank raised too, else _APART. A failure inside PETSc is collective: on the
    serial path rank 0's error reaches the other ranks (solver.work_comm), on the shared
    mesh each rank fails in the same call. Agreement is a nonblocking barrier on a
    communicator of its own (no collective of the solve can match it) that every rank must
    reach within AGREE_SECONDS."""
    import time
    req = agree.Ibarrier()
    deadline = time.monotonic() + AGREE_SECONDS
    while not req.Test():
        if time.monotonic() > deadline:
            return _APART
        time.sleep(0.005)
    return agree.bcast(why, root=0)



def _drop_failed_solvers(comm):
    """Destroy now, quietly, the PETSc objects of a solve that failed inside PETSc: on PETSc
    3.22 (Debian 13) destroying them fails again (a Jacobi PC that never set up pops a read
    lock it never took) and prints PETSc's call stack, at exit or wherever Python's
    collector meets them, after the one line that says what went wrong. Collective on comm
    (on several ranks the shared mesh's solvers live on it; every rank failed alike)."""
    import gc
    import io

    from petsc4py import PETSc
    hook, stderr = sys.unraisablehook, sys.stderr
    # (petsc4py's destructor prints the error to sys.stderr, then reports it unraisable)
    sys.unraisablehook, sys.stderr = (lambda *args: None), io.StringIO()
    PETSc.Sys.pushErrorHandler("ignore")
    try:
        gc.collect()
        for c in (PETSc.COMM_SELF,) + ((comm,) if comm.size > 1 else ()):
            try:
                PETSc.garbage_cleanup(c)
            except PETSc.Error:
                pass
    finally:
        PETSc.Sys.popErrorHandler()
        sys.unraisablehook, sys.stderr = hook, stderr


def _one_line(e):
    """An exception's message on one line: a PETSc error's is its code and last line
    (the reason; the lines between are PETSc's call stack)."""
    lines = [re.sub(r"^\[\d+\]\s*", "", x).strip() for x in str(e).splitlines()]
    lines = [x for x in lines if x]
    if len(lines) <= 1:
        return lines[0] if lines else ""
    return f"{lines[0]}: {lines[-1]}"


"""Which ranks solve a problem: below a size the whole problem on every rank and its
Newton solve on rank 0 alone, its answer broadcast; above it the mesh shared.
"""

import math
import time

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

# Two ranks pay only above a few thousand unknowns. Below that a Newton step
# is mostly Python work that every rank repeats, sharing the mesh adds messages and the
# gather of the field block for its redundant LU, and two processes computing at once
# slow each other down (on this 2-core machine each by about 10 %, whatever they compute).
# So a solver handed several ranks builds a problem with fewer unknowns than this on each
# rank alone (MPI_COMM_SELF), and its Newton solve runs on rank 0 while the other ranks
# wait without spinning; they take rank 0's answer in one broadcast. All else (the
# diagnostics, stability, continuation's own corrector) each rank computes from that same
# state. Measured side by side (benchmarks/performance/ranks.py, P2, two ranks over one, on a calm
# host): sharing the mesh 1.05 at 256 cells (1543 unknowns), 0.97 .. 1.02 at 512, 0.92 at
# 768, 0.91 .. 0.95 at 1024, 0.83 .. 0.86 at 4096; serial 1.00 .. 1.03 (docs/performance.md).
# -membrane_serial_below N sets the crossover (0: always share the mesh).
SERIAL_BELOW = 4000
# how long a waiting rank sleeps between its tests of the broadcast (rank 0 does not wait
# for it: a shorter sleep only wakes the idle core more often)
IDLE_SECONDS = 2e-4
_SENT = []  # rank 0's broadcasts of serial solves not yet found complete (share)


def work_comm(comm, n, prefix=""):
    """The communicator a solver of n unknowns given `comm` works on: comm itself, or
    MPI_COMM_SELF (the problem whole on every rank, its solve on rank 0) below the
    crossover SERIAL_BELOW."""
    if comm.size == 1:
        return comm
    below = PETSc.Options().getInt(prefix + "membrane_serial_below", SERIAL_BELOW)
    return MPI.COMM_SELF if n < below else comm


def share(comm, X, reason=0, its=0, seconds=0.0, failed=False):
    """A serial solve (below SERIAL_BELOW) on the ranks of comm: rank 0's state X,
    reason, iterations and time to every rank in one broadcast (into X on the other
    ranks), for which the other ranks wait without spinning a core (a busy wait would
    slow rank 0's solve). failed: rank 0's solve raised, and so do the others. Returns
    None when failed, else (reason, iterations, seconds)."""
    buf = np.empty(X.getSize() + 3)
    if comm.rank == 0 and failed:
        buf[:] = math.nan  # (the state may be locked by the failed solve)
    elif comm.rank == 0:
        buf[:-3] = X.getArray(readonly=True)
        buf[-3:] = (reason, its, seconds)
    req = comm.Ibcast(buf, root=0)
    if comm.rank == 0:
        # rank 0 goes on at once; the broadcast completes while it computes on (the
        # requests, and their buffers, are kept until they are found complete)
        _SENT[:] = [sent for sent in _SENT if not sent[0].Test()] + [(req, buf)]
    else:
        while not req.Test():
            time.sleep(IDLE_SECONDS)
        if math.isnan(buf[-3]):
            raise RuntimeError("the Newton solve on rank 0 raised an error (see rank 0)")
        X.setArray(buf[:-3])
    if failed:
        return None
    return int(buf[-3]), int(buf[-2]), float(buf[-1])

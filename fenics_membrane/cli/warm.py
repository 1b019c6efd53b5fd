"""warm: the forms of every model and term set compiled into the form cache, so that later
runs start warm."""

from mpi4py import MPI

from ..core.scene import MAX_DEGREE, InputError
from ..studies import warm
from .validate import _floats


def run(args, comm):
    """Compile the forms of --degrees (rank 0; the other ranks wait); exit status 0."""
    degrees = _floats(args.degrees, "--degrees")
    if not degrees or any(k != int(k) or not 1 <= k <= MAX_DEGREE for k in degrees):
        raise InputError(f"--degrees must be integers in [1, {MAX_DEGREE}], got {args.degrees}")
    say = (lambda k, name, sec: print(f"P{k} {name}: {sec:.2f} s")) \
        if comm.rank == 0 and not args.quiet else None
    # every rank compiles into the same cache; on several ranks rank 0 alone does it
    if comm.rank == 0:
        done = warm.warm([int(k) for k in degrees], not args.no_stability, MPI.COMM_SELF, say)
        if say:
            print(f"the forms of {len(done)} term sets compiled or found in the cache, "
                  f"{sum(d[2] for d in done):.1f} s")
    comm.Barrier()
    return 0


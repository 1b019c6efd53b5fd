"""Many independent solves at once: a sweep over (w, Vhat), spread over MPI ranks.

Each rank solves its share of the w values on its own communicator (MPI_COMM_SELF):
for each w, a branch in Vhat from `start` through the grid, by natural continuation
from the named guess. Rank 0 gathers everything into one result, in grid order. This
is how a phase diagram is drawn: run it under mpirun -n P.
"""

from mpi4py import MPI

from . import arguments, drivers
from ..io.results import Result
from ..core.scene import InputError, Scene


def sweep(scene: Scene, w_values, vhat_values, guess="oblate", start=None, comm=MPI.COMM_WORLD,
          progress=None, amplitude=0.1):
    """Results for every (w, Vhat) on the grid; None where a branch did not reach it.

    Returns {"w": [...], "reduced_volume": [...], "points": [[Result or None per Vhat]
    per w]} on every rank. The scene's own w, p_ext and angular momentum are not used
    (a sweep is at given w and volumes): a scene with p_ext or angular_momentum is refused.
    The scene's model is kept: with reduced_area_difference (BC) or also alpha (ADE) every
    point is in that model (a geometric guess is first solved in SC, as drivers.solve does).
    Each w's branch starts at `start`: by default 0.95 in SC, and in BC and ADE the largest
    Vhat of the grid below 1 (a prescribed Delta a0 need not be reachable at 0.95: the
    oblate there has Delta a = 1.012, the prolate 1.022). w_values and vhat_values are lists
    of distinct finite numbers (a value given twice is refused, InputError, as in phase).
    """
    arguments.check(scene=scene, w_values=w_values, vhat_values=vhat_values, guess=guess,
                    comm=comm, amplitude=amplitude)
    arguments.optional(start=start, progress=progress)
    if scene.p_ext is not None or scene.angular_momentum is not None:
        raise InputError("sweep works at given w and volumes (no p_ext, angular_momentum)")
    w_values, vhat_values = [float(w) for w in w_values], [float(v) for v in vhat_values]
    if start is None:
        start = 0.95 if scene.model == "SC" else max(
            [v for v in vhat_values if v < 1], default=0.95)
    mine = {}
    for i in range(comm.rank, len(w_values), comm.size):
        sc = scene.with_(w=w_values[i])
        _, pts = drivers.points_at(sc, vhat_values, start, guess, amplitude, comm=MPI.COMM_SELF)
        mine[i] = [p.as_dict() if p is not None else None for p in pts]
        if progress:
            progress(i, len(w_values), w_values[i])
    gathered = comm.allgather(mine)
    rows = {}
    for part in gathered:
        rows.update(part)
    points = [[Result.from_dict(d) if d else None for d in rows[i]]
              for i in range(len(w_values))]
    return {"w": w_values, "reduced_volume": vhat_values, "points": points}


def as_dict(result):
    return {"w": result["w"], "reduced_volume": result["reduced_volume"],
            "points": [[p.as_dict() if p else None for p in row] for row in result["points"]]}

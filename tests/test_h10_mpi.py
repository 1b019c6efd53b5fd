"""Adversarial pass (H10) on 2 ranks: the phase diagram's carry pass between rows on
different ranks, and PETSc options the solver cannot run with, for every computing
command. Every assert is collective.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests/test_h10_mpi.py
"""

import math
import os

import pytest
from conftest import assert_collective, run_cli_on_ranks, shared_folder
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, diagram
from fenics_membrane import phase as P

pytestmark = pytest.mark.mpi
comm = MPI.COMM_WORLD
OPTION = "membrane_serial_below"


def _phase(monkeypatch, comm_, drop):
    original = diagram.diagram

    def patched(sc, *a, **k):
        d = original(sc, *a, **k)
        if (sc.angular_momentum or 0.0) in drop:
            for b in d["branches"]:
                b["points"] = [p for p in b["points"] if p.klass != "oblate"]
        return d
    monkeypatch.setattr(diagram, "diagram", patched)
    try:
        return P.phase(Scene(cells=16, degree=4), [0.65], angular_momenta=[0.0, 5.0, 10.0],
                       comm=comm_, modes=1)
    finally:
        monkeypatch.setattr(diagram, "diagram", original)


def _entries(ph):
    return [(p["angular_momentum"], p["class"], p["stable_fixed_w"], p["stable_fixed_J"],
             p["carried"], p["solutions"], p["energy"]) for p in ph["points"]]


def _agree(a, b):
    return len(a) == len(b) and all(
        x[:-1] == y[:-1] and math.isclose(x[-1], y[-1], rel_tol=1e-9) for x, y in zip(a, b))


@pytest.mark.heavy
def test_the_carry_pass_on_two_ranks_gives_the_one_rank_table(monkeypatch):
    """J = 0, 5, 10 spread round-robin (rank 0: J = 0 and 10, rank 1: J = 5); the J = 0 and
    J = 5 rows without their oblate: the oblate is carried from J = 10 (rank 0) to J = 5
    (rank 1) and from there to J = 0 (rank 0), each as a dict between the ranks. The table
    on 2 ranks is the one on 1 rank (computed on each rank alone): classes, stability,
    carried counts, solutions, energies; the same sweeps; the same on both ranks."""
    one = _phase(monkeypatch, MPI.COMM_SELF, (0.0, 5.0))
    two = _phase(monkeypatch, comm, (0.0, 5.0))
    a, b = _entries(one), _entries(two)
    assert_collective(_agree(a, b), msg=f"{a} {b}")
    assert_collective(one["carry_sweeps"] == two["carry_sweeps"] == 2,
                      msg=f"{one['carry_sweeps']} {two['carry_sweeps']}")
    assert_collective(all(p["class"] == "oblate" for p in two["points"]))
    assert_collective(_agree(comm.bcast(b, root=0), b))
    assert_collective([t["rank"] for t in two["timing"]] == [0, 1, 0])


def test_a_rank_without_a_row_takes_part_in_the_carry_pass():
    """One w value on 2 ranks: rank 1 computes no row, and takes part in the carry pass's
    collectives all the same; both ranks return the 1-rank table."""
    kw = dict(w_values=[0.5], modes=1)
    one = P.phase(Scene(cells=16, degree=4), [0.7, 0.65], comm=MPI.COMM_SELF, **kw)
    two = P.phase(Scene(cells=16, degree=4), [0.7, 0.65], comm=comm, **kw)
    key = [(p["class"], p["carried"], p["solutions"]) for p in two["points"]]
    assert_collective(key == [(p["class"], p["carried"], p["solutions"]) for p in one["points"]]
                      and all(math.isclose(p["energy"], q["energy"], rel_tol=1e-9)
                              for p, q in zip(one["points"], two["points"])), msg=str(key))
    assert_collective(comm.bcast(key, root=0) == key and two["carry_sweeps"] == 0)


@pytest.fixture(params=["serial", "shared"])
def path(request):
    """The solver's path on 2 ranks: 'serial' (the default crossover: rank 0 solves, the
    other takes its answer) or 'shared' (conftest's -membrane_serial_below 0)."""
    opts = PETSc.Options()
    before = opts.getString(OPTION) if opts.hasName(OPTION) else None
    if request.param == "serial":
        opts.delValue(OPTION)
    yield request.param
    if before is not None:
        opts.setValue(OPTION, before)
        opts.getString(OPTION)


@pytest.fixture
def folder():
    with shared_folder(comm) as d:
        yield d


def commands(d):
    small = ["--cells", "16", "--quiet"]
    return {
        "branch": ["branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", *small,
                   "--json", f"{d}/b.json"],
        "sweep": ["sweep", "--w-values", "0,1", "--reduced-volumes", "0.9", *small,
                  "--csv", f"{d}/g.csv"],
        "discover": ["discover", "--reduced-volume", "0.8", "--max-solutions", "1", *small,
                     "--json", f"{d}/d.json"],
        "phase": ["phase", "--w-values", "0,1", "--reduced-volumes", "0.8", "--degree", "4",
                  "--modes", "1", *small, "--json", f"{d}/p.json", "--csv", f"{d}/p.csv"],
    }


def _run(capsys, args):
    return run_cli_on_ranks(capsys, args, comm)


# each kind of failure on one path (for time): the Jacobi PC on the shared mesh is the one
# whose destroy failed again on PETSc 3.22 (Debian 13); both kinds on both paths are
# tests/test_robust_mpi.py's (solve)
@pytest.mark.parametrize("path, opts", [("shared", ["-ksp_type", "cg", "-pc_type", "jacobi"]),
                                        ("serial", ["-snes_type", "shell"])],
                         ids=["shared-cg-jacobi", "serial-shell"], indirect=["path"])
def test_petsc_options_the_solver_cannot_run_with_in_every_command(capsys, folder, path, opts):
    """branch, sweep, discover and phase on 2 ranks with such options: one line (rank 0's,
    naming the options), exit 2 on both ranks, nothing written, and the options gone from
    the database afterwards."""
    for name, args in commands(folder).items():
        codes, lines, err = _run(capsys, args + opts)
        assert_collective(codes == [2, 2] and lines == 1, msg=f"{name} {path}: {codes} {err}")
        assert_collective(comm.rank != 0 or "PETSc options " + " ".join(opts) in err[0],
                          msg=f"{name}: {err}")
        assert_collective(os.listdir(folder) == [], msg=f"{name}: {os.listdir(folder)}")
        left = PETSc.Options().getAll()
        assert_collective(not any(k.lstrip("-") in left for k in opts[::2]), msg=str(left))


def test_harmless_petsc_options_still_run_and_leave_nothing_pending(capsys, folder, path):
    """-snes_rtol 1e-10 on 2 ranks: solve, branch and phase run (exit 0 on both ranks, the files
    written) and leave no pending message: a later collective on the world's communicator
    pairs with the other rank's, and no message waits for either rank."""
    for args in (["solve", "--reduced-volume", "0.8", "--cells", "16", "--quiet",
                  "--json", f"{folder}/s.json"],
                 ["branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", "--cells",
                  "16", "--quiet", "--json", f"{folder}/b.json"],
                 ["phase", "--angular-momenta", "0,5", "--reduced-volumes", "0.65", "--cells",
                  "16", "--degree", "4", "--modes", "1", "--quiet", "--json",
                  f"{folder}/p.json"]):
        codes, lines, err = _run(capsys, args + ["-snes_rtol", "1e-10"])
        assert_collective(codes == [0, 0] and lines == 0, msg=f"{codes} {err}")
    assert_collective(sorted(os.listdir(folder)) == ["b.json", "p.json", "s.json"])
    assert_collective(not comm.Iprobe(source=MPI.ANY_SOURCE, tag=MPI.ANY_TAG))
    assert_collective(comm.allreduce(comm.rank) == 1)
    assert_collective("snes_rtol" not in PETSc.Options().getAll())

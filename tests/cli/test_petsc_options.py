"""PETSc options on the command line: loose or broken SNES options never make a wrong answer
converged, and options PETSc takes but the solve cannot run with are bad input (one line
naming them and PETSc's reason, exit 2, nothing written) in every computing command,
serially and on 2 ranks (on the path where rank 0 solves alone and on the shared mesh);
-membrane_serial_below must be an integer; harmless options still run and leave no message
pending; and a run whose SNES fails with such options exits cleanly.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT, assert_collective, one_error_line, run_cli as main, shared_folder
from conftest import run_cli_on_ranks as _run
from mpi4py import MPI
from petsc4py import PETSc


comm = MPI.COMM_WORLD

OPTION = "membrane_serial_below"


@pytest.mark.parametrize("opts", [["-snes_rtol", "0.5"], ["-snes_stol", "1"],
                                  ["-snes_type", "ksponly"], ["-snes_atol", "1e10"]])
def test_snes_options_cannot_make_a_result_converged(capsys, tmp_path, opts):
    """Loose or broken SNES options give either a result marked NOT CONVERGED by its own
    checks, or (where the solver's own step criterion still drives Newton to the end:
    -snes_rtol, with Keller's bordering) the default solve's answer: never a
    wrong answer marked converged."""
    ref = tmp_path / "ref.json"
    code, _, _ = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 32, "--json", ref)
    assert code == 0
    good = json.loads(ref.read_text())
    out = tmp_path / "s.json"
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 32,
                             "--json", out, *opts)
    d = json.loads(out.read_text()) if out.exists() else \
        json.loads(out.with_suffix(".not-converged.json").read_text())
    if code == 0:
        assert d["converged"] and stdout.startswith("converged")
        for key in ("reduced_volume", "p0", "p_ext", "length"):
            assert abs(d[key] - good[key]) < 1e-9 * max(1.0, abs(good[key])), key
    else:
        assert code == 1 and stdout.startswith("NOT CONVERGED")
        assert not d["converged"] and d["reason"].startswith("CHECK_FAILED")
        assert any("residual norm" in n for n in d["notes"])
    # the options that stop Newton early (or never start it) are caught
    if opts[0] != "-snes_rtol":
        assert code == 1


@pytest.mark.parametrize("opts, why", [
    (["-snes_type", "shell"], "SNESShellSetSolve"),
    (["-snes_type", "composite"], "error code"),
    (["-ksp_type", "cg", "-pc_type", "jacobi"], "getDiagonal"),
])
@pytest.mark.parametrize("command", [["solve", "--reduced-volume", 0.8],
                                     ["branch", "--from", 0.9, "--to", 0.85, "--step", 0.05]])
def test_petsc_options_the_solver_cannot_run_with_are_bad_input(capsys, tmp_path, opts, why,
                                                                command):
    """Options PETSc accepts but the solve cannot run with (a shell SNES, a Jacobi
    preconditioner of the bordered matrix, which has no diagonal) ended in "internal
    error: Error: error code 73" and PETSc's call stack, 6 lines on stderr, exit 1.
    Guarded here: cli.run reports PETSc's error in the solve as bad input, naming the options
    and PETSc's reason, on one line; nothing is written."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, *command, "--cells", 16, "--json", out, *opts)
    one_error_line(code, err, "PETSc options " + " ".join(opts), why)
    assert not out.exists() and os.listdir(tmp_path) == []


@pytest.mark.parametrize("value", ["abc", "1e3"])
def test_membrane_serial_below_must_be_an_integer(capsys, tmp_path, value):
    """-membrane_serial_below abc was ignored on one rank (exit 0) and, on several, ended
    in "internal error ... PETSc error 63" and MPI_ABORT, exit 1. Guarded here: cli/petsc.py's _check_petsc
    reads it before any work, as it does the SNES options."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 16, "--json",
                             out, "-membrane_serial_below", value)
    one_error_line(code, err, f"-membrane_serial_below {value}")
    assert stdout == "" and not out.exists()


def test_petsc_options_the_deflated_search_survives_do_not_crash_at_exit(tmp_path):
    """phase with -ksp_type cg -pc_type jacobi on one rank: the SNES fails with them and
    deflation's damped Newton solves instead, so the table is computed and written; the
    process then ends without a segmentation fault (exit 59, PETSc's SEGV banner on
    stderr) where the failed solvers' PETSc objects are destroyed at exit."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    out = tmp_path / "p.json"
    p = subprocess.run([sys.executable, "-m", "fenics_membrane", "phase", "--w-values", "0",
                        "--reduced-volumes", "0.8", "--cells", "16", "--degree", "4",
                        "--modes", "1", "--quiet", "--json", str(out), "-ksp_type", "cg",
                        "-pc_type", "jacobi"], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=120)
    assert "PETSC ERROR" not in p.stderr, p.stderr[-2000:]
    assert p.returncode in (0, 2), p.stderr[-2000:]
    if p.returncode == 0:
        assert json.loads(out.read_text())["kind"] == "phase"
    else:
        assert len(p.stderr.splitlines()) == 1 and not out.exists()


@pytest.mark.mpi
@pytest.mark.parametrize("opts, why", [
    (["-ksp_type", "cg", "-pc_type", "jacobi"], "getDiagonal"),
    (["-snes_type", "shell"], "SNESShellSetSolve"),
])
@pytest.mark.parametrize("serial_below", [["-membrane_serial_below", "100000"],
                                          ["-membrane_serial_below", "0"]], ids=["serial", "shared"])
def test_petsc_options_the_solver_cannot_run_with_are_bad_input_on_two_ranks(capsys, tmp_path, opts,
                                                                             why, serial_below):
    """On 2 ranks such options (PETSc takes them, the solve fails with them) ended in an
    internal error on each rank and MPI_ABORT. Guarded here: cli.run lets the ranks agree that each
    failed (cli/petsc.py's _failed_alike) and reports rank 0's PETSc error as bad input: one line, exit
    2 on both ranks, nothing written; on the serial path (rank 0 solves) and on the shared
    mesh (the option given here; conftest's -membrane_serial_below 0 is restored after)."""
    out = os.path.join(comm.bcast(str(tmp_path) if comm.rank == 0 else None, root=0), "r.json")
    codes, lines, err = _run(capsys, ["solve", "--reduced-volume", "0.8", "--cells", "16",
                                      "--json", out, *opts, *serial_below])
    assert_collective(codes == [2, 2] and lines == 1, msg=f"{codes} {err}")
    assert_collective(comm.rank != 0 or ("PETSc options " + " ".join(opts) in err[0]
                                         and why in err[0]), msg=str(err))
    assert_collective(not os.path.exists(out))
    from petsc4py import PETSc
    assert_collective(PETSc.Options().getInt("membrane_serial_below") == 0)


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


# each kind of failure on one path (for time): the Jacobi PC on the shared mesh is the one
# whose destroy fails on PETSc 3.22 (Debian 13); both kinds on both paths are
# test_petsc_options_the_solver_cannot_run_with_are_bad_input_on_two_ranks's (solve)
@pytest.mark.mpi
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


@pytest.mark.mpi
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

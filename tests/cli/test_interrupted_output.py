"""What an interrupt leaves behind: never a result that replaces a file, but what was
computed, beside the file and marked incomplete, with exit status 130 and one line.

- a signal after the last point of a branch (or solve), where no safe point sees it on
  several ranks, still keeps the result from replacing the file;
- branch --stability interrupted in its stability analysis: "completed": false, and each
  point whose stability was not computed says so;
- diagram and phase interrupted: the branches and rows done, marked "completed": false;
- Ctrl-C in the start-up (MPI_Init, the imports): exit 130, one line, no traceback;
- SIGUSR1 to mpirun, which passes it on at once and kills no rank: the ranks save.

The in-process runs signal their own process at a chosen call (rank 0 only on two ranks,
where the other rank learns of it at the next safe point, as under mpirun).
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
from conftest import (ROOT, assert_collective, communicate_or_kill, run_cli_on_ranks,
                      shared_folder)
from conftest import staged_leftovers as _leftovers

OLD = '{"an": "earlier result"}'

BRANCH = ["branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", "--cells", "8",
          "--quiet"]
SOLVE = ["solve", "--reduced-volume", "0.8", "--cells", "8", "--quiet"]
STABILITY = ["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--cells", "16",
             "--stability", "--modes", "1", "--quiet"]
DIAGRAM = ["diagram", "--from", "0.9", "--to", "0.85", "--step", "0.05", "--cells", "16",
           "--max-branches", "2", "--per-start", "1", "--quiet"]
PHASE = ["phase", "--w-values", "0,0.5,1", "--reduced-volumes", "0.8", "--cells", "16",
         "--modes", "1", "--quiet"]


def _signal_at(monkeypatch, module, name, call=1):
    """module.name, wrapped: at its call-th call rank 0 signals its own process (serially
    Ctrl-C, which raises there; on two ranks SIGUSR1, which marks the rank), then the
    original runs."""
    from mpi4py import MPI
    original, calls = getattr(module, name), [0]
    sig = signal.SIGINT if MPI.COMM_WORLD.size == 1 else signal.SIGUSR1

    def wrapped(*args, **kwargs):
        calls[0] += 1
        if calls[0] == call and MPI.COMM_WORLD.rank == 0:
            os.kill(os.getpid(), sig)
        return original(*args, **kwargs)
    monkeypatch.setattr(module, name, wrapped)


def _interrupted_run(capsys, folder, argv, outputs=("--json", "b.json")):
    """argv with its outputs in folder, each an earlier file: (exit codes of all ranks, the
    error lines of all ranks together, this rank's lines, {flag: (earlier file kept, what
    was written beside it or None)} on rank 0)."""
    paths = {flag: os.path.join(folder, name) for flag, name in zip(outputs[::2], outputs[1::2])}
    from mpi4py import MPI
    if MPI.COMM_WORLD.rank == 0:
        for p in paths.values():
            with open(p, "w") as f:
                f.write(OLD)
    MPI.COMM_WORLD.Barrier()
    codes, lines, err = run_cli_on_ranks(capsys, argv + [a for f, p in paths.items()
                                                          for a in (f, p)])
    files = {}
    if MPI.COMM_WORLD.rank == 0:
        for flag, p in paths.items():
            with open(p) as f:
                kept = f.read() == OLD
            stem, ext = os.path.splitext(p)
            other = f"{stem}.not-converged{ext}"
            with open(other) if os.path.exists(other) else open(os.devnull) as f:
                text = f.read()
            files[flag] = kept, (json.loads(text) if ext == ".json" and text else text or None)
    return codes, lines, err, files


def _one_line_130(codes, lines, err, *words):
    """Exit status 130 on every rank, one line in all, with the words, no traceback."""
    from mpi4py import MPI
    ok = set(codes) == {130} and lines == 1 and "Traceback" not in "".join(err)
    if MPI.COMM_WORLD.rank == 0:
        ok = ok and len(err) == 1 and all(w in err[0] for w in words)
    assert_collective(ok, msg=f"{codes} {lines} {err}")


def _check(capsys, argv, words, judge, outputs=("--json", "b.json")):
    """argv interrupted (the signal set up before): exit status 130 on every rank and one
    line with the words, and judge(files, folder) true of what rank 0 finds."""
    with shared_folder() as d:
        codes, lines, err, files = _interrupted_run(capsys, d, argv, outputs)
        _one_line_130(codes, lines, err, words)
        try:  # on rank 0 only: a failure must not leave the other rank waiting
            ok = not files or bool(judge(files, d))
        except (KeyError, TypeError, IndexError, AttributeError) as e:
            ok, files = False, (files, e)
        assert_collective(ok, msg=f"{files} {err}")


def _check_late(capsys, monkeypatch, argv):
    """The signal after the last point (no safe point follows: only the check before the
    save sees it on two ranks)."""
    from fenics_membrane.cli import branch, solve
    _signal_at(monkeypatch, branch if argv[0] == "branch" else solve, "_notes")

    def judge(files, d):
        kept, beside = files["--json"]
        return kept and _leftovers(d) == [] and (
            beside is None if argv[0] == "solve" else
            not beside["completed"] and len(beside["points"]) == 2
            and all(p["converged"] for p in beside["points"]))
    _check(capsys, argv, "interrupted", judge)


def _check_stability(capsys, monkeypatch):
    from fenics_membrane.studies import spectra
    _signal_at(monkeypatch, spectra, "stability", call=2)

    def judge(files, d):
        (kept, br), (kept_csv, csv) = files["--json"], files["--csv"]
        points = br["points"]
        left = [p for p in points if p["stability"] is None]
        return (kept and kept_csv and csv is not None and br["completed"] is False
                and len(points) == 3 and all(p["converged"] for p in points)
                and points[0]["stability"] is not None and left
                and all("stability: not computed (interrupted)" in p["notes"] for p in left))
    _check(capsys, STABILITY, "interrupted in the stability analysis", judge,
           ("--json", "b.json", "--csv", "b.csv"))


def _check_diagram(capsys, monkeypatch):
    from fenics_membrane.cli import diagram
    _signal_at(monkeypatch, diagram, "_stop_here")  # at the first branch found

    def judge(files, d):
        kept, dg = files["--json"]
        return (kept and dg["kind"] == "diagram" and dg["completed"] is False
                and "reached" in dg and len(dg["branches"]) == 1)
    _check(capsys, DIAGRAM, "interrupted: 1 branches", judge)


def _check_phase(capsys, monkeypatch):
    from mpi4py import MPI

    from fenics_membrane.cli import phase
    _signal_at(monkeypatch, phase, "_stop_here")  # after the first round of rows
    rows = MPI.COMM_WORLD.size  # the first round: a row on each rank

    def judge(files, d):
        (kept, ph), (kept_csv, csv) = files["--json"], files["--csv"]
        return (kept and kept_csv and ph["completed"] is False and len(ph["timing"]) == rows
                and [p["w"] for p in ph["points"]] == [0, 0.5, 1][:rows]
                and len(csv.splitlines()) == rows + 1)
    _check(capsys, PHASE, f"interrupted: {rows} of 3 rows", judge,
           ("--json", "p.json", "--csv", "p.csv"))


@pytest.mark.parametrize("argv", [BRANCH, SOLVE], ids=["branch", "solve"])
def test_a_signal_after_the_last_point_keeps_the_file(capsys, monkeypatch, argv):
    _check_late(capsys, monkeypatch, argv)


@pytest.mark.mpi
@pytest.mark.parametrize("argv", [BRANCH, SOLVE], ids=["branch", "solve"])
def test_a_signal_after_the_last_point_keeps_the_file_on_two_ranks(capsys, monkeypatch, argv):
    _check_late(capsys, monkeypatch, argv)


def test_an_interrupted_stability_analysis_is_marked(capsys, monkeypatch):
    _check_stability(capsys, monkeypatch)


@pytest.mark.mpi
def test_an_interrupted_stability_analysis_is_marked_on_two_ranks(capsys, monkeypatch):
    _check_stability(capsys, monkeypatch)


def test_an_interrupted_diagram_saves_its_branches(capsys, monkeypatch):
    _check_diagram(capsys, monkeypatch)


@pytest.mark.mpi
def test_an_interrupted_diagram_saves_its_branches_on_two_ranks(capsys, monkeypatch):
    _check_diagram(capsys, monkeypatch)


def test_an_interrupted_phase_diagram_saves_its_rows(capsys, monkeypatch):
    _check_phase(capsys, monkeypatch)


@pytest.mark.mpi
def test_an_interrupted_phase_diagram_saves_its_rows_on_two_ranks(capsys, monkeypatch):
    _check_phase(capsys, monkeypatch)


def _env():
    """This environment without this process's own MPI (mpi4py ran MPI_Init here)."""
    return {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}


def _mpi_loaded(pid):
    """Whether the process has begun MPI_Init (libmpi mapped): it runs the package's code."""
    try:
        with open(f"/proc/{pid}/maps") as f:
            return "libmpi" in f.read()
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc")
@pytest.mark.parametrize("after", [0.0, 0.02, 0.05, 0.1, 0.2])
def test_ctrl_c_in_the_start_up_is_one_line(after):
    """SIGINT at `after` seconds from the start of MPI_Init (the imports of mpi4py, dolfinx,
    ufl and ffcx follow): exit 130 and the one line, or, once the command is past its
    start-up, its own end (warm --quiet, with the forms in the cache: nothing on stderr);
    never a traceback."""
    p = subprocess.Popen([sys.executable, "-m", "fenics_membrane", "warm", "--degrees", "2",
                          "--no-stability", "--quiet"], cwd=ROOT, env=_env(),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not _mpi_loaded(p.pid) and p.poll() is None and time.monotonic() - t0 < 60:
        time.sleep(0.002)
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert "Traceback" not in err, err
    if p.returncode == 130:
        assert err.splitlines() == ["fenics-membrane: interrupted"], err
    else:  # finished first (killed by the signal in the interpreter's very end: no output)
        assert p.returncode in (0, -signal.SIGINT) and err == "", (p.returncode, err)


def test_sigusr1_to_mpirun_stops_the_ranks_and_they_save(tmp_path):
    """mpirun passes SIGUSR1 on to its ranks at once and kills none (Ctrl-C: SIGTERM 1 s
    later, then SIGKILL 1 s after that): the ranks stop at the next point together, save
    their converged points beside the earlier file, and mpirun exits with 130."""
    if not shutil.which("mpirun"):
        pytest.skip("no mpirun")
    path = tmp_path / "b.json"
    path.write_text(OLD)
    p = subprocess.Popen(["mpirun", "-n", "2", "--allow-run-as-root", "--oversubscribe",
                          sys.executable, "-m", "fenics_membrane", "branch", "--from", "0.95",
                          "--to", "0.5", "--step", "1e-5", "--cells", "16", "--max-points",
                          "100000", "--json", str(path), "--quiet", "-snes_monitor"],
                         cwd=ROOT, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    for line in p.stdout:
        if "SNES Function norm" in line:
            break
    time.sleep(1.0)
    p.send_signal(signal.SIGUSR1)
    _, err = communicate_or_kill(p, 120, "the run signalled with SIGUSR1")
    lines = [e for e in err.splitlines() if e.startswith("fenics-membrane")]
    assert p.returncode == 130 and len(lines) == 1 and "interrupted" in lines[0], err
    assert path.read_text() == OLD
    d = json.loads((tmp_path / "b.not-converged.json").read_text())
    assert d["completed"] is False and len(d["points"]) >= 2
    assert all(q["converged"] for q in d["points"]) and _leftovers(tmp_path) == []

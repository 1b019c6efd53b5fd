"""Issue 12: nothing silently wrong, nothing lost, bad input is one line and exit 2.

Most cases run the CLI in-process (fenics_membrane.cli.main, one import for all);
the interrupt tests send SIGINT to a real run in a subprocess.
"""

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import ROOT, saved_solve, run_cli as main
from mpi4py import MPI

from fenics_membrane import Branch, Result, Scene, api, cli, output, solve


def one_line(code, err, *words):
    assert code == 2, err
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert all(w in err[0] for w in words), err


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A converged solve (P2/16 at Vhat = 0.8), saved."""
    return saved_solve(tmp_path_factory)


# -- silently wrong answers ----------------------------------------------------------

@pytest.mark.parametrize("opts", [["-snes_rtol", "0.5"], ["-snes_stol", "1"],
                                  ["-snes_type", "ksponly"], ["-snes_atol", "1e10"]])
def test_snes_options_cannot_make_a_result_converged(capsys, tmp_path, opts):
    """Loose or broken SNES options give either a result marked NOT CONVERGED by its own
    checks, or (where the solver's own step criterion still drives Newton to the end:
    -snes_rtol since Keller's bordering landed) the default solve's answer: never a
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


@pytest.mark.parametrize("args, flag", [
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--w", "3"], "--w"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--p-ext", "3"], "--p-ext"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--angular-momentum", "3"],
     "--angular-momentum"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--start", "x.json"], "--start"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--reduced-volume", "0.8"],
     "--reduced-volume"),
    (["discover", "--reduced-volume", "0.8", "--start", "x.json"], "--start"),
    (["discover", "--reduced-volume", "0.8", "--guess", "prolate"], "--guess"),
    (["discover", "--reduced-volume", "0.8", "--check"], "--check"),
    (["branch", "--parameter", "w", "--reduced-volume", "0.8", "--from", "0", "--to", "1",
      "--step", "0.5", "--w", "3"], "--w"),
    (["solve", "--reduced-volume", "0.8", "--guess-amplitude", "0.2"], "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess", "prolate", "--start", "x.json"], "--start"),
    (["solve", "--reduced-volume", "0.8", "--guess", "prolate", "--guess-harmonics", "2:0.1"],
     "--guess-harmonics"),
])
def test_options_a_command_does_not_use_are_refused(capsys, args, flag):
    code, out, err = main(capsys, *args)
    one_line(code, err, flag)
    assert out == ""


def test_a_start_from_another_area_is_rescaled(capsys, tmp_path):
    """An oblate start at area 100 is the same shape at area 4 pi (the scaling remark)."""
    big = tmp_path / "big.json"
    assert main(capsys, "solve", "--reduced-volume", 0.7, "--area", 100, "--cells", 32,
                "--json", big)[0] == 0
    out = tmp_path / "small.json"
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.7, "--start", big, "--cells", 32,
                        "--json", out)
    assert code == 0 and any("rescaled" in line for line in err)
    d = json.loads(out.read_text())
    ref = solve(Scene(reduced_volume=0.7, cells=32), "oblate", comm=MPI.COMM_SELF)
    assert d["newton_iterations"] <= 3 and abs(d["p0"] - ref.p0) < 1e-8 * abs(ref.p0)


def test_discover_does_not_count_non_embedded_solutions(capsys, monkeypatch, good):
    res, _ = good
    odd = Result.from_dict(dict(res.as_dict(), self_intersecting=True,
                                notes=["the profile intersects itself"]))
    from fenics_membrane import deflation
    monkeypatch.setattr(deflation, "discover", lambda *a, **k: [res, odd])
    code, out, err = main(capsys, "discover", "--reduced-volume", 0.8, "--cells", 16)
    assert code == 0
    assert "1 distinct embedded solutions; 1 more" in out and "intersects itself" in out
    assert any("intersects itself" in line for line in err)  # its notes reach stderr


def test_exporting_a_point_that_did_not_converge_warns(capsys, tmp_path, good):
    res, _ = good
    bad = Result.from_dict(dict(res.as_dict(), converged=False, reason="DIVERGED_MAX_IT"))
    path = tmp_path / "b.json"
    api.save_json(Branch("reduced_volume", False, [res, bad]), str(path), MPI.COMM_SELF)
    code, _, err = main(capsys, "export", path, "--point", 1, "--n-theta", 8, "--quiet")
    assert code == 0 and len(err) == 1 and "warning" in err[0] and "DIVERGED_MAX_IT" in err[0]
    code, _, err = main(capsys, "export", path, "--n-theta", 8, "--quiet")
    assert code == 0 and err == []  # the default point is the last converged one


def test_c_kappa_is_scaled_out():
    """c_kappa = 1e-8 (w = 0) is c_kappa times the c_kappa = 1 solution."""
    one = solve(Scene(reduced_volume=0.75, cells=32), comm=MPI.COMM_SELF)
    tiny = solve(Scene(reduced_volume=0.75, cells=32, c_kappa=1e-8), comm=MPI.COMM_SELF)
    assert tiny.converged
    for k in ("p0", "p_ext", "bending_energy"):
        assert abs(getattr(tiny, k) - 1e-8 * getattr(one, k)) < 1e-10 * abs(1e-8 * getattr(one, k))
    assert abs(tiny.length - one.length) < 1e-12
    # a start from c_kappa = 1 has its multipliers scaled too (from them unscaled, SNES's
    # tolerance scaled with p0 / c_kappa = 5e8 accepted a residual of 6e-8: CHECK_FAILED)
    again = solve(Scene(reduced_volume=0.75, cells=32, c_kappa=1e-8), one, comm=MPI.COMM_SELF)
    assert again.converged and abs(again.p0 - tiny.p0) < 1e-10 * abs(tiny.p0)


def test_branch_options_of_plot_and_export_are_refused_for_a_solve(capsys, good):
    code, _, err = main(capsys, "export", good[1], "--point", 0)
    one_line(code, err, "--point")
    code, _, err = main(capsys, "plot", good[1], "--x", "w")
    one_line(code, err, "--x")


def test_vhat_1_in_branch_sweep_and_discover(capsys):
    code, out, _ = main(capsys, "discover", "--reduced-volume", 1, "--cells", 16)
    assert code == 0 and "SPHERE_AT_VHAT_1" in out and "1 distinct embedded" in out
    code, out, _ = main(capsys, "branch", "--from", 1, "--to", 0.9, "--step", 0.05,
                        "--cells", 32)
    assert code == 0 and out.count("converged (") == 3 and "SPHERE_AT_VHAT_1" in out
    from fenics_membrane.sweep import sweep
    grid = sweep(Scene(cells=32), [0.0], [1.0, 0.9], comm=MPI.COMM_SELF)
    assert all(p is not None and p.converged for p in grid["points"][0])
    assert grid["points"][0][0].reason == "SPHERE_AT_VHAT_1"


# -- data loss -------------------------------------------------------------------------

def _leftovers(folder):
    return [n for n in os.listdir(folder) if n.startswith(".fenics-membrane-")]


def test_a_failed_write_leaves_the_old_file(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"old": 1}')
    with pytest.raises(output.OutputError):
        output.write_json(str(path), {"x": object()}, MPI.COMM_SELF)  # not serialisable

    def interrupted(names):
        open(names[0], "w").write('{"half')
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        output.staged([str(path)], interrupted)
    assert json.loads(path.read_text()) == {"old": 1} and _leftovers(tmp_path) == []


def test_non_finite_numbers_are_null_and_refused_as_a_start(tmp_path, good):
    res, _ = good
    bad = Result.from_dict(dict(res.as_dict(), converged=False, p0=math.nan,
                                reduced_volume=complex(0.1, 0.2)))
    bad.profile = dict(bad.profile, r=[math.inf] + bad.profile["r"][1:])
    path = tmp_path / "nan.json"
    api.save_json(bad, str(path), MPI.COMM_SELF)
    d = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert d["p0"] is None and d["reduced_volume"] is None and d["profile"]["r"][0] is None
    back = Result.load(str(path))
    assert math.isnan(back.p0) and math.isnan(back.profile["r"][0])
    with pytest.raises(api.InputError, match="non-finite"):
        api.load_start(str(path))


def test_a_negative_area_iterate_is_not_converged():
    from fenics_membrane.solver import ShapeSolver
    sc = Scene(reduced_volume=0.8, cells=16)
    solver = ShapeSolver(sc, MPI.COMM_SELF)
    solver.set_guess({"t": None, "L": math.pi, "psi": lambda t: math.pi * t,
                      "kappa": lambda t: 2 + 0 * t, "r": lambda t: -np.sin(math.pi * t)})
    res = api.result_of(solver, True, "CONVERGED_FNORM_ABS", 1, 0.0)
    assert not res.converged and math.isnan(res.reduced_volume)
    assert json.dumps(output.finite_or_none(res.as_dict()), allow_nan=False)


def _profile(res, **change):
    return Result.from_dict(dict(res.as_dict(), profile=dict(res.profile, **change)))


@pytest.mark.parametrize("edit, words", [
    (lambda r: _profile(r, s=[], psi=[], kappa=[], r=[], z=[]), "at least 3"),
    (lambda r: _profile(r, **{k: r.profile[k][:2] for k in ("s", "psi", "kappa", "r", "z")}),
     "at least 3"),
    (lambda r: _profile(r, s=r.profile["s"][::-1]), "increase"),
    (lambda r: Result.from_dict(dict(r.as_dict(), length=-1.0)), "positive"),
    (lambda r: _profile(r, psi=[math.nan] * len(r.profile["psi"])), "non-finite"),
])
def test_bad_start_profiles_are_refused(capsys, tmp_path, good, edit, words):
    path = tmp_path / "start.json"
    api.save_json(edit(good[0]), str(path), MPI.COMM_SELF)
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.8, "--start", path)
    one_line(code, err, "--start", words)


def test_a_result_that_failed_does_not_replace_a_file(capsys, tmp_path, good):
    path = tmp_path / "r.json"
    path.write_bytes(good[1].read_bytes())
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.75, "--cells", 16, "--json",
                        path, "-snes_max_it", 1)
    assert code == 1 and path.read_bytes() == good[1].read_bytes()
    other = tmp_path / "r.not-converged.json"
    assert not json.loads(other.read_text())["converged"] and any(str(other) in e for e in err)


def test_where_a_failed_result_would_go_is_checked_before_the_computation(capsys, tmp_path,
                                                                          good):
    """r.json exists and r.not-converged.json is a folder: one line naming it, exit 2,
    before any solve (it used to solve, then fail to write the failed result)."""
    path = tmp_path / "r.json"
    path.write_bytes(good[1].read_bytes())
    (tmp_path / "r.not-converged.json").mkdir()
    t0 = time.process_time()
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.75, "--cells", 16, "--json",
                        path, "-snes_max_it", 1)
    one_line(code, err, "r.not-converged.json", "folder")
    assert time.process_time() - t0 < 1.0 and path.read_bytes() == good[1].read_bytes()


@pytest.mark.parametrize("args, words", [
    (["solve", "--reduced-volume", "0.8", "--json", "/nonexistent/x.json"], "no folder"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--csv", "/nonexistent/b.csv"],
     "no folder"),
    (["solve", "--reduced-volume", "0.8", "--json", "/tmp"], "folder"),
    (["solve", "--reduced-volume", "0.8", "--json", "/dev/null"], "not a regular file"),
])
def test_output_paths_are_checked_before_the_computation(capsys, args, words):
    t0 = time.process_time()
    code, out, err = main(capsys, *args)
    one_line(code, err, words)
    assert out == "" and time.process_time() - t0 < 2


def test_json_and_csv_on_one_file_and_export_n_theta(capsys, tmp_path, good):
    x = tmp_path / "x"
    code, _, err = main(capsys, "branch", "--from", 0.9, "--to", 0.8, "--step", 0.05,
                        "--json", x, "--csv", x)
    one_line(code, err, "same file")
    code, _, err = main(capsys, "export", good[1], "--n-theta", 0, "--out", tmp_path / "e")
    one_line(code, err, "--n-theta")
    assert os.listdir(tmp_path) == []


MPIRUN = ["mpirun", "-n", "2", "--allow-run-as-root", "--oversubscribe"]


def _open_mpi_major():
    out = subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout
    m = re.search(r"Open MPI\) (\d+)", out)
    return int(m.group(1)) if m else 0


def _interrupt(args, after=1.0, launcher=()):
    """Start a run with -snes_monitor, and send SIGINT `after` seconds after its first
    Newton iteration (so that the run is past its start-up, however loaded the machine)."""
    # without this process's own MPI environment (mpi4py ran MPI_Init here as a singleton)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    p = subprocess.Popen([*launcher, sys.executable, "-m", "fenics_membrane", *map(str, args),
                          "-snes_monitor"], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    for line in p.stdout:
        if "SNES Function norm" in line:
            break
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the interrupted run hangs")
    return p.returncode, [e for e in err.splitlines() if e.startswith("fenics-membrane")]


@pytest.mark.parametrize("method, launcher", [("natural", ()), ("arclength", ()),
                                              ("natural", MPIRUN)])
def test_ctrl_c_saves_the_converged_points(tmp_path, method, launcher):
    """SIGINT to a real branch run: exit 130, one line, the converged points on disk.
    Under mpirun (which passes Ctrl-C on to its ranks as SIGTERM, and kills them 1 s
    later) the ranks stop together at the next point and save; mpirun exits with 1. The
    run has -snes_monitor on: mpirun stops reading the ranks' terminal stdout once it
    passes the signal on, and a rank still writing to it would never reach its save
    (cli._drop_terminal_stdout). Open MPI 5 (Debian 13) stops forwarding stderr too, so
    there the save is asserted and the one line is not."""
    if launcher and not shutil.which("mpirun"):
        pytest.skip("no mpirun")
    quiet_mpirun = bool(launcher) and _open_mpi_major() >= 5
    path = tmp_path / "b.json"
    path.write_text("{}")  # an earlier file: an interrupted branch goes beside it
    code, err = _interrupt(["branch", "--from", 0.95, "--to", 0.5, "--step", 1e-5,
                            "--cells", 32, "--method", method, "--max-points", "100000",
                            "--json", str(path), "--quiet"], launcher=launcher)
    assert code == (1 if launcher else 130), err
    if not (quiet_mpirun and err == []):
        assert len(err) == 1 and err[0].startswith("fenics-membrane: interrupted:"), err
    assert path.read_text() == "{}"
    d = json.loads((tmp_path / "b.not-converged.json").read_text())
    assert not d["completed"] and len(d["points"]) >= 2 and all(p["converged"] for p in d["points"])
    assert _leftovers(tmp_path) == []


# -- bad input: exit 2, one line, naming the flag ---------------------------------------

@pytest.mark.parametrize("args, words", [
    (["solve", "--reduced-volume", "0.8", "-snes_type", "nonsense"], "-snes_type nonsense"),
    (["solve", "--reduced-volume", "0.8", "-snes_rtol", "abc"], "-snes_rtol abc"),
    (["solve", "--reduced-volume", "0.8", "-snes_max_it", "-5"], "-snes_max_it -5"),
    (["solve", "--reduced-volume", "0.8", "--w", "1e308"], "w"),
    (["solve", "--reduced-volume", "0.8", "--area", "1e308"], "area"),
    (["solve", "--reduced-volume", "0.8", "--cells", "1000000000"], "cells"),
    (["solve", "--reduced-volume", "0.8", "--degree", "100"], "degree"),
    (["solve", "--reduced-volume", "0.8", "--guess", "sphere-s2", "--guess-amplitude", "nan"],
     "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess", "sphere-s2", "--guess-amplitude", "1e300"],
     "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess-harmonics", "2:inf"], "--guess-harmonics"),
    (["solve", "--reduced-volume", "0.8", "--guess-harmonics", "2:1e300"], "--guess-harmonics"),
    (["solve", "--reduced-volume", "0.8", "--cells", "1", "--degree", "1"], "cells"),
    (["solve", "--reduced-volume", "0.8", "--w", "-inf"], "w must be a finite"),
    (["sweep", "--w-values", "-1,nan", "--reduced-volumes", "0.9"], "--w-values"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "1e-300"], "--step"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "1e-300", "--method", "arclength"],
     "--step"),
    (["branch", "--from", "0.59", "--to", "0.8", "--step", "10", "--method", "arclength"],
     "--step"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--max-points", "0"],
     "--max-points"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--max-points", "-1"],
     "--max-points"),
    (["branch", "--from", "0.9", "--to", "inf", "--step", "0.05"], "--to"),
    (["branch", "--from", "0.9", "--to", "1.5", "--step", "0.05"], "--to"),
    (["export", "x.json", "--n-theta", "100000000"], "--n-theta"),
    (["solve", "--reduced-volume", "1", "--p-ext", "-12"], "--p-ext"),
    (["branch", "--parameter", "w", "--reduced-volume", "1", "--from", "0", "--to", "1",
      "--step", "0.5"], "rotating sphere"),
])
def test_bad_input_is_exit_2_and_one_line(capsys, args, words):
    code, out, err = main(capsys, *args)
    one_line(code, err, words)
    assert out == ""


def test_notes_are_deduplicated(capsys, good):
    res = good[0]
    many = [Result.from_dict(dict(res.as_dict(), notes=[f"neck closing: r = {-1 - i / 100:.3g}"]))
            for i in range(60)]
    cli._notes(many, MPI.COMM_SELF)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "(and 59 similar)" in err[0]


def test_help_names_every_command_exit_status_and_petsc(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    text = capsys.readouterr().out
    assert e.value.code == 0
    assert all(c in text for c in ("solve", "branch", "discover", "sweep", "plot", "export"))
    assert "exit status" in text and "130" in text and "PETSc" in text
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert capsys.readouterr().out.startswith("fenics-membrane ")
    with pytest.raises(SystemExit):
        cli.main(["branch", "--help"])
    text = capsys.readouterr().out
    assert all(w in text for w in ("--from X", "--to X", "--parameter", "arclength"))
    with pytest.raises(SystemExit):
        cli.main(["sweep", "--help"])
    text = capsys.readouterr().out
    assert "--p-ext" not in text and "--start" not in text and "--angular-momentum" not in text


def test_the_cheap_error_estimate_and_its_warning(capsys):
    """solve on the CLI estimates the error on half the cells (Richardson, h^(2k)): P2/16
    at Vhat = 0.75 is 4.7e-4 off in p0, the estimate within 20% of that, and it warns;
    P1/3 (p0 = 7.27 for 5.55) warns too. The reference is P4/64."""
    ref = solve(Scene(reduced_volume=0.75, cells=64, degree=4), comm=MPI.COMM_SELF)
    for cells, degree in ((16, 2), (3, 1)):
        code, out, err = main(capsys, "solve", "--reduced-volume", 0.75, "--cells", cells,
                              "--degree", degree)
        p0 = float(out.split("p0=")[1].split()[0])
        est = float(out.split("err(p0)~")[1].split()[0])
        assert code == 0 and any("estimated error" in e for e in err), err
        assert 0.5 < est / abs(p0 - ref.p0) < 20
    res = solve(Scene(reduced_volume=0.75, cells=16), comm=MPI.COMM_SELF, estimate=True)
    assert abs(res.error_estimate["p0"] / abs(res.p0 - ref.p0) - 1) < 0.2


def test_writing_through_a_symbolic_link_keeps_the_link(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    output.write_json(str(link), {"a": 1}, MPI.COMM_SELF)
    assert link.is_symlink() and json.loads(real.read_text()) == {"a": 1}


def test_a_branch_that_fails_keeps_its_converged_points(capsys, tmp_path):
    """The oblate branch on 16 cells stops near Vhat = 0.12: exit 1, and the JSON and CSV
    hold every converged point before it, and the failed one, marked."""
    path, table = tmp_path / "b.json", tmp_path / "b.csv"
    code, _, err = main(capsys, "branch", "--from", 0.6, "--to", 0.05, "--step", 0.05,
                        "--cells", 16, "--json", path, "--csv", table)
    d = json.loads(path.read_text())
    assert code == 1 and not d["completed"] and any("continuation stopped" in e for e in err)
    assert all(p["converged"] for p in d["points"][:-1]) and not d["points"][-1]["converged"]
    assert len(d["points"]) >= 10 and table.read_text().count("\n") == len(d["points"]) + 1

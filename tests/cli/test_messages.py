"""What the commands print: discover's count of the embedded solutions (the others named), the
sphere's reason in discover, branch and sweep, each note once, the help, and the warning when
the error estimate (the cheap one, or --check's) exceeds 1e-6 relative.

The CLI runs in-process (fenics_membrane.cli.main).
"""

import pytest
from conftest import run_cli as main
from mpi4py import MPI

from fenics_membrane import Result, Scene, cli, solve
from fenics_membrane.cli.common import _notes


def test_discover_does_not_count_non_embedded_solutions(capsys, monkeypatch, good):
    res, _ = good
    odd = Result.from_dict(dict(res.as_dict(), self_intersecting=True,
                                notes=["the profile intersects itself"]))
    from fenics_membrane.studies import discover as discover_module
    monkeypatch.setattr(discover_module, "discover", lambda *a, **k: [res, odd])
    code, out, err = main(capsys, "discover", "--reduced-volume", 0.8, "--cells", 16)
    assert code == 0
    assert "1 distinct embedded solutions; 1 more" in out and "intersects itself" in out
    assert any("intersects itself" in line for line in err)  # its notes reach stderr


def test_vhat_1_in_branch_sweep_and_discover(capsys):
    code, out, _ = main(capsys, "discover", "--reduced-volume", 1, "--cells", 16)
    assert code == 0 and "SPHERE_AT_VHAT_1" in out and "1 distinct embedded" in out
    code, out, _ = main(capsys, "branch", "--from", 1, "--to", 0.9, "--step", 0.05,
                        "--cells", 32)
    assert code == 0 and out.count("converged (") == 3 and "SPHERE_AT_VHAT_1" in out
    from fenics_membrane.studies.sweep import sweep
    grid = sweep(Scene(cells=32), [0.0], [1.0, 0.9], comm=MPI.COMM_SELF)
    assert all(p is not None and p.converged for p in grid["points"][0])
    assert grid["points"][0][0].reason == "SPHERE_AT_VHAT_1"


def test_notes_are_deduplicated(capsys, good):
    res = good[0]
    many = [Result.from_dict(dict(res.as_dict(), notes=[f"neck closing: r = {-1 - i / 100:.3g}"]))
            for i in range(60)]
    _notes(many, MPI.COMM_SELF)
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


@pytest.mark.parametrize("cells, degree", [(16, 2), (64, 4)])
def test_check_warns_as_the_cheap_estimate_does(capsys, cells, degree):
    """solve warns on stderr when its error estimate exceeds 1e-6 relative, the careful one
    of --check as the cheap one (a spurious tethered shape, Vhat = 0.5 prolate on P2/32, has
    a --check estimate of 98%): solve notes a --check estimate above ESTIMATE_TOL. The
    note is there exactly when the printed err(p0)/p0 exceeds 1e-6."""
    code, out, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", cells,
                          "--degree", degree, "--check")
    p0 = float(out.split("p0=")[1].split()[0])
    est = float(out.split("err(p0)~")[1].split()[0])
    assert code == 0 and out.startswith("converged")
    warned = [e for e in err if "estimated error" in e and f"from {2 * cells} cells" in e]
    assert len(warned) == (est / abs(p0) > 1e-6), (est / p0, err)


@pytest.mark.parametrize("args", [
    ["solve", "--reduced-volume", 0.9, "--cells", 4, "--degree", 4],  # the estimate's notes
    ["discover", "--reduced-volume", 0.85, "--w", 4, "--cells", 16, "--passes", "none",
     "--max-solutions", 3],  # where each solution was found
    ["branch", "--from", 0.9, "--to", 0.86, "--step", 0.04, "--cells", 4, "--degree", 4],
])
def test_quiet_prints_nothing_on_success_notes_included(capsys, args):
    code, out, err = main(capsys, *args, "--quiet")
    assert code == 0 and out == "" and err == []

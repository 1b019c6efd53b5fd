"""Output that is never half-written, and output errors that every rank sees
(fenics_membrane/io/output.py): a failed write leaves the old file, a write through a link
keeps the link, a VTX folder is replaced; on 2 ranks an output error on rank 0 ends every
rank (nothing waits in a barrier), from the writers and from each of the six commands.
The CLI runs in-process on both ranks (fenics_membrane.cli.main), as under mpirun.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import json
import os

import pytest
from conftest import assert_collective, shared_folder
from conftest import run_cli_on_ranks as _run
from conftest import staged_leftovers as _leftovers
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.io import output, results


comm = MPI.COMM_WORLD

MISSING = "/nonexistent-fenics-membrane"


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


def test_writing_through_a_symbolic_link_keeps_the_link(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    output.write_json(str(link), {"a": 1}, MPI.COMM_SELF)
    assert link.is_symlink() and json.loads(real.read_text()) == {"a": 1}


def test_export_twice_replaces_the_vtx_folders(tmp_path):
    """A VTX output (name.bp, Debian 13) is a folder: exporting again replaces it (it was
    not refused as 'it is a folder', exit 2, on the second export)."""
    from fenics_membrane.io import output
    bp = tmp_path / "x_surface.bp"
    bp.mkdir()
    assert output.why_not_writable(str(bp)) is None
    assert "folder" in output.why_not_writable(str(tmp_path))


@pytest.fixture(scope="module")
def folder():
    with shared_folder(comm) as d:
        res = solve(Scene(reduced_volume=0.8, cells=16), comm=comm)
        results.save_json(res, os.path.join(d, "good.json"), comm)
        yield d


def commands(good):
    small = ["--cells", "16", "--quiet"]
    return {
        "solve": ["solve", "--reduced-volume", "0.8", *small, "--json", f"{MISSING}/s.json"],
        "branch": ["branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", *small,
                   "--json", f"{MISSING}/b.json"],
        "sweep": ["sweep", "--w-values", "0,1", "--reduced-volumes", "0.9", *small,
                  "--csv", f"{MISSING}/g.csv"],
        "discover": ["discover", "--reduced-volume", "0.8", "--max-solutions", "1", *small,
                     "--json", f"{MISSING}/d.json"],
        "plot": ["plot", good, "--out", f"{MISSING}/p", "--quiet"],
        "export": ["export", good, "--out", f"{MISSING}/e", "--n-theta", "8", "--quiet"],
    }


@pytest.mark.mpi
@pytest.mark.parametrize("when", ["before", "while writing"])
def test_an_output_error_ends_every_rank(capsys, monkeypatch, folder, when):
    """Each of the six commands into a missing folder: exit 2 on both ranks, one line.
    'before': the path check ahead of the computation; 'while writing': that check
    skipped, so the error comes from rank 0's writer and is broadcast."""
    if when == "while writing":
        monkeypatch.setattr(output, "check_writable", lambda *a, **k: None)
    for name, args in commands(os.path.join(folder, "good.json")).items():
        codes, lines, err = _run(capsys, args)
        assert_collective(codes == [2, 2] and lines == 1, msg=f"{name}: {codes} {err}")
        assert_collective(comm.rank != 0 or "cannot write" in err[0], msg=f"{name}: {err}")


@pytest.mark.mpi
def test_the_writers_raise_on_every_rank(folder):
    """save_json, save_csv and the ParaView writers: rank 0's OSError on every rank."""
    res = results.load(os.path.join(folder, "good.json"))
    from fenics_membrane.io import paraview
    for write in (lambda: results.save_json(res, f"{MISSING}/x.json", comm),
                  lambda: results.save_csv([res], f"{MISSING}/x.csv", comm),
                  lambda: paraview.write_surface(res, f"{MISSING}/s", 8, comm),
                  lambda: paraview.write_profile(res, f"{MISSING}/p", comm)):
        try:
            write()
            raised = False
        except output.OutputError:
            raised = True
        assert_collective(raised)

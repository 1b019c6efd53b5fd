import contextlib
import json
import math
import os
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
# The demos, run as subprocesses, import the package from this checkout too.
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))

from fenics_membrane import paper_tables  # noqa: E402
from fenics_membrane.references.tables import printed_as, printed_tolerance  # noqa: E402,F401


def run_cli(capsys, *args):
    """Run the CLI in-process: (exit status, stdout, stderr lines)."""
    from fenics_membrane import cli
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err.splitlines()


def saved_solve(tmp_path_factory):
    """A converged solve (P2/16 at Vhat = 0.8) and the JSON file it is saved in."""
    from mpi4py import MPI

    from fenics_membrane import Scene, solve
    from fenics_membrane.io import results
    path = tmp_path_factory.mktemp("good") / "good.json"
    res = solve(Scene(reduced_volume=0.8, cells=16), comm=MPI.COMM_SELF)
    assert res.converged
    results.save_json(res, str(path), MPI.COMM_SELF)
    return res, path


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A converged solve (P2/16 at Vhat = 0.8), saved: (the Result, its JSON file)."""
    return saved_solve(tmp_path_factory)


@pytest.fixture(scope="module")
def good_json(tmp_path_factory):
    """A converged solve (P2/16 at Vhat = 0.8), saved, as a dict."""
    return json.loads(saved_solve(tmp_path_factory)[1].read_text())


def one_line(code, err, *words):
    """The CLI refused its input: exit 2, one line on stderr (no traceback) with the words."""
    assert code == 2, err
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert all(w in err[0] for w in words), err


def one_error_line(code, err, *words):
    """The CLI refused its input: exit 2, one line on stderr, the CLI's error line, with the
    words."""
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("fenics-membrane: error: "), err
    assert all(w in err[0] for w in words), err


def staged_leftovers(folder):
    """The temporary files of fenics_membrane/io/output.py's staged writes left in folder."""
    return [n for n in os.listdir(folder) if n.startswith(".fenics-membrane-")]


# The paper's tables, corrected (fenics_membrane/references/data/paper_tables.json).
TABLES = paper_tables()

# The two-neck-pair chain that only discover's limit pass reaches at w = 4, Vhat = 0.48 (the
# the docs' p0 = 31.704, necks of 0.002 R; on discover's mesh its image is p0 = 31.961): a
# box of the scan (tests/geometry/test_limit.py, tests/studies/test_discover_completeness.py).
NECK_PAIR_BOX = {"kappa0": (-2.6, -1.4, 7), "p0": (31.0, 32.4, 7), "p_ext": (-148.0, -143.0, 7)}


def matches_printed(ours, printed):
    """ours, printed to the table's digits, is the table's entry: rounded, or truncated
    (fenics_membrane.references.tables.printed_as)."""
    return printed_as(ours, printed) is not None


def exact_vhat(printed):
    """The table's Vhat are equispaced values rounded to 3 digits (0.498 is 0.49833...)."""
    exact = np.linspace(printed[0], printed[-1], len(printed))
    assert np.allclose(np.round(exact, 3), printed, atol=1e-9), "Vhat are not equispaced"
    return exact


if int(os.environ.get("OMPI_COMM_WORLD_SIZE", "1")) > 1:
    # The MPI suite tests the distributed solve: below fenics_membrane.core.solver's crossover
    # (SERIAL_BELOW unknowns) a solver on several ranks would solve on rank 0 alone and
    # share the answer. tests/core/test_ranks.py tests that path.
    from petsc4py import PETSc
    PETSc.Options()["membrane_serial_below"] = 0


def run_cli_on_ranks(capsys, args, comm=None):
    """cli.main(args) in-process on every rank (as under mpirun): (the exit codes of all
    ranks, the error lines of all ranks together, notes aside; this rank's error lines)."""
    from mpi4py import MPI

    from fenics_membrane import cli
    comm = comm or MPI.COMM_WORLD
    code = cli.main(args)
    err = [e for e in capsys.readouterr().err.splitlines() if ": note: " not in e]
    return comm.allgather(code), comm.allreduce(len(err)), err


@contextlib.contextmanager
def shared_folder(comm=None):
    """A temporary folder made by rank 0, its name on every rank; removed after a barrier."""
    import shutil
    import tempfile

    from mpi4py import MPI
    comm = comm or MPI.COMM_WORLD
    d = comm.bcast(tempfile.mkdtemp() if comm.rank == 0 else None, root=0)
    try:
        yield d
    finally:
        comm.Barrier()
        if comm.rank == 0:
            shutil.rmtree(d)


def assert_collective(ok, comm=None, msg=""):
    """Assert on every rank at once, so a failure on one rank cannot hang the other."""
    from mpi4py import MPI
    comm = comm or MPI.COMM_WORLD
    assert comm.allreduce(bool(ok), op=MPI.LAND), msg


@pytest.fixture(scope="session")
def tables():
    return TABLES


@pytest.fixture(scope="session")
def four_pi():
    return 4 * math.pi


def assert_parameter_derivatives(solver, X, names, rtol=1e-7):
    """solver.derivative(name) = (F(p + h) - F(p - h)) / 2h at the fixed state X, for each
    name (central differences: the error is h^2 of a smooth residual)."""
    F1, F2 = X.duplicate(), X.duplicate()
    for name in names:
        v = solver.parameter(name)
        h = 1e-5 * max(1.0, abs(v))
        D = solver.derivative(name).copy()
        solver.set_parameter(name, v + h)
        solver.residual(X, F1)
        solver.set_parameter(name, v - h)
        solver.residual(X, F2)
        solver.set_parameter(name, v)
        F1.axpy(-1.0, F2)
        F1.scale(1 / (2 * h))
        F1.axpy(-1.0, D)
        assert D.norm() > 0, name
        assert F1.norm() <= rtol * D.norm(), (name, F1.norm(), D.norm())


def communicate_or_kill(p, timeout, what):
    """(stdout, stderr) of the subprocess p (started with start_new_session=True, e.g.
    mpirun); if it has not ended after timeout seconds its whole process group (mpirun and
    its ranks) is killed and the test fails: `what` hangs."""
    import signal
    import subprocess
    try:
        return p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        pytest.fail(f"{what} hangs")

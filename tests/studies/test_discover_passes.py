"""discover's passes (discover.discover, scene.discover_passes, the CLI's discover/diagram
--passes): the names taken and refused, what each pass adds to the search from the starts and
in which order, and on 2 ranks (discover._spread) the serial search's solutions, the starts'
first.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import json

import pytest
from conftest import assert_collective, run_cli
from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.studies import discover
from fenics_membrane.algorithms import deflation
from fenics_membrane.core.scene import DISCOVER_PASSES, InputError, discover_passes


comm = MPI.COMM_WORLD

SOURCES = ("the eigenmode start", "the rest start", "the rotation start", "the limit start",
           "the fold start")


def p0s(found):
    return [r.p0 for r in found]


def sources(found):
    """The passes that found something, by their notes."""
    return {s for r in found for s in SOURCES if s in " ".join(r.notes)}


@pytest.mark.parametrize("given, taken", [
    (None, DISCOVER_PASSES),
    ((), ()),
    ([], ()),
    ("fold", ("fold",)),
    (["fold", "eigenmodes"], ("fold", "eigenmodes")),
    (("fold", "fold"), ("fold", "fold")),
    ("none", ()),  # the CLI's spellings: "none", comma-separated, spaces around names
    (" fold , eigenmodes", ("fold", "eigenmodes")),
])
def test_discover_passes_takes_any_sequence_of_names(given, taken):
    assert discover_passes(given) == taken
    assert discover_passes(p for p in DISCOVER_PASSES[::-1]) == DISCOVER_PASSES[::-1]


@pytest.mark.parametrize("given, name", [
    ("", "''"),
    ("fold,", "''"),
    ("Fold", "'Fold'"),
    ((" fold",), "' fold'"),  # names in a sequence are taken as they are
    (("none", "fold"), "'none'"),
    ("none,fold", "'none'"),
    (["fold", "rests"], "'rests'"),
])
def test_discover_passes_refuses_other_names_in_one_line(given, name):
    with pytest.raises(ValueError) as e:
        discover_passes(given)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(f"unknown discover pass {name}")
    assert all(p in msg for p in DISCOVER_PASSES)


def test_discover_refuses_a_bad_pass_before_any_solve():
    """The name is checked up front: a start that would fail loudly is never reached."""
    def bad():
        raise AssertionError("discover solved before checking passes")
        yield
    sc = Scene(reduced_volume=0.6, cells=16, degree=4)
    with pytest.raises(ValueError, match="unknown discover pass 'rests'"):
        discover.discover(sc, bad(), comm=MPI.COMM_SELF, passes="fold,rests")


@pytest.fixture(scope="module")
def at_rest():
    """Vhat = 0.6, w = 0, P4/16, named starts: the fold pass adds two sand watches, the
    limit pass (before it) those and five more."""
    sc = Scene(reduced_volume=0.6, cells=16, degree=4)
    starts = discover.default_guesses(sc)
    run = {p: discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=p)
           for p in ((), None, ("eigenmodes", "fold"), ("eigenmodes", "limit", "fold"))}
    return sc, starts, run


def test_rest_and_rotation_do_nothing_at_rest(at_rest):
    """At w = 0 the rest and rotation passes do nothing: all passes == eigenmodes + limit
    + fold, to the last digit and in order; and the passes add to the starts (else no
    test)."""
    _, _, run = at_rest
    assert p0s(run[None]) == p0s(run[("eigenmodes", "limit", "fold")])
    alone = run[()]
    assert len(run[None]) > len(alone)
    assert p0s(run[None])[:len(alone)] == p0s(alone)
    # the limit pass finds the fold pass's two sand watches first, and five more
    assert sources(run[None]) == {"the limit start"} and not sources(alone)
    every = p0s(run[None])
    assert len(every) > len(run[("eigenmodes", "fold")])
    assert all(any(abs(a - b) < 1e-8 * max(1.0, abs(a)) for b in every)
               for a in p0s(run[("eigenmodes", "fold")]))


def test_fold_alone_names_only_the_fold_start(at_rest):
    sc, starts, run = at_rest
    fold = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes="fold")
    assert p0s(fold) == p0s(run[("eigenmodes", "fold")])
    assert sources(fold) == {"the fold start"}


def test_rest_and_rotation_do_nothing_at_a_given_angular_momentum():
    """J given (not w): the rest and rotation passes do nothing either."""
    sc = Scene(reduced_volume=0.6, w=2.0, angular_momentum=10.6, cells=16, degree=4)
    starts = discover.default_guesses(sc)
    every = discover.discover(sc, starts, comm=MPI.COMM_SELF)
    two = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=["eigenmodes", "fold"])
    assert every and p0s(every) == p0s(two)
    assert not sources(every) & {"the rest start", "the rotation start"}


@pytest.fixture(scope="module")
def spinning():
    """Vhat = 0.7, w = 2, P4/16, named starts: the eigenmode rounds find two sand watches."""
    sc = Scene(reduced_volume=0.7, w=2.0, cells=16, degree=4)
    return sc, discover.default_guesses(sc)


def test_the_order_of_the_passes_does_not_matter(spinning):
    """Passes run in DISCOVER_PASSES' order whatever order they are named in (and as a
    generator); at w > 0, so the rest and rotation passes would act if named."""
    sc, starts = spinning
    a = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=("fold", "eigenmodes"))
    b = discover.discover(sc, starts, comm=MPI.COMM_SELF,
                           passes=(p for p in ("eigenmodes", "fold", "eigenmodes")))
    assert p0s(a) == p0s(b)
    assert "the eigenmode start" in sources(a)
    assert not sources(a) & {"the rest start", "the rotation start"}


def test_eigenmodes_alone_names_only_the_eigenmode_start(spinning):
    sc, starts = spinning
    found = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=("eigenmodes",))
    alone = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=())
    assert sources(found) == {"the eigenmode start"} and len(found) > len(alone)
    assert p0s(found)[:len(alone)] == p0s(alone)


TINY = ["discover", "--reduced-volume", "0.6", "--cells", "8", "--degree", "2",
        "--max-solutions", "1"]


@pytest.mark.parametrize("spelled", ["fold,fold", " fold , eigenmodes", " none ",
                                     ",".join(DISCOVER_PASSES[::-1])])
def test_cli_passes_spellings_that_run(capsys, tmp_path, spelled):
    out = tmp_path / "f.json"
    code, stdout, err = run_cli(capsys, *TINY, "--passes", spelled, "--json", out)
    assert code == 0, err
    assert json.loads(out.read_text())["kind"] == "solutions"


@pytest.mark.parametrize("spelled, name", [
    ("", "''"), ("fold,", "''"), (",", "''"), ("none,fold", "'none'"), ("Fold", "'Fold'"),
    ("NONE", "'NONE'"), ("fold;eigenmodes", "'fold;eigenmodes'")])
def test_cli_passes_refused_in_one_line_with_nothing_computed(capsys, tmp_path, spelled, name):
    out = tmp_path / "f.json"
    code, stdout, err = run_cli(capsys, *TINY, "--passes", spelled, "--json", out)
    assert code == 2 and stdout == "" and not out.exists()
    assert len(err) == 1 and f"--passes: unknown discover pass {name}" in err[0]
    assert "Traceback" not in err[0]


def test_cli_discover_passes_none_json(capsys, tmp_path):
    """--passes none: a valid result file, every solution from a start."""
    out = tmp_path / "n.json"
    code, _, err = run_cli(capsys, "discover", "--reduced-volume", "0.6", "--cells", "16",
                           "--degree", "4", "--passes", "none", "--max-solutions", "3",
                           "--json", out)
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["kind"] == "solutions" and len(d["solutions"]) == 3 == d["embedded"]
    assert all("from the start '" in s["notes"][0] for s in d["solutions"])


def test_cli_discover_adapt_keeps_the_note_naming_each_solutions_source(capsys, tmp_path):
    """discover's Results each carry a note naming their start or pass; --adapt re-solves
    each (with --passes none too) and keeps that note (else which pass found what is
    lost)."""
    ad = tmp_path / "a.json"
    code, _, err = run_cli(capsys, "discover", "--reduced-volume", "0.6", "--cells", "16",
                           "--degree", "2", "--passes", "none", "--max-solutions", "2",
                           "--adapt", "1e-4", "--json", ad)
    assert code == 0, err
    sols = json.loads(ad.read_text())["solutions"]
    assert len(sols) == 2 and all(s["converged"] for s in sols)
    assert all("from the start '" in " ".join(s["notes"]) for s in sols)


def test_cli_diagram_generic_passes_none_on_a_tiny_grid(capsys, tmp_path):
    out = tmp_path / "d.json"
    code, stdout, err = run_cli(capsys, "diagram", "--generic", "--passes", "none", "--cells",
                                "8", "--degree", "2", "--from", "0.9", "--to", "0.88",
                                "--step", "0.02", "--json", out)
    assert code == 0, err
    d = json.loads(out.read_text())
    assert d["branches"] and all(len(b["points"]) == 2 for b in d["branches"])
    n = sum(b["embedded"] for b in d["branches"])
    assert stdout.splitlines()[-1].startswith(f"{n} branches of embedded shapes")


def test_diagram_api_passes_checks():
    """diagram: passes only with generic (even ()), and a bad name refused as discover's."""
    from fenics_membrane.studies import diagram
    sc = Scene(reduced_volume=0.9, cells=8, degree=2)
    with pytest.raises(InputError, match="only with generic"):
        diagram.diagram(sc, "reduced_volume", [0.9, 0.88], comm=MPI.COMM_SELF, passes=())
    with pytest.raises(ValueError, match="unknown discover pass 'folds'"):
        diagram.diagram(sc, "reduced_volume", [0.9, 0.88], comm=MPI.COMM_SELF, generic=True,
                        passes=["folds"])


@pytest.fixture(scope="module")
def scene():
    """Vhat = 0.6, w = 0, P4/16, named starts: 7 solutions from the starts, and the fold
    pass adds two sand watches (serially, after them)."""
    sc = Scene(reduced_volume=0.6, cells=16, degree=4)
    starts = discover.default_guesses(sc)
    alone = discover.discover(sc, starts, comm=MPI.COMM_SELF, passes=())
    return sc, starts, alone


def same(a, b):
    return len(a) == len(b) and all(deflation.same_solution(x, y) for x, y in zip(a, b))


@pytest.mark.mpi
def test_starts_only_on_two_ranks_is_the_serial_search(scene):
    sc, starts, alone = scene
    spread = discover.discover(sc, starts, comm=comm, passes=())
    assert_collective(len(alone) == 7 and same(spread, alone), comm,
                      f"{[r.p0 for r in spread]} against {[r.p0 for r in alone]}")
    assert_collective(all("from the start '" in r.notes[0] for r in spread), comm)
    # the same on every rank
    assert_collective(comm.allgather([r.p0 for r in spread])[0] == [r.p0 for r in spread], comm)


@pytest.mark.mpi
def test_on_two_ranks_the_passes_only_add_after_the_starts(scene):
    """As serially (tests/studies/test_discover.py): the first solutions are the starts'
    alone, in order, the passes' after them; so max_solutions cuts the passes' first."""
    sc, starts, alone = scene
    spread = discover.discover(sc, starts, comm=comm, passes=("fold",))
    ok = len(spread) > len(alone) and same(spread[:len(alone)], alone)
    assert_collective(ok, comm, f"{[r.p0 for r in spread]} against {[r.p0 for r in alone]}")


@pytest.mark.mpi
def test_on_two_ranks_max_solutions_keeps_the_starts_solutions_first(scene):
    """Serially, max_solutions = 7 here is the 7 from the starts (the fold pass never runs);
    on 2 ranks each rank finds fewer, runs the fold pass, and the merged list is cut."""
    sc, starts, alone = scene
    serial = discover.discover(sc, starts, comm=MPI.COMM_SELF, max_solutions=7)
    spread = discover.discover(sc, starts, comm=comm, max_solutions=7)
    assert_collective(same(serial, alone) and same(spread, serial), comm,
                      f"{[r.p0 for r in spread]} against {[r.p0 for r in serial]}")

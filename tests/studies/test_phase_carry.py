"""phase's carry pass between the rows (phase._carry_sweeps, phase._carried) and the phase
command's output, serially and on 2 ranks.

A row that misses a state is made on purpose: diagram.diagram is wrapped so that one row's
diagram loses every oblate point (the state at Vhat = 0.65 on every row here, P4/16). The
carry pass must bring the oblate back from the neighbouring rows, with the energy and the
stability of the row that found it itself (the unpatched run is the reference). On 2 ranks
the rows are spread over the ranks and the carried states pass between them; every assert
there is collective.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import csv
import json
import math
import os
import subprocess
import sys

import pytest
from conftest import ROOT, assert_collective, communicate_or_kill, run_cli
from mpi4py import MPI

from fenics_membrane import InputError, PhaseOptions, Scene
from fenics_membrane.studies import diagram
from fenics_membrane.studies import phase as P


comm = MPI.COMM_WORLD

VHATS = [0.65]

JS = [0.0, 5.0, 10.0]


def _row_value(sc, axis):
    if axis == "w":
        return sc.w
    return sc.angular_momentum if sc.angular_momentum is not None else 0.0


_RUNS = {}


def run_phase(monkeypatch, drop=(), axis="angular_momentum", values=JS, vhats=VHATS,
              lazy=True, sweeps=None, comm=MPI.COMM_SELF):
    """phase on P4/16 (modes 1) with the oblate points taken out of the rows whose value
    is in drop (the same run again: the first's answer)."""
    key = (tuple(drop), axis, tuple(values), tuple(vhats), lazy, sweeps, comm.size)
    if key not in _RUNS:
        _RUNS[key] = _run_phase(monkeypatch, drop, axis, values, vhats, lazy, sweeps, comm)
    return _RUNS[key]


def _run_phase(monkeypatch, drop, axis, values, vhats, lazy, sweeps, comm):
    original = diagram.diagram

    def patched(sc, *a, **k):
        d = original(sc, *a, **k)
        if _row_value(sc, axis) in drop:
            for b in d["branches"]:
                b["points"] = [p for p in b["points"] if p.klass != "oblate"]
        return d
    monkeypatch.setattr(diagram, "diagram", patched)
    key = "w_values" if axis == "w" else "angular_momenta"
    try:
        return P.phase(Scene(cells=16, degree=4), vhats, comm=comm, modes=1, lazy=lazy,
                       options=PhaseOptions(carry_sweeps=sweeps), **{key: values})
    finally:
        monkeypatch.setattr(diagram, "diagram", original)


@pytest.fixture(scope="module")
def reference():
    """The unpatched J diagram: {(J, Vhat): point}."""
    ph = P.phase(Scene(cells=16, degree=4), VHATS, angular_momenta=JS, comm=MPI.COMM_SELF,
                 modes=1)
    assert all(p["class"] == "oblate" and p["stable_fixed_J"] for p in ph["points"])
    return _table(ph)


def _table(ph, axis="angular_momentum"):
    return {(p[axis], p["reduced_volume"]): p for p in ph["points"]}


def _same_state(a, b, rtol=1e-8):
    return (a["class"], a["stable_fixed_w"], a["stable_fixed_J"]) == \
        (b["class"], b["stable_fixed_w"], b["stable_fixed_J"]) and \
        math.isclose(a["energy"], b["energy"], rel_tol=rtol)


@pytest.mark.parametrize("drop, values", [(0.0, JS), (5.0, JS), (5.0, JS[:2])],
                         ids=["into J=0", "into J=5", "out of J=0"])
def test_carry_into_and_out_of_the_J0_row(monkeypatch, reference, drop, values):
    """The row J = drop lost its oblate. Into the J = 0 row (solved at fixed w = 0) the
    oblate of J = 5 is continued in w from its w down to 0: it arrives at w = 0 exactly
    (not at the denormal w of a fixed-J solve at J = 0), with the reference's energy and
    both stabilities. Out of the J = 0 row (J = 0, 5 only: J = 0 is the one neighbour)
    into J = 5, it is continued in J from 0."""
    ph = run_phase(monkeypatch, drop=(drop,), values=values)
    got = _table(ph)
    assert len(got) == len(values)
    for key in got:
        assert _same_state(got[key], reference[key]), (key, got[key], reference[key])
    p = got[drop, 0.65]
    assert p["carried"] >= 1 and ph["carry_sweeps"] >= 1
    if drop == 0.0:
        assert p["w"] == 0.0 and p["angular_momentum"] == 0.0
    else:
        assert math.isclose(p["angular_momentum"], drop, rel_tol=1e-8)
    assert all(q["carried"] == 0 for k, q in got.items() if k[0] != drop)


def test_the_carry_never_raises_the_energy(monkeypatch, reference):
    """Invariant: at each grid point, the state with the carry pass has no more energy than
    without it (PhaseOptions(carry_sweeps=0)) where both are stable (the carry only adds
    solutions)."""
    without = _table(run_phase(monkeypatch, drop=(0.0,), sweeps=0))
    assert without[0.0, 0.65]["class"] != "oblate"  # the row did lose its state
    assert all(p["carried"] == 0 for p in without.values())
    lazy = _table(run_phase(monkeypatch, drop=(0.0,)))
    for key in lazy:
        a, b = lazy[key], without[key]
        if a["stable_fixed_J"] and b["stable_fixed_J"]:
            assert a["energy"] <= b["energy"] * (1 + 1e-12), key
    assert lazy[0.0, 0.65]["energy"] < without[0.0, 0.65]["energy"]


def test_full_stability_picks_what_the_lazy_pick_does_with_the_carry(monkeypatch):
    """Stability on every embedded solution (lazy=False) picks what the lazy pick does,
    carried solutions included, and the same solutions are carried."""
    lazy = _table(run_phase(monkeypatch, drop=(0.0,)))
    full = _table(run_phase(monkeypatch, drop=(0.0,), lazy=False))
    assert lazy.keys() == full.keys()
    for key in lazy:
        assert _same_state(lazy[key], full[key], rtol=1e-10), key
        assert lazy[key]["carried"] == full[key]["carried"]
        assert lazy[key]["solutions"] == full[key]["solutions"]


def test_a_value_given_twice_is_refused_before_any_row(monkeypatch):
    """J = 5 given twice: refused (each value once, as sweep and the CLI's lists take them),
    not two rows of one grid value that the carry would have to keep alike."""
    def no_row(*a, **k):
        raise AssertionError("a row was computed")
    monkeypatch.setattr(diagram, "diagram", no_row)
    with pytest.raises(InputError, match="angular_momenta gives 5.0 twice"):
        P.phase(Scene(cells=16, degree=4), VHATS, angular_momenta=[0.0, 5.0, 5.0],
                comm=MPI.COMM_SELF, modes=1)


def test_unsorted_values_give_the_table_of_the_sorted(monkeypatch, reference):
    """The J values in another order (the carry goes to the neighbouring values, not to
    the neighbouring entries of the list): the same state at every grid point."""
    got = _table(run_phase(monkeypatch, drop=(0.0, 5.0), values=[5.0, 10.0, 0.0]))
    for key, ref in reference.items():
        assert _same_state(got[key], ref, rtol=1e-7), (key, got[key])


def test_a_single_row_carries_nothing():
    ph = P.phase(Scene(cells=16, degree=4), [0.65], w_values=[0.5], comm=MPI.COMM_SELF,
                 modes=1)
    assert ph["carry_sweeps"] == 0 and ph["carry_cpu"] >= 0
    assert [p["carried"] for p in ph["points"]] == [0]


def test_the_phase_command_writes_the_carried_column(capsys, tmp_path):
    """The CLI's JSON and CSV: every point has an integer 'carried'; the CSV has the column
    and says what the JSON says, point by point."""
    js, cs = tmp_path / "p.json", tmp_path / "p.csv"
    code, _, err = run_cli(capsys, "phase", "--angular-momenta", "0,5",
                           "--reduced-volumes", "0.7,0.65", "--cells", 16, "--degree", 4,
                           "--modes", 1, "--json", js, "--csv", cs, "--quiet")
    assert code == 0, err
    d = json.loads(js.read_text())
    assert d["kind"] == "phase" and isinstance(d["carry_sweeps"], int)
    assert len(d["points"]) == 4
    rows = list(csv.DictReader(cs.open()))
    assert len(rows) == len(d["points"]) and "carried" in rows[0]
    for row, p in zip(rows, d["points"]):
        assert isinstance(p["carried"], int) and p["carried"] >= 0
        assert int(row["carried"]) == p["carried"]
        assert float(row["angular_momentum"]) == p["angular_momentum"]
        assert row["class"] == p["class"]


@pytest.mark.heavy
def test_the_phase_command_on_two_ranks_with_one_row(tmp_path):
    """phase on 2 ranks with one w value (rank 1 computes no row): the table on rank 0's
    file, exit 0, and no hang (rank 1 in the carry pass's allgather, rank 0 in the progress
    callback's allreduce, which returns True: 'interrupted', exit 130 on rank 0; so too
    with 3 rows on 2 ranks): phase.phase runs the same number of rounds of rows on every
    rank and calls progress after each on every rank."""
    import shutil
    if not shutil.which("mpirun"):
        pytest.skip("no mpirun")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    out = tmp_path / "p.json"
    p = subprocess.Popen(["mpirun", "-n", "2", "--allow-run-as-root", "--oversubscribe",
                          sys.executable, "-m", "fenics_membrane", "phase", "--w-values", "0",
                          "--reduced-volumes", "0.8", "--cells", "16", "--degree", "4",
                          "--modes", "1", "--quiet", "--json", str(out)], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    _, err = communicate_or_kill(p, 40, "phase on 2 ranks with one row")
    assert p.returncode == 0, err[-2000:]
    assert json.loads(out.read_text())["points"][0]["carried"] == 0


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


@pytest.mark.mpi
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


@pytest.mark.mpi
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

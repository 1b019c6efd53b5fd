"""The (w, Vhat) and (J, Vhat) phase diagrams of the rotating vesicle, with their cost.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 benchmarks/accuracy/phase.py \
        [--w-values 0,1,2,3,4,6,8] [--angular-momenta 0,5,10,20,30,45,60] \
        [--reduced-volumes 0.95,0.9,...,0.4] [--cells 96] [--degree 4] [--out results/benchmarks]

Runs fenics_membrane.studies.phase over both grids (the w or J values spread over the ranks, each
a deflated-continuation diagram over Vhat from the largest down, then the stability of the
candidates at each grid point, lazily), prints per diagram a table (rows w or J, columns
Vhat, entries: the class of the lowest-energy stable state, or "class/m=k" where none is
stable and the least-energy state is unstable in mode k), the wall time and the CPU time
summed over the ranks (with the diagram / stability split), and writes
phase_w.{json,csv,png,pdf} and phase_J.{...} under --out.
"""

import argparse
import os
import time

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.studies import phase
from fenics_membrane.io import plotting


def floats(text):
    return [float(x) for x in text.split(",")]


ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--w-values", type=floats, default=floats("0,1,2,3,4,6,8"))
ap.add_argument("--angular-momenta", type=floats, default=floats("0,5,10,20,30,45,60"))
ap.add_argument("--reduced-volumes", type=floats,
                default=floats("0.95,0.9,0.85,0.8,0.75,0.7,0.65,0.6,0.55,0.5,0.45,0.4"))
ap.add_argument("--cells", type=int, default=96)
ap.add_argument("--degree", type=int, default=4)
ap.add_argument("--modes", type=int, default=4)
ap.add_argument("--only", choices=("w", "J"), help="run one of the two diagrams")
ap.add_argument("--out", default="results/benchmarks")
ap.add_argument("--replot", action="store_true",
                help="no computation: the tables and figures again from --out's JSON files")
args = ap.parse_args()

comm = MPI.COMM_WORLD
scene = Scene(cells=args.cells, degree=args.degree, reduced_volume=max(args.reduced_volumes))
if comm.rank == 0:
    os.makedirs(args.out, exist_ok=True)


def table(ph):
    axis = ph["axis"]
    fixed = "stable_fixed_w" if axis == "w" else "stable_fixed_J"
    vs = ph["reduced_volumes"]
    head = f"{'w' if axis == 'w' else 'J':>5} | " + " ".join(f"{v:>13g}" for v in vs)
    lines = [head, "-" * len(head)]
    for val in ph["values"]:
        row = [p for p in ph["points"] if p[axis] == val]
        cells = []
        for p in sorted(row, key=lambda p: -p["reduced_volume"]):
            c = p["class"] or "-"
            if p["class"] and not p[fixed]:
                c += f"/m={p.get('unstable_mode')}"
            cells.append(f"{c:>13s}")
        lines.append(f"{val:>5g} | " + " ".join(cells))
    return "\n".join(lines)


if args.replot:
    import json
    for name in ("w", "J"):
        stem = os.path.join(args.out, f"phase_{name}")
        if comm.rank == 0 and os.path.exists(stem + ".json"):
            with open(stem + ".json") as f:
                ph = json.load(f)
            print(f"\n({name}, Vhat) on P{ph['degree']}/{ph['cells']}, {ph['ranks']} ranks: "
                  f"wall {ph['wall_seconds']:.0f} s, CPU {ph['cpu_seconds']:.0f} s")
            print(table(ph))
            plotting.save(phase.plot(ph).figure, stem)
    raise SystemExit(0)

for name, kw in (("w", {"w_values": args.w_values}),
                 ("J", {"angular_momenta": args.angular_momenta})):
    if args.only and args.only != name:
        continue
    comm.Barrier()
    w0, c0 = time.perf_counter(), time.process_time()
    ph = phase.phase(scene, args.reduced_volumes, comm=comm, modes=args.modes, **kw)
    cpu = comm.allreduce(time.process_time() - c0)
    comm.Barrier()
    wall = time.perf_counter() - w0
    stem = os.path.join(args.out, f"phase_{name}")
    phase.save_json(dict(ph, wall_seconds=wall, cpu_seconds=cpu, ranks=comm.size,
                         cells=args.cells, degree=args.degree), stem + ".json", comm)
    phase.save_csv(ph, stem + ".csv", comm)
    if comm.rank == 0:
        plotting.save(phase.plot(ph).figure, stem)
        n = len(ph["points"])
        dc = sum(t["diagram_cpu"] for t in ph["timing"])
        sc = sum(t["stability_cpu"] for t in ph["timing"])
        checked = sum(p.get("checked") or 0 for p in ph["points"])
        sols = sum(p["solutions"] for p in ph["points"])
        print(f"\n({'w' if name == 'w' else 'J'}, Vhat) on P{args.degree}/{args.cells}, "
              f"{comm.size} ranks, search {ph['search']}:")
        print(table(ph))
        print(f"wall {wall:.0f} s, CPU {cpu:.0f} s over {comm.size} ranks "
              f"(diagrams {dc:.0f} s, stability {sc:.0f} s: {checked} of {sols} embedded "
              f"solutions checked), {n} points: {wall / n:.1f} s wall, {cpu / n:.1f} s CPU "
              f"per point")
        carried = [p for p in ph["points"] if p.get("carried")]
        print(f"carry pass between the rows: {ph['carry_sweeps']} sweep(s), "
              f"{sum(p['carried'] for p in carried)} solution(s) carried in at {len(carried)} "
              f"point(s), {ph['carry_cpu']:.0f} s CPU")
        for t in ph["timing"]:
            k = "w" if name == "w" else "angular_momentum"
            print(f"  {name} = {t[k]:g} (rank {t['rank']}): {t['branches']} branches, "
                  f"diagram {t['diagram_cpu']:.0f} s, stability {t['stability_cpu']:.0f} s CPU")
        print(f"wrote {stem}.json/.csv/.png/.pdf", flush=True)

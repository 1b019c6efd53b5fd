"""How many of the paper's w = 4 branches the diagram finds without a start file.

    PYTHONPATH=. /usr/bin/python3 benchmarks/accuracy/diagram_w4.py [--cells 96] [--step 0.05]
        [--save d.json | --load d.json] [--bare]

Runs `diagram` at w = 4 from Vhat 0.95 down to 0.35 (deflated continuation from the named
guesses, fenics_membrane/studies/diagram.py). Fig. 3 (no table): the grid values at which the
diagram holds the oblate branch that continuation from an oblate spheroid follows. Figs.
5-9: every row of the paper's tables on each branch of the diagram that comes near it
(diagram.on_branch: continued from the branch's nearest point to the row's Vhat and back),
counted when p0 and p_ext are both the printed ones (rounded or truncated, as
tests/conftest.py reads the paper), at the printed Vhat or, for the paper's volume error
(docs/diagrams.md), up to 2e-3 higher along the branch. Prints the CPU time of each part. --save
writes the diagram's JSON and --load matches a saved one instead of computing it; --bare:
the matching as it was (a bare Newton from the nearest point, p0 rounded to 3 digits).
"""

import argparse
import time

from mpi4py import MPI

from fenics_membrane import Scene, paper_tables
from fenics_membrane.studies import drivers, diagram
from fenics_membrane.algorithms import deflation
from fenics_membrane.references.tables import printed_as

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--cells", type=int, default=96)
ap.add_argument("--degree", type=int, default=4)
ap.add_argument("--step", type=float, default=0.05)
ap.add_argument("--search-every", type=int, default=2)
ap.add_argument("--save", metavar="JSON", help="write the diagram to JSON")
ap.add_argument("--load", metavar="JSON", help="match a diagram saved by --save")
ap.add_argument("--bare", action="store_true", help="the old matching (see above)")
args = ap.parse_args()

C = MPI.COMM_SELF
scene = Scene(w=4.0, cells=args.cells, degree=args.degree)
t0 = time.process_time()
if args.load:
    d = diagram.load_json(args.load)
else:
    d = diagram.diagram(scene, "reduced_volume", drivers.grid(0.95, 0.35, args.step), comm=C,
                        search_every=args.search_every)
    if args.save:
        diagram.save_json(d, args.save, C)
t1 = time.process_time()
print(f"diagram: {len(d['branches'])} branches, {len(d['folds'])} folds, "
      f"{sum(len(b['points']) for b in d['branches'])} points, {t1 - t0:.0f} s CPU"
      + (f" (read from {args.load})" if args.load else ""))
for i, b in enumerate(d["branches"]):
    pts = b["points"]
    print(f"  {i:2d} {b['class']:12s} Vhat {pts[0].reduced_volume:.3f}..{pts[-1].reduced_volume:.3f}"
          f"  p0 {pts[0].p0:10.4f}..{pts[-1].p0:10.4f}  {b['ended'] or ''}")

NAMES = ("fig5_dumbbell_I", "fig6_dumbbell_II", "fig7_sand_watch", "fig8_oblique_I",
         "fig9_oblique_II")
# The paper's volume error (docs/paper.md): its Vhat is
# the true one less 1e-4 .. 1.5e-3, so a row missed at the printed Vhat is looked for up to
# 2e-3 higher along the same branch, as tests/test_discover.py does.
OFFSETS = [round(k * 1e-4, 6) for k in range(1, 21)]


def rule(r, p0, pe):
    """0: both printed values rounded, 1: one or both truncated, None: not the row."""
    a, b = printed_as(r.p0, p0), printed_as(r.p_ext, pe)
    return None if a is None or b is None else int("truncated" in (a, b))


def bare(t):
    """The matching as it was: Newton from each branch's nearest point, p0 by .3g."""
    hits = []
    for v, p0 in zip(t["Vhat"], t["p0"]):
        got = None
        for b in d["branches"]:
            near = min(b["points"], key=lambda p: abs(p.reduced_volume - v))
            if abs(near.reduced_volume - v) > 1.5 * args.step or v >= 1:
                continue
            res = drivers.solve(scene.with_(reduced_volume=v), guess=near, comm=C)
            if res.converged and f"{res.p0:.3g}" == f"{p0:.3g}":
                got = res.p0
                break
        hits.append((v, p0, got))
    n = sum(g is not None for _, _, g in hits)
    return n, ", ".join(f"{v:g}: {p0:g}" + (f" = {g:.5g}" if g is not None else " (missing)")
                        for v, p0, g in hits)


def along(t, solver):
    """Each row on the branch itself (diagram.on_branch: continued from the branch's nearest
    point and back), p0 and p_ext both to the printed digits, at the printed Vhat or, failing
    that, at the least offset up to 2e-3 higher (OFFSETS) along the branch; rounded before
    truncated at the same offset. Returns (rows met at the printed Vhat, rows met, text)."""
    rows, n0, n = [], 0, 0
    for v, p0, pe in zip(t["Vhat"], t["p0"], t["p_ext"]):
        cands = []
        for i, b in enumerate(d["branches"]):
            if v >= 1 or min(abs(p.reduced_volume - v) for p in b["points"]) > 1.5 * args.step:
                continue
            res = diagram.on_branch(solver, b["points"], v)
            if res is not None:
                cands.append((i, res))
        met = []  # (offset, rule, branch, result)
        for i, res in cands:
            if rule(res, p0, pe) is not None:
                met.append((0.0, rule(res, p0, pe), i, res))
            if rule(res, p0, pe) == 0 or abs(res.p0 - p0) > 0.05 * abs(p0) \
                    or abs(res.p_ext - pe) > 0.05 * abs(pe):
                continue  # met as printed, or not this row's branch
            cur = res  # along the branch up to 2e-3 higher: the paper's volume error
            for dv in OFFSETS:
                cur = diagram.reach(solver, "reduced_volume", cur, v + dv)
                if cur is None:
                    break
                if rule(cur, p0, pe) is not None:
                    met.append((dv, rule(cur, p0, pe), i, cur))
                    if rule(cur, p0, pe) == 0:
                        break
        if met:
            dv, k, i, r = min(met, key=lambda m: m[:2])
            n += 1
            n0 += dv == 0
            rounded = min((m[0] for m in met if m[1] == 0), default=None)
            rows.append(f"{v:g}: {p0:g}, {pe:g} = {r.p0:.5g}, {r.p_ext:.5g} (branch {i}"
                        + (f", at Vhat + {dv:.1e}" if dv else "")
                        + (", truncated" if k else "")
                        + ("" if not k else "; rounded: none up to 2e-3" if rounded is None
                           else f"; rounded at Vhat + {rounded:.1e}") + ")")
        else:
            best = min(cands, key=lambda c: abs(c[1].p0 - p0), default=None)
            rows.append(f"{v:g}: {p0:g} missing" + (
                f" (nearest p0 {best[1].p0:.5g}, p_ext {best[1].p_ext:.5g} on branch {best[0]})"
                if best else " (no branch reaches it)"))
    return n0, n, rows


# Fig. 3 has no table: its branch is the paper's own continuation from an oblate spheroid
# at 0.95 (demos/demo_fig3_oblate_w4.py), here in steps of 0.01; the diagram should hold
# it at every grid value down to 0.45 (the profile passes through itself below 0.41).
ref = drivers.branch(scene.with_(reduced_volume=0.95), "reduced_volume", 0.95, 0.45, 0.01,
                 guess="oblate", comm=C)
grid = [v for v in d["values"] if v >= 0.45 - 1e-9]
on_grid = [p for p in ref.points if p.converged
           and any(abs(p.reduced_volume - v) < 1e-9 for v in grid)]
held = [p.reduced_volume for p in on_grid
        if any(abs(q.reduced_volume - p.reduced_volume) < 1e-9
               and deflation.same_solution(p, q, rtol=1e-6)
               for b in d["branches"] for q in b["points"])]
print(f"fig3_oblate_biconcave: {len(held)} of {len(grid)} grid values 0.95..0.45 in the "
      f"diagram (the oblate branch by continuation, {len(on_grid)} reached)"
      + ("" if len(held) == len(grid) else
         ": missing " + ", ".join(f"{v:g}" for v in grid
                                  if not any(abs(v - h) < 1e-9 for h in held))))

solver = None if args.bare else drivers.problem_for(scene, "reduced_volume", [0.35, 0.95], C)
for name in NAMES:
    t = paper_tables()[name]
    if args.bare:
        n, text = bare(t)
        print(f"{name}: {n} of {len(t['Vhat'])} rows found: {text}")
        continue
    n0, n, rows = along(t, solver)
    print(f"{name}: {n} of {len(rows)} rows ({n0} at the printed Vhat)")
    for r in rows:
        print("    " + r)
print(f"matching: {time.process_time() - t1:.0f} s CPU")

"""Phase diagrams: the lowest-energy stable axisymmetric state over (w, Vhat) or (J, Vhat).

For each w (or angular momentum J) the diagram over the reduced volumes (deflated
continuation, fenics_membrane/diagram.py, from Vhat's largest value down) gives every
branch found; the stability of each point (fenics_membrane/stability.py, modes m = 0..M,
at fixed w and at fixed J) says which are stable. At each grid point the state is the
stable embedded solution of lowest energy:

    at given w:  F_w = H - (w^2 / 2) I  among those stable at fixed w,
    at given J:  E_J = H + J^2 / (2 I) = H + (w^2 / 2) I  among those stable at fixed J

(a freely rotating membrane conserves J, so the (J, Vhat) diagram is the physical one).
Where no computed axisymmetric state is stable, the point says so and names the lowest
unstable mode of the lowest-energy state (a non-axisymmetric instability when m > 0).
The w (or J) values are spread over the MPI ranks, each on its own communicator.
"""

import math

from mpi4py import MPI

from . import diagram
from .results import Branch, write_json

KIND = "phase"


def _energy(p, axis):
    return p.effective_energy if axis == "w" else p.bending_energy + p.w**2 / 2 * p.moment_of_inertia


def _lowest_mode(p, fixed):
    """(m, index) of the lowest Fourier mode with unstable directions at fixed w or J."""
    s = p.stability
    for m in s["modes"]:
        n = s["fixed_" + fixed][str(m)]["index"]
        if n > 0:
            return m, n
    return None


def point_state(points, axis, value, vhat):
    """The phase-diagram entry at one grid point from the solutions found there."""
    fixed = "w" if axis == "w" else "J"
    embedded = [p for p in points if p.converged and not (p.self_intersecting or p.crosses_axis)]
    known = [p for p in embedded if p.stability]
    stable = [p for p in known if p.stability["stable_fixed_" + fixed]]
    out = {axis: value, "reduced_volume": vhat, "converged": bool(embedded),
           "solutions": len(embedded), "stable_solutions": len(stable)}
    pick = min(stable, key=lambda p: _energy(p, axis)) if stable else \
        min(known, key=lambda p: _energy(p, axis)) if known else None
    if pick is None:
        return dict(out, **{"class": None, "energy": None, "stable_fixed_w": None,
                            "stable_fixed_J": None,
                            "note": "no embedded solution with a stability result"})
    out.update({"class": pick.klass, "energy": _energy(pick, axis), "w": pick.w,
                "angular_momentum": pick.angular_momentum, "p0": pick.p0, "p_ext": pick.p_ext,
                "stable_fixed_w": pick.stability["stable_fixed_w"],
                "stable_fixed_J": pick.stability["stable_fixed_J"]})
    if not stable:
        m, n = _lowest_mode(pick, fixed)
        out["unstable_mode"] = m
        out["note"] = (f"no computed axisymmetric state is stable at fixed {fixed}: the "
                       f"lowest-energy one ({pick.klass}) has {n} unstable direction(s) in "
                       f"mode m = {m}" + (" (non-axisymmetric)" if m > 0 else ""))
    return out


def phase(scene, reduced_volumes, w_values=None, angular_momenta=None, comm=MPI.COMM_WORLD,
          modes=4, per_start=3, search_every=2, progress=None):
    """{"axis", "points": [one dict per (value, Vhat), in grid order]} on every rank."""
    from . import stability
    if (w_values is None) == (angular_momenta is None):
        raise ValueError("give w_values or angular_momenta")
    axis = "w" if w_values is not None else "angular_momentum"
    values = [float(v) for v in (w_values if w_values is not None else angular_momenta)]
    vhats = sorted({float(v) for v in reduced_volumes}, reverse=True)
    mine = {}
    for i in range(comm.rank, len(values), comm.size):
        v = values[i]
        sc = scene.with_(w=v, angular_momentum=None) if axis == "w" else \
            scene.with_(angular_momentum=v, w=scene.w or 1.0)
        d = diagram.diagram(sc, "reduced_volume", vhats, comm=MPI.COMM_SELF, per_start=per_start,
                            search_every=search_every)
        for b in d["branches"]:
            stability.attach(Branch("reduced_volume", True, b["points"]), modes, MPI.COMM_SELF,
                             scene.grading)
        rows = []
        for vh in vhats:
            at = [p for b in d["branches"] for p in b["points"]
                  if math.isclose(p.reduced_volume, vh, rel_tol=0, abs_tol=1e-9)]
            rows.append(point_state(at, axis, v, vh))
        mine[i] = rows
        stability.release(MPI.COMM_SELF)  # this w's solvers and factorisations
        if progress:
            progress(i, len(values), v)
    table = {}
    for part in comm.allgather(mine):
        table.update(part)
    return {"axis": axis, "values": values, "reduced_volumes": vhats,
            "points": [row for i in range(len(values)) for row in table[i]]}


def save_json(ph, path, comm=MPI.COMM_WORLD):
    write_json(path, KIND, ph, comm)


COLUMNS = ("w", "angular_momentum", "reduced_volume", "class", "energy", "stable_fixed_w",
           "stable_fixed_J", "converged", "solutions", "stable_solutions", "unstable_mode",
           "p0", "p_ext", "note")


def save_csv(ph, path, comm=MPI.COMM_WORLD):
    import csv
    import io
    from . import output
    text = None
    if comm.rank == 0:
        buf = io.StringIO()
        out = csv.writer(buf)
        out.writerow(COLUMNS)
        for p in ph["points"]:
            out.writerow(["" if p.get(k) is None else p.get(k) for k in COLUMNS])
        text = buf.getvalue()
    output.write_text(path, text, comm)


def plot(ph, ax=None):
    """The phase diagram: one marker per grid point, coloured by class; open markers where
    no computed axisymmetric state is stable (labelled with the mode)."""
    from . import plotting
    plt = plotting.pyplot()
    if ax is None:
        ax = plt.figure(figsize=(6.5, 4.8)).add_subplot()
    axis, fixed = ph["axis"], "stable_fixed_w" if ph["axis"] == "w" else "stable_fixed_J"
    classes = sorted({p["class"] for p in ph["points"] if p["class"]})
    colors = {c: f"C{i}" for i, c in enumerate(classes)}
    for c in classes:
        pts = [p for p in ph["points"] if p["class"] == c]
        for stable in (True, False):
            sel = [p for p in pts if bool(p[fixed]) == stable]
            if sel:
                ax.scatter([p["reduced_volume"] for p in sel], [p[axis] for p in sel], s=60,
                           marker="o", color=colors[c], facecolors=colors[c] if stable else "none",
                           label=c + ("" if stable else " (unstable)"))
    for p in ph["points"]:
        if p.get("unstable_mode") is not None:
            ax.annotate(f"m={p['unstable_mode']}", (p["reduced_volume"], p[axis]), fontsize=7,
                        xytext=(4, 4), textcoords="offset points")
    ax.set_xlabel(plotting.LABELS["reduced_volume"])
    ax.set_ylabel(plotting.LABELS.get(axis, axis))
    ax.set_title("lowest-energy stable axisymmetric state"
                 + (" (fixed w)" if axis == "w" else " (fixed J)"))
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return ax


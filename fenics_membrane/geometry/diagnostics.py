"""What a converged shape looks like, and what would make it unphysical.

The shape equation does not know that a membrane cannot pass through itself or
pinch off. These checks look at the profile curve (r(s), z(s)) and say so.
"""

import numpy as np

NECK_CLOSED = 0.02  # a neck narrower than this times R is reported as closing


def _segments_cross(p):
    """Whether the polyline p (n, 2) crosses itself (non-adjacent segments)."""
    a, b = p[:-1], p[1:]
    n = len(a)
    if n < 3:
        return False
    d = b - a

    def orient(o, dv, q):  # sign of the cross product (dv) x (q - o), all pairs
        return np.sign(dv[:, None, 0] * (q[None, :, 1] - o[:, None, 1])
                       - dv[:, None, 1] * (q[None, :, 0] - o[:, None, 0]))

    o1, o2 = orient(a, d, a), orient(a, d, b)  # o1[i, j]: side of a_j from segment i
    o3, o4 = o1.T, o2.T  # side of a_i, b_i from segment j
    cross = (o1 * o2 < 0) & (o3 * o4 < 0)
    i, j = np.triu_indices(n, k=2)
    return bool(cross[i, j].any())


NECK_DEPTH = 1e-3  # a neck is a minimum of r at least this times R below both sides


def _necks(r, radius):
    """Interior minima of r with their depth (prominence) above NECK_DEPTH * R.

    The depth is how far r rises on the lower of its two sides before it falls
    below the minimum again: ripples on a nearly straight tube are not necks. Two equal
    minima (an up-down symmetric neck whose lowest point falls between two nodes, with
    round-off's bump between them) are one neck: on its left side a minimum stops at an
    equal one, on its right side it passes it, so the first keeps the depth.
    """
    out = []
    n = len(r)
    for i in np.flatnonzero((r[1:-1] < r[:-2]) & (r[1:-1] <= r[2:])) + 1:
        left = i
        while left > 0 and r[left - 1] > r[i]:
            left -= 1
        right = i
        while right < n - 1 and r[right + 1] >= r[i]:
            right += 1
        depth = min(r[left:i + 1].max(), r[i:right + 1].max()) - r[i]
        if depth > NECK_DEPTH * radius:
            out.append((i, float(depth)))
    return out


def shape_report(profile, radius, max_points=1500):
    """Necks, axis crossings and self-intersection of a profile {s, r, z}.

    Returns {necks: [{s, r, depth}], self_intersecting: bool, crosses_axis: bool,
    notes: [str]}, lengths in the scene's units; necks are interior minima of r (see
    _necks).
    """
    s, r, z = (np.asarray(profile[k], dtype=float) for k in ("s", "r", "z"))
    notes = []
    interior = slice(1, -1)
    necks = [{"s": float(s[i]), "r": float(r[i]), "depth": d} for i, d in _necks(r, radius)]
    for neck in necks:
        if neck["r"] < NECK_CLOSED * radius:
            notes.append(f"neck closing: r = {neck['r']:.3g} at s = {neck['s']:.4g} "
                         f"(below {NECK_CLOSED:g} R); the shape is about to pinch off")
    crosses_axis = bool((r[interior] < 0).any())
    if crosses_axis:
        notes.append(f"the profile crosses the axis (min r = {r.min():.3g}): not a surface")
    step = max(1, len(s) // max_points)
    pts = np.column_stack([r, z])[::step]
    if step > 1 and (len(s) - 1) % step:
        pts = np.vstack([pts, [r[-1], z[-1]]])
    crosses = _segments_cross(pts)
    if crosses:
        notes.append("the profile intersects itself: the membrane passes through itself")
    return {"necks": necks, "self_intersecting": crosses, "crosses_axis": crosses_axis,
            "notes": notes}

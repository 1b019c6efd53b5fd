"""Figures with matplotlib, in the paper's style: profiles, the 3D surface, branch diagrams.

Every function draws into an Axes (made if not given) and returns it; save() writes
the figure as PNG and PDF. Shapes are drawn with equal axes, so they are not distorted.
"""

import math

import numpy as np

LABELS = {"reduced_volume": r"$\hat V$", "w": r"$w$", "p0": r"$p_0$", "p_ext": r"$p_{ext}$",
          "bending_energy": r"$H = \frac{c_\kappa}{2}\int \kappa^2\,dA$", "length": r"$L$",
          "moment_of_inertia": r"$I$", "angular_momentum": r"$J = wI$",
          "effective_energy": r"$F = H - \frac{w^2}{2} I$", "c0": r"$c_0 R_0$",
          "reduced_area_difference": r"$\Delta a_0$"}


def _pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg") and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def pyplot():
    """matplotlib.pyplot, switched to the Agg backend when there is no display (for scripts)."""
    return _pyplot()


def _has_display():
    import os
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def plot_profiles(results, ax=None, label="reduced_volume", layout="auto"):
    """The profile curves (r, z) of several shapes, mirrored about the axis, in one panel.

    layout "overlay" draws them on one axis; "row" side by side (each about its own
    axis, labelled below), which suits tall shapes; "auto" picks "row" when the shapes
    are more than 1.5 times taller than wide.
    """
    plt = _pyplot()
    shapes = [(np.asarray(p.profile["r"]), np.asarray(p.profile["z"]), getattr(p, label))
              for p in results]
    height = max(np.ptp(z) for _, z, _ in shapes)
    width = max(2 * r.max() for r, _, _ in shapes)
    if layout == "auto":
        layout = "row" if height > 1.5 * width else "overlay"
    name = LABELS.get(label, label)
    if ax is None:
        if layout == "row":
            total = sum(2 * r.max() for r, _, _ in shapes) * 1.25
            size = (min(14, max(4, 5.5 * total / height + 1)), 5.5)
        else:
            size = (min(12, max(4.5, 4.5 * width / height + 2)), 4.5)
        ax = plt.figure(figsize=size).add_subplot()
    offset = 0.0
    for r, z, value in shapes:
        if layout == "row":
            offset += 1.25 * r.max() if offset else 0.0
        line, = ax.plot(offset + r, z, lw=1.3, label=f"{name} = {value:.3g}")
        ax.plot(offset - r, z, lw=1.3, color=line.get_color())
        if layout == "row":
            ax.text(offset, z.min() - 0.06 * height, f"{value:.3g}", ha="center", va="top",
                    fontsize="small")
            offset += 1.25 * r.max()
    ax.set_aspect("equal")
    ax.set_ylabel(r"$z$ (along the axis)")
    if layout == "row":
        ax.set_xticks([])
        ax.set_xlabel(f"{name} (each shape about its own axis)")
        ax.set_ylim(min(z.min() for _, z, _ in shapes) - 0.15 * height,
                    max(z.max() for _, z, _ in shapes) + 0.05 * height)
    else:
        ax.set_xlabel(r"$r$ (distance to the axis)")
        ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return ax


def plot_mode(result, mode, m, amplitude=0.25, ax=None):
    """The profile (r, z) and the shape perturbed by a stability mode (fenics_membrane/
    stability.py: Stability.lowest_mode): amplitude max(r) phi, phi = u cos(m theta) along
    the normal, in the plane theta = 0 (right) and pi (left, where cos(m pi) = (-1)^m)."""
    plt = _pyplot()
    ax = ax or plt.figure(figsize=(5, 5)).add_subplot()
    r, z = np.asarray(result.profile["r"]), np.asarray(result.profile["z"])
    psi = np.asarray(result.profile["psi"])
    u = np.interp(np.asarray(result.profile["s"]), mode["s"], mode["u"])
    for sign, c in ((1, 1.0), (-1, (-1.0) ** m)):
        d = amplitude * r.max() * c * u
        ax.plot(sign * r, z, color="0.6", lw=1)
        ax.plot(sign * (r + d * np.sin(psi)), z - d * np.cos(psi), color="C3", lw=1.5)
    ax.set_aspect("equal")
    ax.set_title(f"m = {m}, lambda = {mode['eigenvalue']:.4g}", fontsize="medium")
    ax.set_xlabel(r"$x$ (the plane $\theta = 0, \pi$)")
    ax.set_ylabel(r"$z$")
    return ax


def plot_surface(result, ax=None, n_theta=72, color_by="kappa"):
    """The surface of revolution in 3D, coloured by the mean curvature kappa."""
    plt = _pyplot()
    from matplotlib import cm, colors
    ax = ax or plt.figure(figsize=(6, 6)).add_subplot(projection="3d")
    r, z = np.asarray(result.profile["r"]), np.asarray(result.profile["z"])
    c = np.asarray(result.profile[color_by])
    th = np.linspace(0, 2 * math.pi, n_theta)
    X, Y = np.outer(r, np.cos(th)), np.outer(r, np.sin(th))
    Z = np.outer(z, np.ones_like(th))
    norm = colors.Normalize(c.min(), c.max() if c.max() > c.min() else c.min() + 1)
    ax.plot_surface(X, Y, Z, facecolors=cm.viridis(norm(np.outer(c, np.ones_like(th)))),
                    rstride=max(1, len(r) // 80), cstride=1, linewidth=0, antialiased=False,
                    shade=True)
    span = max(np.ptp(z), 2 * r.max())
    for setlim, mid in ((ax.set_xlim, 0.0), (ax.set_ylim, 0.0), (ax.set_zlim, z.mean())):
        setlim(mid - span / 2, mid + span / 2)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    mappable = cm.ScalarMappable(norm=norm, cmap="viridis")
    ax.figure.colorbar(mappable, ax=ax, shrink=0.6, label=LABELS.get(color_by, color_by)
                       if color_by != "kappa" else r"mean curvature $\kappa$")
    return ax


def _stable_dashed(ax, xs, ys, pts, stable, label):
    """One curve, solid where the points are stable, dashed where not (one colour); runs
    share their end points, so the curve is unbroken. Points without stability: dotted."""
    flags = [None if not p.stability else p.stability[stable] for p in pts]
    color = None
    i = 0
    while i < len(pts):
        j = i
        while j + 1 < len(pts) and flags[j + 1] == flags[i]:
            j += 1
        style = {True: "-", False: "--", None: ":"}[flags[i]]
        seg = slice(i, min(j + 2, len(pts)))
        line, = ax.plot(xs[seg], ys[seg], style, color=color, lw=1.5,
                        label=label if color is None else None)
        color = line.get_color()
        ax.plot(xs[i:j + 1], ys[i:j + 1], "o", ms=3, color=color,
                mfc=color if flags[i] else "white")
        i = j + 1


def plot_branch(results, x="reduced_volume", ys=("p0", "p_ext", "bending_energy"), axes=None,
                label=None, stable="stable_fixed_J"):
    """Branch diagrams: each of ys against x (one panel each), converged points only.

    Points with a stability result (fenics_membrane/algorithms/stability.py) are drawn as bifurcation
    diagrams are: solid where stable (stable: "stable_fixed_J", the secular stability of a
    free membrane, or "stable_fixed_w"), dashed where unstable, open markers unstable.
    """
    plt = _pyplot()
    if axes is None:
        _, axes = plt.subplots(1, len(ys), figsize=(4 * len(ys), 3.5), squeeze=False)
        axes = axes[0]
    pts = [p for p in results if p.converged]
    xs = [getattr(p, x) for p in pts]
    for ax, y in zip(axes, ys):
        if any(getattr(p, "stability", None) for p in pts):
            _stable_dashed(ax, xs, [getattr(p, y) for p in pts], pts, stable, label)
        else:
            ax.plot(xs, [getattr(p, y) for p in pts], "o-", ms=3, label=label)
        ax.set_xlabel(LABELS.get(x, x))
        ax.set_ylabel(LABELS.get(y, y))
        ax.grid(alpha=0.3)
        if label:
            ax.legend(fontsize="small")
    return axes


def save(fig, stem):
    """Write stem.png and stem.pdf (atomically: fenics_membrane/io/output.py); returns the names."""
    from .output import staged
    fig.tight_layout()
    out = [f"{stem}.png", f"{stem}.pdf"]

    def produce(names):
        fig.savefig(names[0], dpi=150)
        fig.savefig(names[1])
    staged(out, produce)
    return out

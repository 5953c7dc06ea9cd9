"""Figures of workshops and paths (matplotlib, Agg), and the comparison hook.

``comparison(study, out_dir) -> [path, ...]`` is the hook that ``rsm-tune compare``
calls when a comparison file names ``figures: planner.figures:comparison`` (the
contract is ``rsm_tune.contracts.FiguresHook``; this package does not import it).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from .metrics import segment_angles  # noqa: E402
from .obstacles import Box, Mesh  # noqa: E402
from .workshop import Workshop, load_workshop  # noqa: E402

#: the drawn height at least this share of the longest horizontal side: a flat hall (a map extruded to 2 m,
#: 40 x 30 x 2.5 m) drawn to scale has a z axis a few pixels tall, its ticks on top of each other and no
#: room for its label; it is drawn taller, and its label says by how much
MIN_HEIGHT_SHARE = 0.3
COLOURS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2"]


def _box_faces(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    idx = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 3, 7, 4]]
    return [v[i] for i in idx]


def _draw_mesh(ax, o: Mesh, low: float) -> None:
    """A mesh's triangles; the floor-level, wall and roof slabs of a building fainter than its contents."""
    extent = np.subtract(o.max, o.min)
    structure = extent.max() > 8.0 or o.top <= low + 0.05
    ax.add_collection3d(Poly3DCollection(o.triangles, facecolor="0.8" if structure else "0.6",
                                         edgecolor="none", alpha=0.06 if structure else 0.35))


def draw_workshop(ax, ws: Workshop, start=None, goal=None) -> None:
    """Draw the obstacles, and the start and goal (the workshop's by default), of ``ws`` on a 3D axis."""
    start = ws.start if start is None else start
    goal = ws.goal if goal is None else goal
    for o in ws.obstacles:
        if isinstance(o, Mesh):
            _draw_mesh(ax, o, ws.bounds_min[2])
        elif isinstance(o, Box):
            ax.add_collection3d(Poly3DCollection(_box_faces(o.min, o.max), facecolor="0.7",
                                                 edgecolor="0.35", linewidth=0.3, alpha=0.35))
        else:
            t = np.linspace(0, 2 * np.pi, 24)
            z = np.array(o.z)
            tt, zz = np.meshgrid(t, z)
            ax.plot_surface(o.center[0] + o.radius * np.cos(tt), o.center[1] + o.radius * np.sin(tt), zz,
                            color="0.55", alpha=0.4, linewidth=0)
    if start is not None:
        ax.scatter(*start, color="green", s=40, marker="o", label="start", depthshade=False)
    if goal is not None:
        ax.scatter(*goal, color="black", s=60, marker="*", label="goal", depthshade=False)
    ax.set_xlim(ws.bounds_min[0], ws.bounds_max[0])
    ax.set_ylim(ws.bounds_min[1], ws.bounds_max[1])
    ax.set_zlim(ws.bounds_min[2], ws.bounds_max[2])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    _z_axis(ax, np.array(ws.bounds_max, dtype=float) - np.array(ws.bounds_min, dtype=float))


def _z_axis(ax, extent: np.ndarray) -> None:
    """The box drawn to scale, but never flatter than ``MIN_HEIGHT_SHARE``; z ticks as many as its height
    has room for, and its label (with the stretch, if any) clear of them."""
    drawn = extent.copy()
    drawn[2] = max(extent[2], MIN_HEIGHT_SHARE * extent[:2].max())
    stretch = drawn[2] / extent[2] if extent[2] > 0 else 1.0
    ax.set_box_aspect(drawn, zoom=0.9)
    nbins = max(3, round(10 * drawn[2] / drawn.max()))
    ax.zaxis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))
    ax.set_zlabel("z (m)" if stretch < 1.01 else f"z (m, drawn x{stretch:.1f})", labelpad=6)


def paths_figure(ws: Workshop, paths: dict, title: str = "", times: dict | None = None):
    """3D figure of the workshop with one or more labelled paths (label -> N x 3 array).

    With ``times`` (label -> the N waypoint times in seconds, for timed paths among moving obstacles or of
    several UAVs), each path's waypoints are also drawn as dots coloured by their time on one shared scale,
    with a colour bar "time (s)".
    """
    fig = plt.figure(figsize=(7.5, 7))
    ax = fig.add_subplot(projection="3d")
    ends = [np.asarray(p) for p in paths.values() if len(p) > 1]
    draw_workshop(ax, ws, *((ends[0][0], ends[0][-1]) if ends else (None, None)))
    for i, (label, path) in enumerate(paths.items()):
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=COLOURS[i % len(COLOURS)], linewidth=2, label=label)
    if times:
        top = max(float(np.max(t)) for t in times.values()) or 1.0
        dots = None
        for label, t in times.items():
            p = np.asarray(paths[label])
            dots = ax.scatter(p[:, 0], p[:, 1], p[:, 2], c=np.asarray(t, float), cmap="viridis", vmin=0.0,
                              vmax=top, s=14, depthshade=False)
        fig.colorbar(dots, ax=ax, shrink=0.6, pad=0.08, label="time (s)")
    ax.view_init(elev=28, azim=-58)
    ax.set_title(title or ws.name)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def _along(path: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])


def attitude_figure(paths: dict):
    """Yaw and pitch of each segment against the distance flown (paper Figures 13 and 14)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i, (label, path) in enumerate(paths.items()):
        p = np.asarray(path)
        if len(p) < 2:
            continue
        yaw, pitch, _ = segment_angles(p)
        s = _along(p)
        a1.step(s[:-1], yaw, where="post", color=COLOURS[i % len(COLOURS)], label=label)
        a2.step(s[:-1], pitch, where="post", color=COLOURS[i % len(COLOURS)], label=label)
    a1.set_ylabel("yaw (deg)")
    a1.set_title("Yaw angle along the path")
    a2.set_ylabel("pitch (deg)")
    a2.set_xlabel("distance along the path (m)")
    a2.set_title("Pitch angle along the path")
    a1.legend(fontsize=8)
    fig.tight_layout()
    return fig


def altitude_figure(ws: Workshop, paths: dict):
    """Altitude against distance, with the altitude band and the devices passed over (Figure 15)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.axhspan(ws.altitude_min, ws.altitude_max, color="0.92", label="altitude band")
    for i, (label, path) in enumerate(paths.items()):
        p = np.asarray(path)
        c = COLOURS[i % len(COLOURS)]
        s = _along(p)
        ax.plot(s, p[:, 2], color=c, label=f"{label} (peak {p[:, 2].max():.2f} m)")
        fine = np.linspace(0, s[-1], 400) if s[-1] > 0 else np.zeros(1)
        pts = np.column_stack([np.interp(fine, s, p[:, k]) for k in range(3)])
        under = np.zeros(len(pts))
        for o in ws.obstacles:
            if o.min[2] <= ws.bounds_min[2] + 1e-9:
                under = np.where(o.over_footprint(pts), np.maximum(under, o.top + o.clearance), under)
        if under.any():
            ax.fill_between(fine, 0, under, color=c, alpha=0.12, step="mid")
    ax.set_xlabel("distance along the path (m)")
    ax.set_ylabel("altitude (m)")
    ax.set_title("Flight altitude (shaded: safe height of the devices passed over)")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig


def comparison(study: dict, out_dir: str) -> list[str]:
    """The comparison hook (``figures: planner.figures:comparison`` in a comparison file).

    Plans every arm once on the study's first scenario and writes the paper's
    Figures 9 to 15: all paths in 3D, each arm's path alone, yaw and pitch
    along the path, and the altitude profile.

    Parameters
    ----------
    study : dict
        ``fixed`` (with ``workshop``), ``arms`` (name and params, ``method``
        among them) and ``scenarios`` (name, start, goal).
    out_dir : str
        Where to write the PNG files.

    Returns
    -------
    list of str
        The files written, in the order to show them.
    """
    from .adapter import plan_from

    ws = load_workshop(study["fixed"]["workshop"])
    sc = study["scenarios"][0] if study.get("scenarios") else {}
    paths = {}
    for arm in study["arms"]:
        p = {**study["fixed"], **{k: v for k, v in sc.items() if k != "name"}, **arm["params"]}
        r = plan_from(p, ws)
        if r.ok:
            paths[arm["name"]] = r.path
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        written.append(str(out / name))

    suffix = f" ({sc['name']})" if sc.get("name") else ""
    save(paths_figure(ws, paths, "All planners" + suffix), "paths_3d.png")
    for i, (label, p) in enumerate(paths.items()):
        slug = "".join(ch if ch.isalnum() else "_" for ch in label).strip("_") or f"arm{i}"
        save(paths_figure(ws, {label: p}, label + suffix), f"path_{i}_{slug}.png")
    save(attitude_figure(paths), "attitude.png")
    save(altitude_figure(ws, paths), "altitude.png")
    return written

"""Plotting helpers (matplotlib, imported lazily: ``pip install kinoplan[plot]``)."""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np
from builtins import slice as builtins_slice

#: Body outline of the car drawn along car paths, in units of the turning radius: the rear axle
#: at the origin (13.15), length 1.4 rho with 0.3 rho of overhang behind, width 0.7 rho.
CAR_OUTLINE = np.array([[-0.3, -0.35], [1.1, -0.35], [1.1, 0.35], [-0.3, 0.35]])
#: Outline of the differential drive, centred on its axle, in units of the axle length.
DRIVE_OUTLINE = np.array([[-0.5, -0.5], [0.5, -0.5], [0.7, 0.0], [0.5, 0.5], [-0.5, 0.5]])


def _outline(pose: np.ndarray, shape: np.ndarray, scale: float) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rotation = np.array([[c, -s], [s, c]])
    return (scale * shape) @ rotation.T + pose[:2]


def curve(
    path: Any,
    ax: Optional[Any] = None,
    outlines: int = 6,
    step: Optional[float] = None,
    color: Optional[str] = None,
    label: Optional[str] = None,
) -> Any:
    """Draw a :class:`kinoplan.curves.CurvePath` with robot outlines along it.

    Args:
        path: the path (Dubins, Reeds-Shepp or Balkcom-Mason).
        ax: matplotlib axes to draw on (a new figure's axes if omitted).
        outlines: number of robot outlines drawn at equal steps of the path parameter (the start
            and the end included); 0 for none.
        step: sampling step of the curve (default: length / 400).
        color: line and outline colour.
        label: legend label (default: the family and word, e.g. ``"reeds_shepp L+|R-L-"``).

    Returns:
        The axes.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    length = path.length
    points = path.sample(step if step else max(length / 400.0, 1e-6)) if length > 0 else np.array([path.start])
    line = ax.plot(points[:, 0], points[:, 1], color=color, label=label or f"{path.family} {path.word}")[0]
    color = line.get_color()
    if path.family == "balkcom_mason":
        shape, scale = DRIVE_OUTLINE, path.axle_length
    else:
        shape, scale = CAR_OUTLINE, path.radius
    if outlines > 0:
        for s in np.linspace(0.0, length, max(outlines, 2)) if length > 0 else [0.0]:
            body = _outline(path.at(float(s)), shape, scale)
            ax.fill(body[:, 0], body[:, 1], facecolor="none", edgecolor=color, linewidth=0.8, alpha=0.7)
    ax.set_aspect("equal", adjustable="datalim")
    return ax


def primitives(
    prims: Any,
    heading: Optional[int] = 0,
    ax: Optional[Any] = None,
    grid: bool = True,
    title: Optional[str] = None,
) -> Any:
    """Draw the motion primitives of a :class:`kinoplan.lattice.Primitives` set (Section 14.2.3).

    Args:
        prims: the primitive set.
        heading: draw the primitives leaving this heading index (``None``: every heading's, which
            shows the whole set's symmetry). Forward primitives solid, backward dashed; a dot at
            each end cell's centre.
        ax: matplotlib axes to draw on (a new figure's axes if omitted).
        grid: draw the lattice's cell grid under them.
        title: axes title (default: the set's size and parameters).

    Returns:
        The axes.
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    headings = range(prims.headings) if heading is None else [heading]
    r = prims.resolution
    reach = 0
    for k in headings:
        for p in prims.from_heading(k):
            poses = p.poses
            style = "--" if p.reverse else "-"
            color = "tab:red" if p.reverse else "tab:blue"
            ax.plot(poses[:, 0], poses[:, 1], style, color=color, linewidth=0.9)
            ax.plot([poses[-1, 0]], [poses[-1, 1]], ".", color=color, markersize=4)
            reach = max(reach, abs(p.offset[0]), abs(p.offset[1]))
    if grid and reach <= 60:
        for i in range(-reach, reach + 2):
            ax.axvline((i - 0.5) * r, color="0.9", linewidth=0.5, zorder=0)
            ax.axhline((i - 0.5) * r, color="0.9", linewidth=0.5, zorder=0)
    ax.set_aspect("equal", adjustable="datalim")
    which = "all headings" if heading is None else f"heading {heading}"
    ax.set_title(title or f"{len(prims)} primitives, K = {prims.headings}, r = {r:g} m, {which}")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax


# ---------------------------------------------------------------------------------------------
# Scenarios
# ---------------------------------------------------------------------------------------------


def _shape_outline(shape: dict, pose: Optional[np.ndarray] = None, samples: int = 48) -> np.ndarray:
    """Outline (k, 2) of a planar shape dict (``World2D.obstacles``, ``Robot.bodies``), placed at pose."""
    kind = shape["type"]
    if kind == "circle":
        a = np.linspace(0.0, 2.0 * math.pi, samples)
        points = np.asarray(shape["center"]) + shape["radius"] * np.column_stack([np.cos(a), np.sin(a)])
    elif kind == "box":
        hx, hy = 0.5 * np.asarray(shape["size"])
        c, s = math.cos(shape["angle"]), math.sin(shape["angle"])
        corners = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        points = corners @ np.array([[c, -s], [s, c]]).T + np.asarray(shape["center"])
    else:
        points = np.asarray(shape["vertices"], dtype=float)
    if pose is not None:
        c, s = math.cos(pose[2]), math.sin(pose[2])
        points = points @ np.array([[c, -s], [s, c]]).T + np.asarray(pose[:2])
    return points


def _draw_robot_2d(ax: Any, robot: Any, q: np.ndarray, color: str, label: Optional[str]) -> None:
    poses = robot.poses(q)
    for k, (body, pose) in enumerate(zip(robot.bodies, poses)):
        outline = _shape_outline(body, pose)
        ax.fill(outline[:, 0], outline[:, 1], facecolor=color, edgecolor=color, alpha=0.45,
                label=label if k == 0 else None)
    if robot.linkage == "planar_arm":  # the links' centre lines, joint to joint
        ax.plot(poses[:, 0], poses[:, 1], "o", color=color, markersize=3)


def _goal_patch_2d(ax: Any, scenario: Any) -> None:
    import matplotlib.patches as patches

    goal = scenario.goal
    c = goal.center
    if scenario.robot.linkage == "planar_arm":
        return  # the goal lives in joint space; the robot drawn at its centre shows it
    if goal.radius is not None:
        ax.add_patch(patches.Circle((c[0], c[1]), goal.radius, fill=False, edgecolor="tab:green", linestyle="--",
                                    label="goal region"))
    else:
        tx, ty = goal.tolerance[0], goal.tolerance[1]
        ax.add_patch(patches.Rectangle((c[0] - tx, c[1] - ty), 2 * tx, 2 * ty, fill=False, edgecolor="tab:green",
                                       linestyle="--", label="goal region"))


def _box_faces(center: np.ndarray, size: np.ndarray, rotation: np.ndarray) -> list:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    corners = (signs * (0.5 * np.asarray(size))) @ np.asarray(rotation).T + np.asarray(center)
    faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    return [corners[f] for f in faces]


def _quaternion_matrix(h: np.ndarray) -> np.ndarray:
    a, b, c, d = np.asarray(h, dtype=float) / np.linalg.norm(h)
    return np.array([[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                     [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
                     [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]])


def _solid_faces(shape: dict, position: np.ndarray, rotation: np.ndarray) -> list:
    """Polygons approximating a 3-D shape dict, placed by (position, rotation)."""
    kind = shape["type"]
    place = lambda p: np.asarray(p) @ rotation.T + position  # noqa: E731
    if kind == "box":
        return [place(f) for f in _box_faces(shape["center"], shape["size"], shape["rotation"])]
    if kind == "mesh":
        v = np.asarray(shape["vertices"])
        return [place(v[t]) for t in np.asarray(shape["triangles"])]
    if kind == "sphere":
        u, w = np.meshgrid(np.linspace(0, 2 * math.pi, 13), np.linspace(0, math.pi, 7))
        pts = np.stack([np.cos(u) * np.sin(w), np.sin(u) * np.sin(w), np.cos(w)], axis=-1) * shape["radius"]
        pts = pts + np.asarray(shape["center"])
        return [place(np.array([pts[i, j], pts[i, j + 1], pts[i + 1, j + 1], pts[i + 1, j]]))
                for i in range(pts.shape[0] - 1) for j in range(pts.shape[1] - 1)]
    # cylinder: side quads around the rotated z axis
    a = np.linspace(0, 2 * math.pi, 17)
    r, h = shape["radius"], 0.5 * shape["length"]
    local = lambda x, y, z: np.asarray(shape["rotation"]) @ np.array([x, y, z]) + np.asarray(shape["center"])  # noqa: E731
    return [place(np.array([local(r * math.cos(a[i]), r * math.sin(a[i]), -h), local(r * math.cos(a[i + 1]), r * math.sin(a[i + 1]), -h),
                            local(r * math.cos(a[i + 1]), r * math.sin(a[i + 1]), h), local(r * math.cos(a[i]), r * math.sin(a[i]), h)]))
            for i in range(len(a) - 1)]


def scenario(scenario: Any, ax: Optional[Any] = None, title: Optional[str] = None) -> Any:
    """Draw a :class:`kinoplan.Scenario`: the obstacles, the robot at the start (blue) and at the goal
    centre (green), the goal region (dashed) and the workspace bounds.

    Planar scenarios are drawn in the (x, y) plane (an arm's workspace around its base); spatial
    ones on 3-D axes. Returns the axes.
    """
    import matplotlib.pyplot as plt

    spatial = scenario.dimension == 3
    if ax is None:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d") if spatial else fig.add_subplot()
    lower, upper = scenario.bounds
    if spatial:
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        faces = []
        for shape in scenario.world.obstacles:
            faces += _solid_faces(shape, np.zeros(3), np.eye(3))
        ax.add_collection3d(Poly3DCollection(faces, facecolor="0.6", edgecolor="0.3", linewidth=0.3, alpha=0.35))
        for state, color in ((scenario.start, "tab:blue"), (scenario.goal.center, "tab:green")):
            q = scenario.configuration(state)
            body = []
            for part in scenario.robot.bodies:
                body += _solid_faces(part, q[:3], _quaternion_matrix(q[3:7]))
            ax.add_collection3d(Poly3DCollection(body, facecolor=color, edgecolor=color, alpha=0.6))
        ax.set_xlim(lower[0], upper[0])
        ax.set_ylim(lower[1], upper[1])
        ax.set_zlim(lower[2], upper[2])
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
    else:
        for shape in scenario.world.obstacles:
            outline = _shape_outline(shape)
            ax.fill(outline[:, 0], outline[:, 1], facecolor="0.55", edgecolor="0.25", linewidth=0.6)
        robot = scenario.robot
        _draw_robot_2d(ax, robot, scenario.configuration(scenario.start), "tab:blue", "start")
        _draw_robot_2d(ax, robot, scenario.configuration(scenario.goal.center), "tab:green", "goal")
        _goal_patch_2d(ax, scenario)
        if robot.linkage == "planar_arm":
            reach = sum(np.ptp(_shape_outline(b), axis=0).max() for b in robot.bodies) * 1.1
            base = robot.poses(scenario.configuration(scenario.start))[0, :2]
            ax.set_xlim(base[0] - reach, base[0] + reach)
            ax.set_ylim(base[1] - reach, base[1] + reach)
        else:
            margin = 0.03 * max(upper[0] - lower[0], upper[1] - lower[1])
            ax.set_xlim(lower[0] - margin, upper[0] + margin)
            ax.set_ylim(lower[1] - margin, upper[1] + margin)
            ax.plot([lower[0], upper[0], upper[0], lower[0], lower[0]], [lower[1], lower[1], upper[1], upper[1], lower[1]],
                    color="0.3", linewidth=0.8)
        ax.set_aspect("equal")
        ax.legend(loc="upper left", fontsize="small")
    ax.set_title(title if title is not None else scenario.name)
    return ax


# ---------------------------------------------------------------------------------------------
# Plans
# ---------------------------------------------------------------------------------------------


_draw_scenario = scenario  # plan() below has an argument of that name


def _workspace_points(scenario: Any, states: np.ndarray) -> np.ndarray:
    """Where the robot is in W for each state (k, n): the first body's position (the car's rear
    axle, the drive's axle centre, the point mass), or the arm's last joint; (k, 2) or (k, 3)."""
    if len(states) == 0:
        return np.zeros((0, 3 if scenario.dimension == 3 else 2))
    if scenario.dimension == 3:
        return np.array([scenario.configuration(x)[:3] for x in states])
    robot = scenario.robot
    if robot.linkage == "planar_arm":
        return np.array([robot.poses(scenario.configuration(x))[-1, :2] for x in states])
    return np.array([scenario.configuration(x)[:2] for x in states])


def plan(result: Any, scenario: Any, ax: Optional[Any] = None, tree: bool = True, robots: int = 8,
         title: Optional[str] = None) -> Any:
    """Draw a :class:`kinoplan.PlanResult` over its :class:`kinoplan.Scenario`: the scenario (as
    :func:`scenario` draws it), the search tree's edges in the workspace (grey; each edge through its
    intermediate states), the re-simulated path (red) and the robot at ``robots`` equally spaced
    times along it.

    Returns the axes.
    """
    ax = _draw_scenario(scenario, ax=ax, title=title)
    spatial = scenario.dimension == 3
    if tree and len(result.tree) > 1:
        t = result.tree
        segments = []
        for v in range(1, len(t)):
            points = _workspace_points(scenario, t.edge(v))
            segments.append(points)
        if spatial:
            from mpl_toolkits.mplot3d.art3d import Line3DCollection

            ax.add_collection3d(Line3DCollection(segments, colors="0.45", linewidths=0.4, alpha=0.6))
        else:
            from matplotlib.collections import LineCollection

            ax.add_collection(LineCollection(segments, colors="0.45", linewidths=0.4, alpha=0.6, label="tree"))
    if result.solved and len(result.trajectory) > 0:
        path = _workspace_points(scenario, result.trajectory.x)
        style = "-" if result.exact else "--"
        label = f"plan, cost {result.cost:.3g}" + ("" if result.exact else " (approximate)")
        if spatial:
            ax.plot(path[:, 0], path[:, 1], path[:, 2], style, color="tab:red", linewidth=1.6, label=label)
        else:
            ax.plot(path[:, 0], path[:, 1], style, color="tab:red", linewidth=1.6, label=label)
            if robots > 0:
                times = result.trajectory.t
                for s in np.linspace(times[0], times[-1], robots):
                    k = int(np.searchsorted(times, s))
                    k = min(k, len(times) - 1)
                    _draw_outline_2d(ax, scenario.robot, scenario.configuration(result.trajectory.x[k]), "tab:red")
            ax.legend(loc="upper left", fontsize="small")
    return ax


def _draw_outline_2d(ax: Any, robot: Any, q: np.ndarray, color: str) -> None:
    for body, pose in zip(robot.bodies, robot.poses(q)):
        outline = _shape_outline(body, pose)
        ax.fill(outline[:, 0], outline[:, 1], facecolor="none", edgecolor=color, linewidth=0.7, alpha=0.7)


def value_function(vi: Any, slice: Optional[dict] = None, ax: Optional[Any] = None, levels: int = 20,
                   title: Optional[str] = None) -> Any:
    """Level sets of a solved ``kp.feedback.ValueIteration``'s cost-to-go G* over two axes.

    Args:
        vi: the value iteration (after ``solve``).
        slice: for a grid of more than 2 axes, ``{axis: value}`` for every axis but two (the
            nearest grid line is used); by default axes 2, 3, ... at the grid line nearest 0.
        ax: matplotlib axes to draw on (a new figure when None).
        levels: number of filled contour levels; the reach of X_G is coloured, the rest blank.
        title: the axes title (default: the slice).

    Returns the axes.
    """
    import matplotlib.pyplot as plt

    grid = vi.grid
    values = vi.cost_to_go
    if grid.dim < 2:
        raise ValueError("plot.value_function: the grid needs at least 2 axes")
    fixed = dict(slice or {})
    if slice is None:
        for i in range(2, grid.dim):
            fixed[i] = 0.0
    shown = [i for i in range(grid.dim) if i not in fixed]
    if len(shown) != 2:
        raise ValueError(f"plot.value_function: slice must fix all axes but two, it leaves {shown}")
    index: list = [builtins_slice(None)] * grid.dim
    for axis, value in fixed.items():
        coords = grid.axis(axis)
        index[axis] = int(np.argmin(np.abs(coords - value)))
    plane = values[tuple(index)]
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5))
    a, b = (grid.axis(shown[0]), grid.axis(shown[1]))
    finite = np.where(np.isfinite(plane), plane, np.nan)
    contour = ax.contourf(a, b, finite.T, levels=levels, cmap="viridis")
    ax.contour(a, b, finite.T, levels=contour.levels[::4], colors="white", linewidths=0.5)
    ax.figure.colorbar(contour, ax=ax, label="cost-to-go G*")
    names = list(getattr(vi.system, "state_names", [])) or [f"x{i}" for i in range(grid.dim)]
    ax.set_xlabel(names[shown[0]])
    ax.set_ylabel(names[shown[1]])
    if title is None:
        title = ", ".join(f"{names[k]} = {grid.axis(k)[v]:.3g}" for k, v in ((k, index[k]) for k in fixed)) or "G*"
    ax.set_title(title)
    return ax

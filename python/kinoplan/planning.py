"""Planning under differential constraints (Chapter 14): ``kp.plan(scenario, planner=...)``."""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _core
from ._simulate import Trajectory

#: The planner names :func:`plan` accepts (those of ``kinoplan-bench plan`` too).
PLANNERS: Tuple[str, ...] = tuple(_core.planner_names())
#: The keyword options :func:`plan` accepts besides ``seed`` and ``time_limit``.
OPTIONS: Tuple[str, ...] = tuple(_core._planner_option_names())


@dataclass(frozen=True)
class PlanTree:
    """The search graph a planner built, for plotting.

    Attributes:
        states: vertex states, shape (V, n); vertex 0 is x_I.
        parents: parent vertex of each vertex, shape (V,); -1 for the root.
        actions: the action held along the edge into each vertex, shape (V, m).
        durations: the duration of the edge into each vertex, shape (V,).
        swath: the intermediate states of all edges at the integration steps, shape (S, n);
            those of the edge into vertex v are ``swath[swath_begin[v]:swath_begin[v + 1]]``.
        swath_begin: shape (V + 1,).
    """

    states: np.ndarray
    parents: np.ndarray
    actions: np.ndarray
    durations: np.ndarray
    swath: np.ndarray
    swath_begin: np.ndarray

    def __len__(self) -> int:
        return int(self.states.shape[0])

    def edge(self, v: int) -> np.ndarray:
        """The states along the edge into vertex ``v`` (parent first, v last), shape (k, n)."""
        p = int(self.parents[v])
        if p < 0:
            return self.states[v:v + 1].copy()
        inner = self.swath[int(self.swath_begin[v]):int(self.swath_begin[v + 1])]
        return np.vstack([self.states[p:p + 1], inner, self.states[v:v + 1]])


@dataclass(frozen=True)
class PlanResult:
    """What a planner returns.

    Attributes:
        solved: a plan is returned; it was re-simulated from x_I and re-checked by the validity
            checker (Section 14.3.4, step 5).
        exact: the re-simulated plan ends inside X_G (an approximate plan ends at the point of the
            graph nearest X_G).
        controls: the action trajectory, a list of ``(u, duration)`` pairs (pass it to
            :func:`kinoplan.simulate`).
        trajectory: the re-simulated state trajectory (a :class:`kinoplan.Trajectory`).
        cost: the plan's duration (+inf when not solved).
        time: seconds of planning.
        goal_distance: ``Goal.distance`` of the final state (0 for an exact plan).
        stats: iterations, nodes, swath_points, propagations, collision_checks, splits,
            rejected_solutions, goal_shots, time.
        solutions: every verified solution in the order found, shape (k, 2): (time, cost); anytime
            planners record each improvement.
        tree: the search graph (:class:`PlanTree`).
        message: why the planner stopped.
        planner: the planner's name.
    """

    solved: bool
    exact: bool
    controls: List[Tuple[np.ndarray, float]]
    trajectory: Trajectory
    cost: float
    time: float
    goal_distance: float
    stats: Dict[str, float]
    solutions: np.ndarray
    tree: PlanTree
    message: str
    planner: str = ""

    def __bool__(self) -> bool:
        return bool(self.exact)


class _ProgressBar:
    """A one-line progress bar on stderr: elapsed time against the limit, iterations, nodes, and
    the distance to the goal or the best cost."""

    def __init__(self, planner: str, stream: Any = None) -> None:
        self.planner = planner
        self.stream = stream if stream is not None else sys.stderr
        self.width = 24

    def __call__(self, p: Dict[str, Any]) -> None:
        limit = p["time_limit"]
        fraction = 1.0 if p["finished"] or not math.isfinite(limit) else min(1.0, p["time"] / limit)
        filled = int(round(self.width * fraction))
        bar = "#" * filled + "." * (self.width - filled)
        if math.isfinite(p["best_cost"]):
            where = f"cost {p['best_cost']:.3g}"
        elif math.isfinite(p["goal_distance"]):
            where = f"to goal {p['goal_distance']:.3g}"
        else:
            where = ""
        line = (f"\r{self.planner} [{bar}] {p['time']:.2f} s  {p['iterations']} it  "
                f"{p['nodes']} nodes  {where}")
        self.stream.write(line.ljust(80))
        if p["finished"]:
            self.stream.write("\n")
        self.stream.flush()


def plan(
    scenario: Any,
    planner: str = "rrt",
    time_limit: Optional[float] = 1.0,
    seed: int = 0,
    progress: Union[bool, Callable[[Dict[str, Any]], None]] = False,
    system: Any = None,
    **options: Any,
) -> PlanResult:
    """Plan the problem of a :class:`kinoplan.Scenario` (Formulation 14.1) with a sampling-based planner.

    Args:
        scenario: the problem: system, world, robot, start x_I, goal region X_G, bounds.
        planner: one of :data:`PLANNERS`: ``"rrt"`` (the RDT of Figure 14.19, best control of U_d
            over Delta t), ``"rrt-random"`` (one random control per extension), ``"birrt"``
            (bidirectional, the gap closed by re-simulation), ``"rrt-rc"`` (resolution complete:
            Delta t and U_d refined in the zig-zag of Figure 14.7), ``"sst"`` (Stable Sparse RRT,
            anytime), ``"est"``, ``"potential"`` (randomized potential field), and for systems
            with an exact steering function (Dubins, Reeds-Shepp, Balkcom-Mason, double
            integrator) ``"rrt-steer"``, ``"prm-steer"``, ``"rrt*-steer"`` (anytime); for chains of
            integrators of order 1 to 3 (the point mass, the triple integrator) ``"lattice"`` (A* on the
            integrator lattice of Section 14.4.1 and Exercise 2; ``lattice_subdivisions=M`` makes
            the speed-adaptive lattice of Implementation 10), and for the two-link arm
            ``"lattice"`` plans on the acceleration lattice of Figure 14.15 (grid accelerations
            whose torques stay within the limits along each edge); for any system ``"cell"`` (cell-based search, Figure
            14.17: at most one vertex per cell of a cubical partition of X), ``"cell-backward"`` (from
            X_G in reverse time) and ``"cell-bidirectional"`` (from both ends, the gap closed by
            the steering function where there is one); for the simple car
            (Dubins, Reeds-Shepp or continuous speeds) ``"lattice-primitives"`` (weighted A* or
            ARA* on a motion-primitive lattice over the world rasterised in the start's frame,
            Section 14.2.3; docs/planners.md); for the second-order car ``"maneuver-automaton"``
            (the car with gears as a maneuver automaton, Figure 14.8: trims and maneuvers searched
            over X x M, reversing only through the stopped car).
        time_limit: seconds of planning (> 0; ``None``: the scenario's own time limit, else 1 s).
        seed: the seed of the planner's random numbers; the same seed gives the same plan (unless
            the time limit cuts the run short).
        progress: ``True`` for a progress bar on stderr, or a callable receiving a dict (iterations,
            nodes, time, time_limit, best_cost, goal_distance, finished) about every
            ``progress_interval`` seconds; an exception from it stops the planner and is raised.
            Ctrl-C stops the planner too (KeyboardInterrupt).
        system: plan for this system instead of the scenario's (same world, robot, start, goal and
            bounds): a Python object with ``f(x, u)`` (NumPy vectors in and out), ``state_dim``,
            ``action_dim``, ``action_lower``, ``action_upper``, and optionally ``angle_mask``,
            ``state_names``, ``action_names`` and ``configuration(x)`` (default: the first
            coordinates the robot reads, (x, y, theta)). Each evaluation of f is a Python call
            (one state at a time): correct, but much slower than a built-in system. 2-D worlds only.
        **options: planner options, see :data:`OPTIONS`: ``max_iterations``, ``goal_bias`` (in [0, 1]),
            ``primitive_duration`` (Delta t, a multiple of ``step``), ``step`` (integration step h),
            ``max_candidates``, ``grid_candidates``, ``random_controls``, ``obstacle_fraction``, ``clip_at_sample``, ``swath_stride``, ``curve_metric``, ``curve_candidates``, ``block_sum_metric``,
            ``goal_steer`` (in [0, 1]), ``progress_interval``; SST: ``selection_radius``, ``pruning_radius``; anytime
            planners: ``stop_at_first_solution``; steering planners: ``max_edge_duration``; EST:
            ``density_cell_size``; birrt: ``connection_tolerance``; rrt-rc:
            ``resolution_iterations``, ``max_models``; lattice: ``lattice_search`` (0 A*, 1 Dijkstra,
            2 breadth-first), ``max_refinements``, ``lattice_subdivisions`` (1: uniform; M > 1: the
            speed-adaptive lattice, steps down to Delta t / M), ``lattice_action_levels`` (K in
            [1, 64]: U_d = {-K..K} a_i / K; 0: automatic, 1 for integrators, 4 for an arm); cell: ``cells_per_axis``, ``max_refinements``;
            lattice-primitives: ``lattice_headings`` (a multiple of 4), ``lattice_resolution`` (m,
            0: automatic), ``lattice_weight`` (>= 1), ``lattice_reverse_cost`` (>= 1),
            ``lattice_anytime``, ``max_refinements``.
            docs/planners.md describes each.

    Returns:
        A :class:`PlanResult`; true in a boolean context when the plan reaches X_G.

    Raises:
        ValueError: unknown planner or option, bad option value (non-positive time limit, ...), a
            planner that does not apply to the scenario's system.
        TypeError: a value of the wrong type.
    """
    if not isinstance(scenario, _core.Scenario):
        raise TypeError(f"plan: scenario must be a kinoplan.Scenario, got {type(scenario).__name__}")
    if not isinstance(planner, str):
        raise TypeError(f"plan: planner must be a string, got {type(planner).__name__}")
    if planner not in PLANNERS:
        raise ValueError(f"plan: unknown planner '{planner}' (known: {', '.join(PLANNERS)})")
    if time_limit is None:
        time_limit = scenario.time_limit if scenario.time_limit is not None else 1.0
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float, np.integer, np.floating)):
        raise TypeError(f"plan: time_limit must be a number, got {type(time_limit).__name__}")
    time_limit = float(time_limit)
    if not time_limit > 0:  # NaN included
        raise ValueError(f"plan: time_limit must be positive, got {time_limit}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"plan: seed must be an integer, got {type(seed).__name__}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"plan: seed must lie in [0, 2**64), got {seed}")
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"plan: unknown option '{unknown[0]}' (known: seed, time_limit, {', '.join(OPTIONS)})")
    if progress is True:
        callback: Optional[Callable[[Dict[str, Any]], None]] = _ProgressBar(planner)
    elif progress is False or progress is None:
        callback = None
    elif callable(progress):
        callback = progress
    else:
        raise TypeError("plan: progress must be a bool or a callable")
    raw = _core._plan(scenario, planner, int(seed), time_limit, dict(options), callback, system)
    names = tuple(getattr(system if system is not None else scenario.system, "state_names", ()))
    trajectory = Trajectory(t=np.asarray(raw["t"]), x=np.asarray(raw["x"]), u=np.asarray(raw["u"]),
                            state_names=names)
    controls = [(np.array(u), float(d)) for u, d in zip(raw["control_actions"], raw["control_durations"])]
    tree = PlanTree(states=np.asarray(raw["tree_states"]), parents=np.asarray(raw["tree_parents"]),
                    actions=np.asarray(raw["tree_actions"]), durations=np.asarray(raw["tree_durations"]),
                    swath=np.asarray(raw["tree_swath"]), swath_begin=np.asarray(raw["tree_swath_begin"]))
    return PlanResult(solved=bool(raw["solved"]), exact=bool(raw["exact"]), controls=controls, trajectory=trajectory,
                      cost=float(raw["cost"]), time=float(raw["time"]), goal_distance=float(raw["goal_distance"]),
                      stats=dict(raw["stats"]), solutions=np.asarray(raw["solutions"]).reshape(-1, 2), tree=tree,
                      message=str(raw["message"]), planner=planner)

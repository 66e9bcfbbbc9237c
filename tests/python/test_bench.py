"""The installed kinoplan-bench console command runs and exports its measurements."""

import json
import math
import os
import shutil
import subprocess
import sys

import pytest


def _bench():
    path = shutil.which("kinoplan-bench", path=os.path.dirname(sys.executable))
    if path is None:
        pytest.fail("kinoplan-bench is not installed next to the Python interpreter")
    return path


def test_integrate_exports_json_and_csv(tmp_path):
    json_path, csv_path = tmp_path / "r.json", tmp_path / "r.csv"
    result = subprocess.run(
        [_bench(), "integrate", "--repeats", "3", "--scale", "0.05", "--json", str(json_path),
         "--csv", str(csv_path), "--quiet"],
        capture_output=True, text=True, check=True,
    )
    assert "unicycle" in result.stdout
    data = json.loads(json_path.read_text())
    problems = {row["problem"]: row for row in data["results"]}
    compared = {
        "unicycle (13.18)",
        "pendulum (13.65)",
        "simple car (13.15)",
        "car, 3 trailers (13.19)",
        "rigid body 3-D (13.105)",
    }
    assert compared == {name for name, row in problems.items() if row["baseline"]}
    assert len(problems) > len(compared)  # and the rest of the catalog, ours only
    for name, row in problems.items():
        assert row["kinoplan"] > 0 and row["repeats"] == 3
        if name in compared:
            assert row["baseline_value"] > 0
            # Same RK4, same step, same steps: the two libraries compute the same trajectory.
            assert row["agreement"] < 1e-8
        else:  # a model only kinoplan has
            assert row["baseline_value"] is None and row["ratio"] is None
    assert csv_path.read_text().splitlines()[0].startswith("suite,problem,metric")


def test_bad_arguments_are_usage_errors():
    result = subprocess.run([_bench(), "integrate", "--repeats", "x"], capture_output=True, text=True)
    assert result.returncode == 2
    assert "--repeats needs a positive number" in result.stderr
    result = subprocess.run([_bench(), "nosuch"], capture_output=True, text=True)
    assert result.returncode == 2 and "unknown suite" in result.stderr


def _parse_ompl_log(text):
    """A parser of the OMPL benchmark log format, written from its documented grammar
    (https://ompl.kavrakilab.org/benchmark.html, "The benchmark logfile format"); returns the
    experiment's preamble fields and, per planner, its run properties and run rows."""
    lines = text.split("\n")
    assert lines[-1] == "", "the log ends with an end of line"
    pos = 0

    def take():
        nonlocal pos
        line = lines[pos]
        pos += 1
        return line

    def peek():
        return lines[pos]

    def multi_line():
        assert take() == "<<<|"
        out = []
        while peek() != "|>>>":
            out.append(take())
        take()
        return out

    def number_with_suffix(suffix):
        line = take()
        assert line.endswith(suffix), (line, suffix)
        return line[: -len(suffix)]

    log = {}
    if " version " in peek():
        log["library"], log["version"] = take().split(" version ")
    line = take()
    assert line.startswith("Experiment ")
    log["experiment"] = line[len("Experiment "):]
    if peek().endswith(" experiment properties"):
        for _ in range(int(number_with_suffix(" experiment properties"))):
            take()
    line = take()
    assert line.startswith("Running on ")
    line = take()
    assert line.startswith("Starting at ")
    log["setup"] = multi_line()
    if peek() == "<<<|":
        log["cpuinfo"] = multi_line()
    log["seed"] = int(number_with_suffix(" is the random seed"))
    log["time_limit"] = float(number_with_suffix(" seconds per run"))
    log["memory_limit"] = float(number_with_suffix(" MB per run"))
    if peek().endswith(" runs per planner"):
        log["runs"] = int(number_with_suffix(" runs per planner"))
    log["total_time"] = float(number_with_suffix(" seconds spent to collect the data"))
    if peek().endswith(" enum type"):
        for _ in range(int(number_with_suffix(" enum type"))):
            assert "|" in take()
    planners = {}
    for _ in range(int(number_with_suffix(" planners"))):
        name = take()
        common = {}
        for _ in range(int(number_with_suffix(" common properties"))):
            key, value = take().split(" = ", 1)
            common[key] = value
        properties = []
        for _ in range(int(number_with_suffix(" properties for each run"))):
            *words, kind = take().split(" ")
            assert kind in ("BOOLEAN", "INTEGER", "REAL")
            properties.append((" ".join(words), kind))
        rows = []
        for _ in range(int(number_with_suffix(" runs"))):
            line = take()
            assert line.endswith("; ")
            cells = line[:-2].split("; ")
            assert len(cells) == len(properties)
            row = {}
            for (prop, kind), cell in zip(properties, cells):
                if cell in ("", "nan"):
                    row[prop] = None
                elif cell == "inf":
                    row[prop] = float("inf")
                elif kind == "BOOLEAN":
                    assert cell in ("0", "1")
                    row[prop] = cell == "1"
                elif kind == "INTEGER":
                    row[prop] = int(cell)
                else:
                    row[prop] = float(cell)
            rows.append(row)
        if peek() != ".":  # optional progress properties
            for _ in range(int(number_with_suffix(" progress properties for each run"))):
                take()
            for _ in range(int(number_with_suffix(" runs"))):
                take()
        assert take() == "."
        planners[name] = {"common": common, "properties": properties, "runs": rows}
    log["planners"] = planners
    assert pos == len(lines) - 1, "nothing after the last planner"
    return log


def test_plan_writes_ompl_logs_json_and_rechecks_every_plan(tmp_path):
    out = tmp_path / "plan"
    result = subprocess.run(
        [_bench(), "plan", "--suite", "cars", "--runs", "1", "--time-limit", "0.5", "--planners",
         "rrt,ompl:RRT", "--out", str(out), "--quiet"],
        capture_output=True, text=True, check=True,
    )
    assert "| scenario | planner |" in result.stdout
    data = json.loads((out / "results.json").read_text())
    assert data["sst_radii"] is None  # each side's defaults
    assert data["ompl_metric"] == "compound"  # OMPL's own distance unless --ompl-metric ours
    scenarios = [s["name"] for s in data["scenarios"]]
    assert {"parallel_parking", "bug_trap", "narrow_corridor", "parallel_parking_trailer"} <= set(scenarios)
    pairs = {(row["scenario"], row["planner"]) for row in data["summary"]}
    assert pairs == {(s, p) for s in scenarios for p in ("rrt", "ompl:RRT")}
    assert {r["scenario"] for r in data["ratios"]} == set(scenarios)  # OMPL RRT / our rrt, per scenario
    for ratio in data["ratios"]:
        low, high = ratio["ratio_ci95"]
        if ratio["ratio"] is not None:
            # One run a side: every bootstrap resample is that run, so the interval is the ratio itself.
            assert low == pytest.approx(ratio["ratio"]) and high == pytest.approx(ratio["ratio"])
        else:
            assert low is None and high is None
    for run in data["runs"]:
        assert run["planner"] in ("rrt", "ompl:RRT")
        if run["success"]:
            # A success is a plan claimed exact whose independent re-simulation is valid and ends in X_G.
            assert run["exact"] and run["recheck_valid"] and run["recheck_in_goal"]
            assert 0 < run["first_solution_time"] <= run["time"] + 1e-9
            assert run["cost"] > 0
    for row in data["summary"]:
        successes = [r for r in data["runs"]
                     if r["scenario"] == row["scenario"] and r["planner"] == row["planner"] and r["success"]]
        assert row["successes"] == len(successes)
        failed = [r for r in data["runs"] if r["scenario"] == row["scenario"] and r["planner"] == row["planner"]
                  and r["exact"] and not r["success"]]
        assert row["recheck_failures"] == len(failed)
    for scenario in data["scenarios"]:
        log = _parse_ompl_log((out / scenario["log"]).read_text())
        assert log["time_limit"] == 0.5 and log.get("runs") == 1
        assert set(log["planners"]) == {"kinoplan_rrt", "control_RRT"}
        for planner in log["planners"].values():
            names = [name for name, _ in planner["properties"]]
            for required in ("time", "solved", "approximate solution", "solution length", "graph states"):
                assert required in names
            (run,) = planner["runs"]
            assert run["time"] > 0 and run["graph states"] >= 1
            if run["verified exact solution"]:
                assert run["solved"] and not run["approximate solution"] and run["correct solution"]


def test_plan_bad_arguments_are_usage_errors(tmp_path):
    for args, message in [
        (["--suite", "nosuch"], "--suite must be"),
        (["--suite", "cars", "--planners", "rrt,nosuch"], "unknown planner 'nosuch'"),
        (["--suite", "cars", "--planners", "ompl:Nope"], "unknown OMPL planner"),
        (["--suite", "cars", "--runs", "0"], "--runs needs a positive whole number"),
        (["--suite", "cars", "--time-limit", "-1"], "--time-limit must be positive"),
        (["--suite", "cars", "--frobnicate"], "unknown option"),
        (["--suite", "cars", "--set", "nosuch=1"], "--set: unknown option 'nosuch'"),
        (["--suite", "cars", "--set", "max_candidates=2.5"], "--set: option max_candidates needs an integer"),
        (["--suite", "cars", "--set", "max_iterations=-3"], "--set: option max_iterations needs a non-negative"),
        (["--suite", "cars", "--set", "clip_at_sample=2"], "--set: option clip_at_sample needs 0, 1, true or false"),
        (["--suite", "cars", "--set", "goal_bias=0.1x"], "--set: option goal_bias needs a number"),
        (["--suite", "cars", "--set", "goal_bias"], "--set needs KEY=VALUE items"),
        (["--suite", "cars", "--sst-radii", "0.6"], "--sst-radii needs two numbers A,B"),
        (["--suite", "cars", "--sst-radii", "0.6,-1"], "--sst-radii: both radii must be positive"),
        (["--suite", "cars", "--sst-radii", "0.6,x"], "--sst-radii needs a number, got 'x'"),
        (["--suite", "cars", "--ompl-metric", "l1"], "--ompl-metric must be compound or ours, got 'l1'"),
        ([], "--suite is required"),
    ]:
        result = subprocess.run([_bench(), "plan", *args, "--out", str(tmp_path)], capture_output=True, text=True)
        assert result.returncode == 2, args
        assert message in result.stderr, (args, result.stderr)


def _half_of_runs(values):
    """The ceil(N/2)-th smallest of N values that may be infinite: what half of the runs attain."""
    return sorted(values)[(len(values) - 1) // 2]


def test_plan_anytime_records_cost_over_time_and_compares_with_ompl_sst(tmp_path):
    out = tmp_path / "anytime"
    result = subprocess.run(
        [_bench(), "plan", "--suite", "dynamics", "--scenarios", "point_mass_polygons", "--planners",
         "sst,ompl:SST", "--runs", "2", "--time-limit", "1", "--anytime", "--set", "clip_at_sample=true",
         "--sst-radii", "0.6,0.3", "--ompl-metric", "ours", "--out", str(out), "--quiet"],
        capture_output=True, text=True, check=True,
    )
    assert "OMPL SST cost C reached by half its runs" in result.stdout
    assert "OMPL SST cost C reached by half its runs" in (out / "summary.md").read_text()
    log = (out / "point_mass_polygons.log").read_text()
    assert "SST radii: selection 0.6, pruning 0.3 (both)" in log
    assert "OMPL metric: ours (Topology::distance)" in log
    data = json.loads((out / "results.json").read_text())
    assert data["anytime_mode"] and data["our_options"] == "clip_at_sample=true"
    assert data["sst_radii"] == [0.6, 0.3]
    assert data["ompl_metric"] == "ours"
    runs = data["runs"]
    assert {r["planner"] for r in runs} == {"sst", "ompl:SST"} and len(runs) == 4
    for run in runs:
        solutions = run["solutions"]  # every improvement, [time, cost]
        times = [t for t, _ in solutions]
        costs = [c for _, c in solutions]
        assert all(a <= b for a, b in zip(times, times[1:])), run
        assert all(a >= b for a, b in zip(costs, costs[1:])), run
        assert all(0 <= t <= run["time"] + 1e-6 for t in times), run
        if run["success"]:
            assert solutions, run
            # The last improvement is the plan returned (ours: re-checked independently; OMPL's
            # SST: its best cost read within the run, the duration of the path it returns).
            assert abs(costs[-1] - run["cost"]) <= 1e-9 * run["cost"], run
            assert run["first_solution_time"] == times[0]
    assert data["anytime"]["ompl_cost_source"].startswith("within each run")
    assert data["anytime"]["statistic"].startswith("C = the ceil(N/2)-th smallest final cost")
    (summary,) = data["anytime"]["scenarios"]
    assert summary["scenario"] == "point_mass_polygons"
    ompl_runs = [r for r in runs if r["planner"] == "ompl:SST"]
    assert summary["ompl_sst_successes"] == sum(r["success"] for r in ompl_runs) and summary["ompl_sst_runs"] == 2
    reference = _half_of_runs([r["cost"] if r["success"] else math.inf for r in ompl_runs])
    if math.isinf(reference):
        assert summary["ompl_sst_reference_cost"] is None
        return
    assert summary["ompl_sst_reference_cost"] == pytest.approx(reference)

    def reach(run):
        if not run["success"]:
            return math.inf
        return next((t for t, c in run["solutions"] if c <= reference * (1 + 1e-9)), math.inf)

    (ours,) = summary["planners"]
    assert ours["planner"] == "sst" and ours["runs"] == 2
    our_times = [reach(r) for r in runs if r["planner"] == "sst"]
    ompl_times = [reach(r) for r in runs if r["planner"] == "ompl:SST"]
    assert ours["runs_reached"] == sum(math.isfinite(t) for t in our_times)
    # OMPL SST reaches its own C in half of its runs by construction.
    assert math.isfinite(_half_of_runs(ompl_times))
    for reported, expected in [(ours["time_to_reach"], _half_of_runs(our_times)),
                               (summary["ompl_sst_time_to_reach"], _half_of_runs(ompl_times))]:
        if math.isfinite(expected):
            assert reported == pytest.approx(expected)
        else:
            assert reported is None
    if math.isfinite(_half_of_runs(our_times)):
        assert ours["ratio"] == pytest.approx(_half_of_runs(ompl_times) / _half_of_runs(our_times))
    log = _parse_ompl_log((out / "point_mass_polygons.log").read_text())
    for name, planner in log["planners"].items():
        names = [prop for prop, _ in planner["properties"]]
        assert "best cost" in names and "solution count" in names
        planner_runs = [r for r in runs if r["planner"] == ("sst" if name == "kinoplan_sst" else "ompl:SST")]
        for row, run in zip(planner["runs"], planner_runs):
            assert row["solution count"] == len(run["solutions"])

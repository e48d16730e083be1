"""A results file's scores in rliable's layout (google-research/rliable).

rliable's functions (``rliable.library.get_interval_estimates``,
``rliable.metrics.aggregate_iqm``, ``probability_of_improvement``,
``library.create_performance_profile``) take a dict ``{algorithm: array of shape (num_runs,
num_tasks)}``. :func:`to_rliable` builds it from a results file: a task is a plant (the
columns, in the order the file first holds the plants), an algorithm is a configuration
present on every plant (a trigger rule and its parameter, ``"paper:0.01"``, led by its learner
unless ``dhdp``: ``"lqr paper:0"``), a row is a seed (runs in seed order). This is what
``edhdp plot`` aggregates (``FILE-aggregates.json``, ``FILE-profile-*.svg``; docs/sweeps.md).
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Union

import numpy as np

#: The scores :func:`to_rliable` gives, by name: what each run scores.
METRICS = {
    "success": "1 if the run succeeded, else 0 (higher is better)",
    "budget": "(max_trials - trials + 1) / max_trials if the run succeeded, else 0 "
    "(the share of the trial budget left at success; higher is better)",
    "trials": "trials to success, inf without success (lower is better)",
    "cycles": "critic + actor training cycles of a run that succeeded, inf without "
    "success (lower is better; absent from a file of schema 2)",
}


def configuration(cell: Mapping[str, Any]) -> str:
    """A cell's configuration: its trigger, led by its learner unless ``dhdp``."""
    config = cell["config"]
    trigger = config.get("trigger")
    if trigger is None:  # schema 1: the paper's rule at β
        trigger = f"paper:{config['beta']}"
    learner = config.get("learner", "dhdp")
    return trigger if learner == "dhdp" else f"{learner} {trigger}"


def _score(metric: str, cell: Mapping[str, Any], metrics: Mapping[str, Any]) -> float:
    success = bool(metrics["success"])
    if metric == "success":
        return 1.0 if success else 0.0
    if metric == "budget":
        budget = float(cell["config"]["max_trials"])
        if not success or budget <= 0:
            return 0.0
        return min(1.0, max(0.0, (budget - float(metrics["trials"]) + 1) / budget))
    if metric == "trials":
        return float(metrics["trials"]) if success else float("inf")
    # cycles
    critic, actor = metrics.get("critic_cycles"), metrics.get("actor_cycles")
    if critic is None or actor is None:
        raise ValueError(
            "metric 'cycles': a run has no training cycles (a results file of schema 2, "
            "written before they were recorded); rerun its sweep"
        )
    return float(critic + actor) if success else float("inf")


def to_rliable(
    results: Union[Mapping[str, Any], str, "os.PathLike[str]"], metric: str = "budget"
) -> dict[str, np.ndarray]:
    """The scores of ``results`` in rliable's layout: ``{configuration: array (num_runs,
    num_tasks)}``.

    ``results`` is a results file as a dict (what :func:`edhdp.sweep` returns) or its path.
    ``metric`` is one of :data:`METRICS`: ``"success"`` and ``"budget"`` are higher-better,
    as rliable's aggregates assume; ``"trials"`` and ``"cycles"`` are lower-better, ``inf``
    without success: for rliable's performance profiles pass ``{k: -v}`` and ``-tau``, or
    count ``v <= tau`` yourself (what ``edhdp plot`` draws). Columns are the plants in the
    order the file first holds them; only configurations on every plant are included.
    Raises ``ValueError`` for an unknown metric, for one configuration in two cells of one
    plant, when a configuration's plants hold different numbers of runs (rliable's array is
    rectangular), or for cycles a file did not record.
    """
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r} (metrics: {', '.join(METRICS)})")
    doc: Mapping[str, Any]
    if isinstance(results, (str, os.PathLike)):
        with open(results, encoding="utf-8") as f:
            doc = json.load(f)
    else:
        doc = results
    cells = doc["cells"]
    plants: list[str] = []
    names: list[str] = []
    by_key: dict[tuple[str, str], Mapping[str, Any]] = {}
    for cell in cells:
        plant, name = cell["config"]["plant"], configuration(cell)
        if plant not in plants:
            plants.append(plant)
        if name not in names:
            names.append(name)
        if (plant, name) in by_key:
            raise ValueError(
                f"two cells of {name} on {plant}: one cell per configuration and plant"
            )
        by_key[(plant, name)] = cell
    out: dict[str, np.ndarray] = {}
    for name in names:
        found = [by_key.get((plant, name)) for plant in plants]
        columns = [c for c in found if c is not None and c["runs"]]
        if len(columns) < len(found):
            continue
        runs = {len(c["runs"]) for c in columns}
        if len(runs) != 1:
            raise ValueError(
                f"{name}: its plants hold different numbers of runs ({sorted(runs)}); "
                "rliable's score array is (num_runs, num_tasks)"
            )
        scores = [[_score(metric, c, r["metrics"]) for r in c["runs"]] for c in columns]
        out[name] = np.array(scores, dtype=float).T
    return out

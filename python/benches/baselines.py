"""The learners × plants table (docs/findings.md, "Against the learners people pick instead"):
dhdp, grhdp, idhp and lqr from the suite, and Stable-Baselines3's PPO and SAC through
:mod:`edhdp.baselines`, on the cart-pole and the pendulum under the ``physics`` protocol,
time-driven (``paper:0``) and under one event rule (``absolute:0.003``, a state rule every
learner answers).

    python python/benches/baselines.py                 # run what is missing, merge, print
    python python/benches/baselines.py --table         # merge what is there, print it

It needs the extra ``baselines`` (``pip install "./python[baselines]"``) for the SB3 rows.

- The suite's learners: one ``edhdp.sweep`` per learner, ``--rust-seeds`` seeds (100) per
  cell, into ``OUT/LEARNER.json`` (resumed: finished cells are kept). Their runs have the
  protocol's trial budget (5000-step trials within 1000), no step budget.
- Stable-Baselines3: one ``edhdp.evaluate`` per (algorithm, plant, rule, seed), each run
  capped at ``--budget`` environment steps (20,000) over all its trials, its shard file in
  ``WORK`` (``target/baselines``); a file that is there is not run again, so a stopped
  script resumes where it stopped. ``--jobs`` processes (2) run them, each with one torch
  thread, cell by cell: PPO before SAC, the pendulum before the cart-pole, the event rule
  before time-driven learning (the cheaper first). The library's merge joins the cells whose
  every shard is in into ``OUT/sb3-ALGORITHM.json`` (the library's merge); the others are named and left out.
- The table: for every (plant, learner, rule) cell, the success rate with its Wilson 95 %
  interval (the library's), how many runs succeed within the deep-RL rows' step budget (a
  run without a step budget that succeeds within it would have under it: the budget only
  cuts a run short), the trials of the successful runs (mean, counted from the run's start,
  and in brackets from the last re-draw where a run re-drew), their environment steps
  (median, every trial's steps counted), updates per step (mean over runs), ``J / J_LQR``
  (the median over runs of each run's cost over the LQR's on its seed), and CPU seconds per
  successful run (the cell's CPU time over its successes, so failed runs' time counts).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, Iterable, Optional

PLANTS = ("cartpole", "pendulum")
RULES = ("paper:0", "absolute:0.003")
RUST_LEARNERS = ("dhdp", "grhdp", "idhp", "lqr")
SB3_ALGORITHMS = ("PPO", "SAC")
PROTOCOL = "physics"


def slug(rule: str) -> str:
    """A rule as part of a file name."""
    return rule.replace(":", "-")


def shard_path(work: Path, algorithm: str, plant: str, rule: str, index: int, count: int) -> Path:
    """The file of one SB3 run: seed ``index`` (from 0) of ``count``."""
    return work / algorithm.lower() / f"{plant}-{slug(rule)}-{index + 1}-of-{count}.json"


def run_rust(out: Path, seeds: int, jobs: int) -> None:
    """The suite's learners, one resumed sweep each."""
    import edhdp

    for learner in RUST_LEARNERS:
        path = out / f"{learner}.json"
        start = time.time()
        edhdp.sweep(
            list(PLANTS),
            learner=learner,
            triggers=list(RULES),
            protocol=PROTOCOL,
            seeds=seeds,
            threads=jobs,
            out=path,
            resume=path.exists(),
        )
        print(f"{learner}: {path} ({time.time() - start:.0f} s)", flush=True)


def run_one(job: tuple[str, str, str, int, int, int, str]) -> tuple[str, float]:
    """One SB3 run (in a worker process): its shard file, written atomically by evaluate; none
    when the file is there by now (another script's run of the same cell: the frontier's
    time-driven cell is the table's)."""
    algorithm, plant, rule, index, count, budget, path = job
    if Path(path).exists():
        return path, 0.0
    import torch

    import edhdp
    import edhdp.baselines

    torch.set_num_threads(1)
    learner = getattr(edhdp.baselines, algorithm)()
    start = time.time()
    edhdp.evaluate(
        learner,
        plant,
        trigger=rule,
        protocol=PROTOCOL,
        seeds=count,
        shard=f"{index + 1}/{count}",
        step_budget=budget,
        out=Path(path),
    )
    return path, time.time() - start


def sb3_cells(algorithms: Iterable[str]) -> list[tuple[str, str, str]]:
    """The SB3 cells in the order they run: algorithm by algorithm (PPO, the fast one, first),
    the pendulum before the cart-pole, the event rule before time-driven learning (the
    cheaper first, so that a script stopped early leaves whole cells)."""
    return [(a, p, r) for a in algorithms for p in reversed(PLANTS) for r in reversed(RULES)]


def sb3_jobs(work: Path, seeds: int, budget: int, cells: Iterable[tuple[str, str, str]]) -> list[Any]:
    """The SB3 runs of ``cells`` (algorithm, plant, rule) whose files are not there yet, cell
    by cell."""
    todo = []
    for algorithm, plant, rule in cells:
        for index in range(seeds):
            path = shard_path(work, algorithm, plant, rule, index, seeds)
            if not path.exists():
                todo.append((algorithm, plant, rule, index, seeds, budget, str(path)))
    return todo


def run_sb3(
    work: Path, seeds: int, budget: int, jobs: int, cells: list[tuple[str, str, str]]
) -> None:
    """The SB3 runs of ``cells`` that are missing, on ``jobs`` processes."""
    todo = sb3_jobs(work, seeds, budget, cells)
    for job in todo:
        Path(job[-1]).parent.mkdir(parents=True, exist_ok=True)
    print(f"stable-baselines3: {len(todo)} run(s) to go on {jobs} process(es)", flush=True)
    if not todo:
        return
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for done, future in enumerate(as_completed([pool.submit(run_one, j) for j in todo]), 1):
            path, seconds = future.result()
            print(f"[{done}/{len(todo)}] {path} ({seconds:.0f} s)", flush=True)


def merge_cells(
    work: Path, seeds: int, cells: list[tuple[str, str, str]], target: Path, name: str
) -> bool:
    """The finished ones of ``cells`` (every shard in) into ``target`` (``write_merged``); the
    cells still missing runs are named, and left out. Whether any cell was written."""
    files, missing = [], []
    for algorithm, plant, rule in cells:
        cell = [shard_path(work, algorithm, plant, rule, i, seeds) for i in range(seeds)]
        lacking = sum(1 for f in cell if not f.exists())
        if lacking:
            missing.append(f"{plant} {rule} ({lacking} of {seeds} runs to go)")
        else:
            files += cell
    if missing:
        print(f"{name}: not yet in: {'; '.join(missing)}")
    if not files:
        return False
    write_merged(files, target)
    print(f"{name}: {target}", flush=True)
    return True


def write_merged(files: list[Path], target: Path) -> None:
    """``files`` merged into ``target`` (replaced) with the library's merge (shards checked)
    and its atomic write, as ``edhdp.distributed`` uses them."""
    from edhdp import _edhdp

    merged = _edhdp.merge([f.read_text() for f in files])
    _edhdp.write_results(merged, str(target), True)


def merge_sb3(work: Path, out: Path, seeds: int, algorithms: list[str]) -> None:
    """Each algorithm's finished cells into ``OUT/sb3-ALGORITHM.json``."""
    for algorithm in algorithms:
        target = out / f"sb3-{algorithm.lower()}.json"
        merge_cells(work, seeds, sb3_cells([algorithm]), target, f"sb3:{algorithm}")


def wilson(cell: dict[str, Any]) -> str:
    """``k/n [lo, hi]`` from the cell's aggregate."""
    a = cell["aggregate"]
    lo, hi = a["success_ci95"]
    return f"{a['successes']}/{a['runs']} [{lo:.2f}, {hi:.2f}]"


def number(v: Optional[float], digits: int = 1) -> str:
    """A number for the table, ``–`` for none."""
    if v is None:
        return "–"
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    return f"{v:.{digits}f}"


def rate(v: float) -> str:
    """A share of the steps: three decimals, or two figures below 0.01."""
    return f"{v:.3f}" if v == 0 or v >= 0.01 else f"{v:.2g}"


def row(cell: dict[str, Any], budget: int) -> list[str]:
    """The table's row of one cell."""
    config, runs = cell["config"], cell["runs"]
    metrics = [r["metrics"] for r in runs]
    wins = [m for m in metrics if m["success"]]
    within = sum(1 for m in wins if m["steps"] <= budget)
    if config["learner"] == "lqr":
        ratio = f"1 (J = {statistics.median(m['cost'] for m in metrics):.3f})"
    else:
        ratio = number(cell["yardstick"]["median_ratio"])
    cpu = cell["timing"].get("cpu_seconds")
    trials = "–"
    if wins:
        trials = number(statistics.mean(m["trials"] for m in wins))
        since = statistics.mean(m.get("trials_since_redraw", m["trials"]) for m in wins)
        if any(m.get("redraws", 0) for m in wins):
            trials += f" ({number(since)})"
    return [
        config["plant"],
        config["learner"],
        f"`{config['trigger']}`",
        wilson(cell),
        f"{within}/{len(runs)}",
        trials,
        number(statistics.median(m["steps"] for m in wins), 0) if wins else "–",
        rate(statistics.mean(m["updates"] / m["steps"] for m in metrics if m["steps"])),
        ratio,
        number(cpu / len(wins), 3 if cpu / len(wins) < 1 else 1) if wins and cpu else "–",
    ]


def table(files: Iterable[Path], budget: int) -> str:
    """The markdown table of the cells of ``files``."""
    cells = []
    for path in files:
        cells.extend(json.loads(path.read_text())["cells"])
    order = {name: i for i, name in enumerate(RUST_LEARNERS + tuple(f"sb3:{a}" for a in SB3_ALGORITHMS))}
    cells.sort(
        key=lambda c: (
            PLANTS.index(c["config"]["plant"]) if c["config"]["plant"] in PLANTS else 99,
            order.get(c["config"]["learner"], 99),
            c["config"]["trigger"],
        )
    )
    head = [
        "plant",
        "learner",
        "rule",
        "success [Wilson 95 %]",
        f"within {budget:,} steps",
        "trials (since the last re-draw)",
        "steps to success",
        "updates per step",
        "J / J_LQR",
        "CPU s per success",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(row(c, budget)) + " |" for c in cells]
    return "\n".join(lines)


def at_least_one(parser: argparse.ArgumentParser, args: Any, names: Iterable[str]) -> None:
    """The options ``names`` each at least 1, or the parser's one-line error naming it."""
    for name in names:
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be at least 1")


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("results/learners/table"))
    parser.add_argument("--work", type=Path, default=Path("target/baselines"))
    parser.add_argument("--rust-seeds", type=int, default=100)
    parser.add_argument("--sb3-seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=20_000, help="SB3 runs' step budget")
    parser.add_argument("--jobs", type=int, default=2, help="processes (threads for Rust)")
    parser.add_argument(
        "--only", default="rust,ppo,sac", help="which rows to run: rust, ppo, sac (comma-separated)"
    )
    parser.add_argument(
        "--table", action="store_true", help="run nothing: merge the finished cells, print the table"
    )
    args = parser.parse_args(argv)
    at_least_one(parser, args, ("rust_seeds", "sb3_seeds", "budget", "jobs"))
    only = [w.strip().lower() for w in args.only.split(",") if w.strip()]
    unknown = sorted(set(only) - {"rust", "ppo", "sac"})
    if unknown:
        parser.error(f"--only: unknown {', '.join(unknown)} (rust, ppo, sac)")
    algorithms = [a for a in SB3_ALGORITHMS if a.lower() in only]
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.table:
        if "rust" in only:
            run_rust(args.out, args.rust_seeds, args.jobs)
        if algorithms:
            run_sb3(args.work, args.sb3_seeds, args.budget, args.jobs, sb3_cells(algorithms))
    if algorithms:
        merge_sb3(args.work, args.out, args.sb3_seeds, algorithms)
    print(table(sorted(args.out.glob("*.json")), args.budget))
    return 0


if __name__ == "__main__":
    sys.exit(main())

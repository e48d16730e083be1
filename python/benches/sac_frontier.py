"""SAC at matched gradient-step budgets (docs/findings.md, "SAC at matched gradient-step
budgets"): Stable-Baselines3's SAC through :mod:`edhdp.baselines` on one plant under the
``physics`` protocol, its gradient steps at the events of ``periodic:h`` against those of the
state rules ``relative``, ``absolute`` and ``etdhp`` and of the ``value`` rule on SAC's own
critic, each rule's threshold set so that it fires on about the same share of the steps.

    python python/benches/sac_frontier.py --pilot     # each rule's share of steps at its thresholds
    python python/benches/sac_frontier.py             # run what is missing, merge, plot, print
    python python/benches/sac_frontier.py --table     # merge what is there, plot, print

It needs the extra ``baselines`` (``pip install "./python[baselines]"``) and ``edhdp`` on
``PATH`` (or ``--edhdp``) for the plot.

- A run is :mod:`baselines`' SB3 run (``python/benches/baselines.py``): SB3's defaults, one
  torch thread, one gradient step per event once past ``learning_starts``, ``--budget``
  environment steps (20,000) over all its trials, seeds as the learners table's (``--seeds``
  of them, 5), a file per run in ``WORK`` (``target/baselines/sac``, where the table's runs
  are: the table's time-driven cell, ``paper:0``, is the frontier's point at one gradient
  step per step), skipped when it is there, so a stopped script resumes.
- ``--pilot`` runs each candidate threshold on the first seed for ``--pilot-steps`` (3,000)
  steps and prints the share of steps that were events: the thresholds of ``RULES`` come
  from it (a file per run in ``WORK/pilot``, merged into ``OUT/pilot.json``). A pilot is
  short: the share over a whole run differs, and the results say what it was (``updates per
  step``).
- The merged file, ``OUT/sac.json`` (``results/learners/sac-frontier``: every plant's finished
  cells), is drawn by ``edhdp plot`` (into ``WORK/plot``), and each plant's frontier and its
  verdict at matched budgets are copied beside it (``sac-PLANT-frontier.svg``, ``.md``): the
  committed figures, which a test draws again from the committed file.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baselines  # noqa: E402  (the table's runner, beside this script)

ALGORITHM = "SAC"
#: The frontier's rules on each plant: ``periodic:2``, half the gradient steps of time-driven
#: SAC, and each state rule and the value rule at the threshold whose pilot share of updates
#: is nearest one half (the pilot's command: the module's ``--pilot``; its shares in
#: docs/findings.md); ``paper:0``, time-driven, is the table's cell.
RULES = {
    "cartpole": (
        "paper:0",
        "periodic:2",
        "relative:0.3",
        "absolute:0.15",
        "etdhp:0.2",
        "value:0.1",
    ),
}
#: The pilot's candidate thresholds of every rule.
PILOT = {
    "relative": (0.1, 0.3, 1.0),
    "absolute": (0.03, 0.1, 0.15, 0.3),
    "etdhp": (0.1, 0.2, 0.3, 0.4),
    "value": (0.003, 0.01, 0.03, 0.1),
}


def cells(plant: str) -> list[tuple[str, str, str]]:
    """The frontier's cells on ``plant``, in the order they run (time-driven last: the
    dearest, and the table's)."""
    rules = sorted(RULES[plant], key=lambda r: r == "paper:0")
    return [(ALGORITHM, plant, r) for r in rules]


def pilot(work: Path, out: Path, plant: str, steps: int, jobs: int) -> Path:
    """Every candidate threshold on the first seed for ``steps`` steps (a file per run in
    ``WORK/pilot``), merged into ``OUT/pilot.json`` (committed: the thresholds' source), and
    their shares printed from it. The merged file."""
    todo, files = [], []
    for rule, thresholds in PILOT.items():
        for t in thresholds:
            trigger = f"{rule}:{t}"
            path = work / "pilot" / f"{plant}-{baselines.slug(trigger)}-{steps}.json"
            files.append(path)
            if not path.exists():
                todo.append((ALGORITHM, plant, trigger, 0, 1, steps, str(path)))
    (work / "pilot").mkdir(parents=True, exist_ok=True)
    print(f"pilot: {len(todo)} run(s) of {steps} steps to go on {jobs} process(es)", flush=True)
    if todo:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for path, seconds in pool.map(baselines.run_one, todo):
                print(f"{path} ({seconds:.0f} s)", flush=True)
    out.mkdir(parents=True, exist_ok=True)
    target = out / "pilot.json"
    baselines.write_merged(files, target)
    print("| rule | events per step | updates per step | steps |\n|---|---|---|---|")
    for cell in json.loads(target.read_text())["cells"]:
        m = cell["runs"][0]["metrics"]
        share, updates = m["events"] / m["steps"], m["updates"] / m["steps"]
        print(f"| `{cell['config']['trigger']}` | {share:.3f} | {updates:.3f} | {m['steps']:,} |")
    return target


def plot(edhdp: str, target: Path, work: Path) -> None:
    """``edhdp plot`` of the merged file into ``WORK/plot``, and each plant's frontier and its
    verdict (``STEM-PLANT-frontier.svg``, ``.md``) copied beside the file: what is committed.
    The rest of what ``plot`` draws (the events of the one ``paper`` rule, the aggregates across
    plants) stays in ``WORK``."""
    drawn = work / "plot"
    drawn.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [edhdp, "plot", str(target), "--out-dir", str(drawn)], check=True, stdout=subprocess.DEVNULL
    )
    for figure in sorted(drawn.glob(f"{target.stem}-*-frontier.*")):
        copy = target.parent / figure.name
        shutil.copyfile(figure, copy)
        print(f"wrote {copy}", flush=True)


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--plant", default="cartpole", choices=sorted(RULES))
    parser.add_argument("--out", type=Path, default=Path("results/learners/sac-frontier"))
    parser.add_argument("--work", type=Path, default=Path("target/baselines"))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budget", type=int, default=20_000, help="each run's step budget")
    parser.add_argument("--jobs", type=int, default=2, help="processes")
    parser.add_argument("--edhdp", default="edhdp", help="the edhdp program, for the plot")
    parser.add_argument("--pilot", action="store_true", help="only the pilot: shares of steps")
    parser.add_argument("--pilot-steps", type=int, default=3_000)
    parser.add_argument(
        "--table", action="store_true", help="run nothing: merge the finished cells, plot them"
    )
    args = parser.parse_args(argv)
    baselines.at_least_one(parser, args, ("seeds", "budget", "jobs", "pilot_steps"))
    if args.pilot:
        pilot(args.work, args.out, args.plant, args.pilot_steps, args.jobs)
        return 0
    if not args.table:
        baselines.run_sb3(args.work, args.seeds, args.budget, args.jobs, cells(args.plant))
    args.out.mkdir(parents=True, exist_ok=True)
    target = args.out / "sac.json"
    every = [c for plant in RULES for c in cells(plant)]
    if baselines.merge_cells(args.work, args.seeds, every, target, f"sb3:{ALGORITHM}"):
        plot(args.edhdp, target, args.work)
        print(baselines.table([target], args.budget))
    return 0


if __name__ == "__main__":
    sys.exit(main())

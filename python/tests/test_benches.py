"""The scripts of python/benches that make the committed learners table and SAC's frontier:
their cells, their merge of per-run files and their table, run here on a cheap Python learner
named as the SB3 rows are (the runs themselves need Stable-Baselines3)."""

import importlib.util
import json
import subprocess
import sys

import pytest

import edhdp

from conftest import ROOT

BENCHES = ROOT / "python" / "benches"


def script(name):
    """The module of python/benches/NAME.py."""
    sys.path.insert(0, str(BENCHES))
    try:
        spec = importlib.util.spec_from_file_location(name, BENCHES / f"{name}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    finally:
        sys.path.remove(str(BENCHES))


class Damped:
    """A fixed damping policy that names itself as SAC, with a value for the value rule."""

    learner_name = "sb3:SAC"

    def act(self, x):
        return [-2.0 * x[0] - 0.5 * x[1]]

    def value(self, x, u):
        return -1.0 - sum(v * v for v in x)


def run(path, trigger, index, count, plant="pendulum"):
    """One run of the cheap learner into ``path``, as the scripts' runs write theirs."""
    path.parent.mkdir(parents=True, exist_ok=True)
    edhdp.evaluate(
        Damped(), plant, trigger=trigger, protocol="physics", seeds=count,
        shard=f"{index + 1}/{count}", steps=200, step_budget=1000, out=path,
    )


def test_the_table_merges_finished_cells_and_names_the_others(tmp_path, capsys):
    baselines = script("baselines")
    work, out = tmp_path / "work", tmp_path / "out"
    out.mkdir()
    cells = [("SAC", "pendulum", "paper:0"), ("SAC", "pendulum", "absolute:0.003")]
    for index in range(2):
        run(baselines.shard_path(work, *cells[0], index, 2), "paper:0", index, 2)
    run(baselines.shard_path(work, *cells[1], 0, 2), "absolute:0.003", 0, 2)
    # Only the runs whose files are missing are still to go.
    todo = baselines.sb3_jobs(work, 2, 1000, cells)
    assert [(j[2], j[3]) for j in todo] == [("absolute:0.003", 1)]
    target = out / "sb3-sac.json"
    assert baselines.merge_cells(work, 2, cells, target, "sb3:SAC")
    assert "pendulum absolute:0.003 (1 of 2 runs to go)" in capsys.readouterr().out
    merged = json.loads(target.read_text())
    [cell] = merged["cells"]
    assert cell["config"]["learner"] == "sb3:SAC" and len(cell["runs"]) == 2
    # The merge is the bench of both seeds at once.
    whole = edhdp.evaluate(
        Damped(), "pendulum", protocol="physics", seeds=2, steps=200, step_budget=1000
    )
    assert [r["metrics"] for r in cell["runs"]] == [r["metrics"] for r in whole["cells"][0]["runs"]]
    table = baselines.table([target], 1000).splitlines()
    assert table[0].startswith("| plant | learner | rule | success [Wilson 95 %] |")
    assert table[2].startswith("| pendulum | sb3:SAC | `paper:0` | ")
    wins = sum(r["metrics"]["success"] for r in cell["runs"])
    assert f"| {wins}/2 [" in table[2]


def test_the_sac_frontier_runs_every_rule_it_names(tmp_path):
    frontier = script("sac_frontier")
    # Every rule of the frontier and of the pilot parses and runs on a learner with a value;
    # the time-driven cell, the table's, runs last.
    for plant, rules in frontier.RULES.items():
        assert frontier.cells(plant)[-1] == ("SAC", plant, "paper:0")
        assert any(r.startswith("periodic:") for r in rules)
        pilots = [f"{rule}:{t}" for rule, ts in frontier.PILOT.items() for t in ts]
        for trigger in list(rules) + pilots:
            edhdp.evaluate(Damped(), plant, trigger=trigger, seeds=1, steps=20)
    # A bad option is refused in one line, before any run.
    o = subprocess.run(
        [sys.executable, str(BENCHES / "sac_frontier.py"), "--seeds", "0"],
        capture_output=True, text=True,
    )
    assert o.returncode == 2 and "--seeds must be at least 1" in o.stderr


def test_the_sac_frontier_merges_and_draws_its_cells(tmp_path, edhdp_bin):
    # Every cell of the frontier at one seed (the cheap learner), merged and drawn: beside the
    # merged file only each plant's frontier and its verdict, as committed.
    frontier, baselines = script("sac_frontier"), script("baselines")
    work, out = tmp_path / "work", tmp_path / "out"
    for _, plant, rule in frontier.cells("cartpole"):
        run(baselines.shard_path(work, "SAC", plant, rule, 0, 1), rule, 0, 1, plant)
    o = subprocess.run(
        [
            sys.executable, str(BENCHES / "sac_frontier.py"), "--table", "--seeds", "1",
            "--work", str(work), "--out", str(out), "--budget", "1000", "--edhdp", edhdp_bin,
        ],
        capture_output=True, text=True,
    )
    assert o.returncode == 0, o.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["sac-cartpole-frontier.md", "sac-cartpole-frontier.svg", "sac.json"]
    verdict = (out / "sac-cartpole-frontier.md").read_text()
    header = verdict.splitlines()[0]
    assert header.startswith("| budget (periodic) | periodic |"), verdict
    for rule in ("relative", "absolute", "etdhp", "value", "paper"):
        assert f"| {rule} |" in header, verdict
    assert "| periodic:2 " in verdict, verdict
    # The table of the merged file, a row per rule.
    assert o.stdout.count("| cartpole | sb3:SAC |") == len(frontier.RULES["cartpole"])


def test_the_sac_frontier_pilot_merges_its_runs_into_one_file(tmp_path, capsys):
    # The pilot's runs (here the cheap learner's, already there, so none is run) are merged
    # into OUT/pilot.json, and each candidate's share of steps is printed from it.
    frontier, baselines = script("sac_frontier"), script("baselines")
    work, out = tmp_path / "work", tmp_path / "out"
    (work / "pilot").mkdir(parents=True)
    triggers = [f"{rule}:{t}" for rule, ts in frontier.PILOT.items() for t in ts]
    for trigger in triggers:
        path = work / "pilot" / f"cartpole-{baselines.slug(trigger)}-200.json"
        edhdp.evaluate(
            Damped(), "cartpole", trigger=trigger, protocol="physics", seeds=1,
            step_budget=200, out=path,
        )
    target = frontier.pilot(work, out, "cartpole", 200, 1)
    assert target == out / "pilot.json"
    merged = json.loads(target.read_text())["cells"]
    assert len(merged) == len(triggers)
    printed = capsys.readouterr().out
    assert "pilot: 0 run(s) of 200 steps to go" in printed
    for cell in merged:
        m = cell["runs"][0]["metrics"]
        assert m["steps"] == 200
        row = f"| `{cell['config']['trigger']}` | {m['events'] / 200:.3f} | {m['updates'] / 200:.3f} | 200 |"
        assert row in printed, printed

"""`edhdp.evaluate`: a learner written in Python under the suite's own protocol."""

import json
import subprocess

import pytest

import edhdp


class LqrPolicy:
    """The Rust `lqr` learner's gain as a Python policy: u = -K x, never learns."""

    def __init__(self, plant):
        self.k, _ = edhdp.lqr_gain(plant)

    def act(self, x):
        return [-sum(k * v for k, v in zip(row, x)) for row in self.k]


class Counting:
    """A policy that 'updates' at every call of learn, and records the calls."""

    def __init__(self, m=2):
        self.m = m
        self.resets, self.learns, self.failures = [], 0, 0

    def reset(self, seed):
        self.resets.append(seed)

    def act(self, x):
        return [-0.5 * x[0] - 1.0 * x[1]]

    def learn(self, x, u, r, x_next, failed):
        assert len(x) == self.m and len(u) == 1 and r >= 0 and len(x_next) == self.m
        self.learns += 1
        self.failures += bool(failed)
        return True


def test_a_python_lqr_policy_costs_what_the_rust_lqr_learner_costs(edhdp_bin, tmp_path):
    for plant in ["linear", "cartpole"]:
        got = edhdp.evaluate(LqrPolicy(plant), plant=plant, seeds=2, steps=400)
        [cell] = got["cells"]
        assert cell["config"]["learner"] == "python:test_evaluate.LqrPolicy"
        rust = edhdp.bench(plant, learner="lqr", seeds=2, steps=400)
        for mine, theirs in zip(cell["runs"], rust["cells"][0]["runs"]):
            j, j_rust = mine["metrics"]["cost"], theirs["metrics"]["cost"]
            assert abs(j - j_rust) <= 1e-12 * j_rust, (plant, j, j_rust)
            assert mine["lqr_cost"] == pytest.approx(j_rust, rel=1e-12)
            assert mine["metrics"]["updates"] == 0
        # Its yardstick is the regulator it copies.
        assert cell["yardstick"]["ratio"] == pytest.approx(1.0, rel=1e-12)


def test_a_learner_that_updates_at_every_event_shows_the_triggers_event_count():
    learner = Counting()
    got = edhdp.evaluate(learner, plant="linear", trigger="periodic:4", seeds=2, steps=100)
    [cell] = got["cells"]
    assert learner.resets == [0, 1]
    for run in cell["runs"]:
        m = run["metrics"]
        # periodic:4 over 100 steps: events at k = 0, 4, …, 96; learn at each but the first.
        assert m["events"] == 25 and m["updates"] == 24
    assert learner.learns == 48 and learner.failures == 0


def compared_with_rust(edhdp_bin, tmp_path, learner, name):
    """`learner`'s results (2 seeds of 300 steps on linear) written to `tmp_path / name`, and
    `edhdp compare` of the Rust lqr learner's bench with them: (the file, the comparison)."""
    mine, rust = tmp_path / name, tmp_path / "rust.json"
    edhdp.evaluate(learner, plant="linear", seeds=2, steps=300, out=str(mine))
    subprocess.run(
        [edhdp_bin, "bench", "--plant", "linear", "--learner", "lqr", "--seeds", "2",
         "--steps", "300", "--out", str(rust)],
        check=True,
        capture_output=True,
    )
    compared = subprocess.run(
        [edhdp_bin, "compare", str(rust), str(mine), "--time-threshold", "inf"],
        capture_output=True,
        text=True,
    )
    return mine, compared


def test_the_result_compares_with_a_rust_run(edhdp_bin, tmp_path):
    mine, o = compared_with_rust(edhdp_bin, tmp_path, LqrPolicy("linear"), "python.json")
    # The learner differs (a configuration change); the costs are the same to 1e-12.
    assert o.returncode == 3, o.stderr
    assert "config.learner" in o.stdout and "lqr" in o.stdout and "python:" in o.stdout
    assert json.loads(mine.read_text())["cells"][0]["config"]["learner"].startswith("python:")


def test_under_the_physics_protocol_failures_reach_learn():
    class Weak(Counting):
        def act(self, x):
            return [0.0]  # never pushes: the pole falls, trial after trial

    learner = Weak(m=4)
    got = edhdp.evaluate(learner, plant="cartpole", seeds=1, steps=500, max_trials=3)
    m = got["cells"][0]["runs"][0]["metrics"]
    assert m["trials"] == 3 and not m["success"]
    assert learner.failures == 3


def test_a_step_budget_caps_a_python_learner_s_steps():
    class Weak(Counting):
        def act(self, x):
            return [0.0]  # never pushes: the pole falls, trial after trial

    def falls(learner, **options):
        got = edhdp.evaluate(learner, plant="cartpole", seeds=1, steps=500, **options)
        return got["cells"][0]

    # Three failed trials take `spent` steps: a budget of `spent` ends the run at the third
    # failure as a limit of three trials does; one step more starts a fourth trial and stops it.
    three = falls(Weak(m=4), max_trials=3)
    m3 = three["runs"][0]["metrics"]
    spent = m3["steps"]
    assert m3["trials"] == 3 and not m3["success"] and "step_budget" not in three["config"]
    capped = falls(Weak(m=4), max_trials=100, step_budget=spent)
    assert capped["config"]["step_budget"] == spent
    assert capped["runs"][0]["metrics"] == m3
    learner = Weak(m=4)
    m = falls(learner, max_trials=100, step_budget=spent + 1)["runs"][0]["metrics"]
    assert (m["steps"], m["trials"], m["last_trial_steps"]) == (spent + 1, 4, 1)
    assert not m["success"] and not m["diverged"] and learner.failures == 3

    # On the linear plant (one trial): a budget the runs do not reach changes none of their
    # measurements; a smaller one cuts every run at it, without success.
    def metrics(**options):
        got = edhdp.evaluate(LqrPolicy("linear"), plant="linear", seeds=2, steps=400, **options)
        return [r["metrics"] for r in got["cells"][0]["runs"]]

    assert metrics(step_budget=400) == metrics()
    for m in metrics(step_budget=100):
        assert (m["steps"], m["trials"], m["success"]) == (100, 1, False)


def test_bad_learners_and_options_are_named():
    class Raises:
        def act(self, x):
            raise ZeroDivisionError("inside act")

    with pytest.raises(ZeroDivisionError, match="inside act"):
        edhdp.evaluate(Raises(), plant="linear", seeds=1, steps=10)

    class Wrong:
        def act(self, x):
            return [1.0, 2.0]

    with pytest.raises(ValueError, match="act: expected 1 number"):
        edhdp.evaluate(Wrong(), plant="linear", seeds=1, steps=10)
    with pytest.raises(ValueError, match="learner: expected an object with act"):
        edhdp.evaluate(object(), plant="linear")
    with pytest.raises(ValueError, match="needs the actor's output weights"):
        edhdp.evaluate(Counting(), plant="linear", trigger="paper:0.5")
    with pytest.raises(ValueError, match="unexpected keyword argument .nope."):
        edhdp.evaluate(Counting(), plant="linear", nope=1)


class Observing(Counting):
    """Counting, with observe: records every call of observe and learn, in order."""

    def __init__(self, m=2):
        super().__init__(m)
        self.calls = []

    def observe(self, x, u, r, x_next, failed):
        self.calls.append(("observe", x, u, r, x_next, failed))

    def learn(self, x, u, r, x_next, failed):
        self.calls.append(("learn", x, u, r, x_next, failed))
        return super().learn(x, u, r, x_next, failed)


def test_observe_sees_every_step_and_learn_still_only_the_events():
    learner = Observing()
    got = edhdp.evaluate(learner, plant="linear", trigger="periodic:4", seeds=1, steps=100)
    m = got["cells"][0]["runs"][0]["metrics"]
    # The same events and updates as without observe.
    assert m["events"] == 25 and m["updates"] == 24 and learner.learns == 24
    observed = [c for c in learner.calls if c[0] == "observe"]
    # Every transition of the run: from x(0) -> x(1) to x(98) -> x(99).
    assert len(observed) == 99
    for before, after in zip(observed, observed[1:]):
        assert after[1] == before[4]  # each starts where the last ended
    # At an event, observe comes first, with the transition learn gets.
    for i, call in enumerate(learner.calls):
        if call[0] == "learn":
            assert learner.calls[i - 1] == ("observe",) + call[1:]
    # The control is held between events: u only changes at k = 4, 8, ...
    us = [c[2] for c in observed]
    assert all(us[k] == us[k - 1] for k in range(1, 99) if k % 4 != 0)


def test_observe_sees_the_failed_transition_before_learn():
    class Weak(Observing):
        def act(self, x):
            return [0.0]

    learner = Weak(m=4)
    got = edhdp.evaluate(learner, plant="cartpole", seeds=1, steps=500, max_trials=2)
    m = got["cells"][0]["runs"][0]["metrics"]
    assert m["trials"] == 2 and not m["success"]
    failed = [i for i, c in enumerate(learner.calls) if c[5]]
    assert [learner.calls[i][0] for i in failed] == ["observe", "learn"] * 2
    # A failed trial of L steps: the L - 1 transitions between the states acted on, and the
    # failed one.
    assert sum(c[0] == "observe" for c in learner.calls) == m["steps"]


class Valued(Observing):
    """Observing, with a value of its own: records every call of value."""

    def __init__(self, m=2):
        super().__init__(m)
        self.values = []

    @staticmethod
    def of(x, u):
        return 1.0 + x[0] ** 2 + 2.0 * x[1] ** 2 + u[0] ** 2

    def value(self, x, u):
        self.values.append((x, u))
        return self.of(x, u)


def test_the_value_rule_asks_the_learner_s_value_at_the_state_and_the_last_event():
    rho = 0.5
    learner = Valued()
    got = edhdp.evaluate(learner, plant="linear", trigger=f"value:{rho}", seeds=1, steps=200)
    m = got["cells"][0]["runs"][0]["metrics"]
    observed = [c for c in learner.calls if c[0] == "observe"]
    xs = [observed[0][1]] + [c[4] for c in observed]  # x(0) .. x(199)
    us = [c[2] for c in observed]  # u(0) .. u(198): at step k the control held is u(k - 1)
    # The rule replayed: at k > 0, value(x(k), u(k-1)) then value(x(delta), u(k-1)), and an
    # event when they differ by more than rho |value(x(delta), u(k-1))|.
    asked, events, x_event = [], 1, xs[0]
    for k in range(1, 200):
        asked += [(xs[k], us[k - 1]), (x_event, us[k - 1])]
        now, then = (Valued.of(*a) for a in asked[-2:])
        if abs(now - then) > rho * abs(then):
            events, x_event = events + 1, xs[k]
    assert learner.values[: len(asked)] == asked
    assert m["events"] == events and 1 < events < 100
    # A rule of another kind, and value at 0 (time-driven), never ask.
    for trigger in ("periodic:4", "value:0", "absolute:0.1"):
        learner = Valued()
        edhdp.evaluate(learner, plant="linear", trigger=trigger, seeds=1, steps=50)
        assert learner.values == [], trigger


def test_a_learner_without_a_usable_value_is_named_under_the_value_rule():
    with pytest.raises(ValueError, match=r"rule value:0.5 needs a value .*value\(x, u\)"):
        edhdp.evaluate(Counting(), plant="linear", trigger="value:0.5", seeds=1, steps=10)
    # Time-driven, the rule asks nothing: a learner without value runs.
    edhdp.evaluate(Counting(), plant="linear", trigger="value:0", seeds=1, steps=10)

    class Text(Counting):
        def value(self, x, u):
            return "high"

    with pytest.raises(ValueError, match="value: expected a number, got 'high'"):
        edhdp.evaluate(Text(), plant="linear", trigger="value:0.5", seeds=1, steps=10)

    class Raises(Counting):
        def value(self, x, u):
            raise ArithmeticError("inside value")

    with pytest.raises(ArithmeticError, match="inside value"):
        edhdp.evaluate(Raises(), plant="linear", trigger="value:0.5", seeds=1, steps=10)


def test_setup_is_told_the_plant_and_its_parameters_once():
    class Setup(Counting):
        def __init__(self):
            super().__init__(m=4)
            self.setups = []

        def setup(self, plant, params):
            self.setups.append((plant, params, list(self.resets)))

    learner = Setup()
    edhdp.evaluate(
        learner, plant="cartpole", seeds=2, steps=20, max_trials=2,
        plant_param={"force_limit": 20.0},
    )
    assert learner.setups == [("cartpole", {"force_limit": 20.0}, [])]
    assert learner.resets == [0, 1]


def test_a_learner_names_itself_in_results_with_learner_name():
    class Named(Counting):
        learner_name = "sb3:Mine"

    got = edhdp.evaluate(Named(), plant="linear", seeds=1, steps=10)
    assert got["cells"][0]["config"]["learner"] == "sb3:Mine"

    class Claims(Counting):
        learner_name = "dhdp"

    with pytest.raises(edhdp.OptionError, match="names no learner from outside") as e:
        edhdp.evaluate(Claims(), plant="linear", seeds=1, steps=10)
    assert e.value.argument == "learner"

    class NotText(Counting):
        learner_name = 5

    with pytest.raises(edhdp.OptionTypeError, match="learner_name is not a str"):
        edhdp.evaluate(NotText(), plant="linear", seeds=1, steps=10)

    class NotCallable(Counting):
        observe = 5

    with pytest.raises(edhdp.OptionTypeError, match="its observe is not a method"):
        edhdp.evaluate(NotCallable(), plant="linear", seeds=1, steps=10)


def test_an_sb3_named_result_compares_with_a_rust_run(edhdp_bin, tmp_path):
    class Named(LqrPolicy):
        learner_name = "sb3:LQR"

    mine, o = compared_with_rust(edhdp_bin, tmp_path, Named("linear"), "sb3.json")
    assert o.returncode == 3, o.stderr
    assert "config.learner" in o.stdout and "sb3:LQR" in o.stdout
    o = subprocess.run(
        [edhdp_bin, "plot", str(mine), "--out-dir", str(tmp_path / "plots")],
        capture_output=True,
        text=True,
    )
    assert o.returncode == 0, o.stderr


def test_shards_run_their_seeds_and_merge_into_the_whole_bench(edhdp_bin, tmp_path):
    whole = edhdp.evaluate(Counting(m=4), plant="cartpole", seeds=3, seed=5, steps=200,
                           max_trials=3)
    files = []
    for index in (1, 2, 3):
        learner = Counting(m=4)
        path = tmp_path / f"shard-{index}.json"
        got = edhdp.evaluate(learner, plant="cartpole", seeds=3, seed=5, steps=200,
                             max_trials=3, shard=f"{index}/3", out=str(path))
        # Shard I/3 of seeds 5, 6, 7 is the seed 4 + I alone, recorded as a shard.
        assert learner.resets == [4 + index]
        assert [r["seed"] for r in got["cells"][0]["runs"]] == [4 + index]
        assert got["shard"] == {"index": index, "count": 3} and not got["complete"]
        files.append(path)
    merged = tmp_path / "merged.json"
    o = subprocess.run([edhdp_bin, "merge", *map(str, files[:2]), "--out", str(merged)],
                       capture_output=True, text=True)
    assert o.returncode != 0 and "shard 3/3 is missing" in o.stderr, o.stderr
    subprocess.run([edhdp_bin, "merge", *map(str, files), "--out", str(merged)], check=True,
                   capture_output=True)
    [cell] = json.loads(merged.read_text())["cells"]
    for mine, theirs in zip(cell["runs"], whole["cells"][0]["runs"], strict=True):
        assert mine["seed"] == theirs["seed"] and mine["metrics"] == theirs["metrics"]


def test_a_bad_shard_is_named():
    with pytest.raises(edhdp.OptionError) as e:
        edhdp.evaluate(Counting(), plant="linear", seeds=2, shard="3/2")
    assert e.value.argument == "shard"

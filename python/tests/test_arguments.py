"""Every public function's and environment's arguments are checked before any work starts, each
refusal an `OptionError` (a ValueError) or `OptionTypeError` (also a TypeError) whose
`argument` names the argument and whose one-line message starts with it; NumPy integers and
floats are taken wherever Python's are; bools are not numbers."""

import json
import os
import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import edhdp
from edhdp import OptionError, OptionTypeError
from edhdp.vector import PlantVectorEnv


def refused(kind, argument, call, *args, **kwargs):
    """`call(*args, **kwargs)` raises `kind` with `.argument == argument` and a short one-line
    message; returns the exception."""
    with pytest.raises(kind) as caught:
        call(*args, **kwargs)
    e = caught.value
    assert e.argument == argument, (str(e), e.argument)
    assert "\n" not in str(e) and len(str(e)) < 600, str(e)[:300]
    return e


class Policy:
    """A fixed policy that returns what it is given to return, and counts its calls."""

    def __init__(self, u):
        self.u, self.calls = u, 0

    def act(self, x):
        self.calls += 1
        return self.u


# The vector environment.


def test_num_envs_is_bounded_before_anything_is_allocated():
    bound = edhdp.vector.MAX_NUM_ENVS
    assert bound == 2**16
    for n in (10**9, 2**64, bound + 1):
        e = refused(OptionError, "num_envs", gymnasium.make_vec, "edhdp/Linear-v0", num_envs=n)
        assert f"[1, {bound}]" in str(e)
    refused(OptionTypeError, "num_envs", PlantVectorEnv, 2.0, plant="linear")
    # The native class checks it too.
    with pytest.raises(OptionError, match="num_envs"):
        edhdp._edhdp.NativeVectorPlant("linear", 2**64)
    assert PlantVectorEnv(np.int64(3), plant="linear").num_envs == 3


def test_num_envs_of_a_billion_under_a_memory_limit_is_refused_not_aborted():
    code = (
        "import resource, gymnasium, edhdp\n"
        "resource.setrlimit(resource.RLIMIT_AS, (4_000_000_000, 4_000_000_000))\n"
        "try:\n"
        "    gymnasium.make_vec('edhdp/Linear-v0', num_envs=10**9)\n"
        "except edhdp.OptionError as e:\n"
        "    print(e.argument)\n"
    )
    o = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert o.returncode == 0, o.stderr
    assert o.stdout.strip() == "num_envs"


def test_a_ragged_action_names_actions():
    env = PlantVectorEnv(2, plant="linear")
    env.reset(seed=0)
    refused(OptionError, "actions", env.step, [[1.0], [2.0, 3.0]])
    refused(OptionTypeError, "actions", env.step, np.array(["a", "b"]))


def test_a_first_reset_under_a_mask_is_refused_as_sync_cannot_do_it():
    mask = np.array([True, False])
    native = gymnasium.make_vec("edhdp/CartPole-analytic-v0", num_envs=2)
    refused(OptionError, "reset_mask", native.reset, seed=0, options={"reset_mask": mask})
    sync = gymnasium.make_vec(
        "edhdp/CartPole-analytic-v0", num_envs=2, vectorization_mode="sync"
    )
    with pytest.raises(ValueError):  # numpy's: the others have no observation yet
        sync.reset(seed=0, options={"reset_mask": mask})
    # Nothing moved: the first full reset is the one of a fresh environment.
    fresh = gymnasium.make_vec("edhdp/CartPole-analytic-v0", num_envs=2)
    assert native.reset(seed=0)[0].tobytes() == fresh.reset(seed=0)[0].tobytes()
    # Once every one has been reset, a mask may leave any out.
    native.reset(seed=[1, None], options={"reset_mask": mask})
    obs, *_ = native.step(np.zeros((2, 1)))
    assert obs.shape == (2, 4)


def test_environment_arguments_raise_option_errors_naming_them():
    env = PlantVectorEnv(2, plant="linear")
    refused(OptionTypeError, "seed", env.reset, seed="1")
    refused(OptionError, "seed", env.reset, seed=-1)
    refused(OptionTypeError, "options", env.reset, options=[1])
    refused(OptionError, "options", env.reset, options={"stat": 1})
    refused(OptionTypeError, "reset_mask", env.reset, options={"reset_mask": [True, False]})
    refused(OptionError, "state", env.reset, options={"state": [[0.0], [0.0, 1.0]]})
    refused(OptionError, "max_episode_steps", PlantVectorEnv, 2, max_episode_steps=0)
    refused(OptionError, "failure_cost", PlantVectorEnv, 2, failure_cost=-1.0)
    refused(OptionError, "render_mode", PlantVectorEnv, 2, render_mode="human")
    single = edhdp.envs.PlantEnv("linear")
    refused(OptionTypeError, "seed", single.reset, seed=1.5)
    refused(OptionTypeError, "action", single.step, None)
    refused(OptionTypeError, "failure_cost", edhdp.envs.PlantEnv, "linear", failure_cost=True)
    refused(OptionError, "state", single.reset, options={"state": [0.0, 0.0, 0.0]})
    single.reset(seed=np.uint64(5))


def test_make_names_render_mode_and_max_episode_steps():
    refused(OptionTypeError, "render_mode", edhdp.make, "cartpole", render_mode=5)
    refused(OptionError, "render_mode", edhdp.make, "cartpole", render_mode="nope")
    refused(OptionTypeError, "max_episode_steps", edhdp.make, "linear", max_episode_steps=2.5)
    refused(OptionError, "max_episode_steps", edhdp.make, "linear", max_episode_steps=0)
    env = edhdp.make("linear", max_episode_steps=np.int64(3))
    env.reset(seed=0)
    assert [env.step([0.0])[3] for _ in range(3)] == [False, False, True]


# evaluate.


@pytest.mark.parametrize(
    "returned, kind, needle",
    [
        (None, OptionTypeError, "act: expected 1 number (a sequence or a number), got None"),
        ("1.0", OptionTypeError, "act: expected 1 number"),
        (np.ones((1, 1)), OptionTypeError, "act: expected 1 number"),
        (10**400, OptionError, "too large for a float"),
        (True, OptionTypeError, "got True"),
        (np.bool_(True), OptionTypeError, "got np.True_"),
        ([True], OptionTypeError, "got [True]"),
        ([1.0, 2.0], OptionError, "got 2 of them"),
        (np.ones(10**6), OptionError, "got 1000000 of them"),
        ([float("nan")], OptionError, "not finite"),
    ],
)
def test_what_act_returns_is_checked_and_named(returned, kind, needle):
    e = refused(kind, "learner", edhdp.evaluate, Policy(returned), plant="linear", seeds=1, steps=5)
    assert str(e).startswith("act: ") and needle in str(e), str(e)
    assert len(str(e)) < 200


def test_act_may_return_numpy_numbers():
    for u in (np.float32(0.5), np.array([0.5]), [np.float64(0.5)], (0.5,), np.int64(0)):
        edhdp.evaluate(Policy(u), plant="linear", seeds=1, steps=5)


def test_methods_that_are_not_callable_and_what_learn_returns_are_named():
    class Five:
        act = 5

    class NoReset(Policy):
        reset = None

    class Ambiguous(Policy):
        def learn(self, x, u, r, x_next, failed):
            return np.array([True, False])

    e = refused(OptionTypeError, "learner", edhdp.evaluate, Five(), plant="linear", seeds=1)
    assert "act" in str(e)
    e = refused(OptionTypeError, "learner", edhdp.evaluate, NoReset([0.0]), plant="linear")
    assert "reset" in str(e)
    e = refused(
        OptionTypeError, "learner", edhdp.evaluate, Ambiguous([0.0]), plant="linear", seeds=1,
        steps=5,
    )
    assert str(e).startswith("learn: expected True or False")


def test_evaluate_checks_out_and_force_before_the_first_run(tmp_path):
    existing = tmp_path / "existing.json"
    existing.write_text("{}")
    (tmp_path / "file").write_text("")
    policy = Policy([0.0])
    refused(OptionError, "out", edhdp.evaluate, policy, out=str(existing))
    refused(OptionError, "out", edhdp.evaluate, policy, out=str(tmp_path))
    refused(OptionTypeError, "out", edhdp.evaluate, policy, out=5)
    refused(OptionError, "out", edhdp.evaluate, policy, out="a\0b.json")
    refused(OptionTypeError, "force", edhdp.evaluate, policy, out=str(existing), force="yes")
    with pytest.raises(OSError):
        edhdp.evaluate(policy, out=str(tmp_path / "file" / "x.json"))
    assert policy.calls == 0, "refused after a run"
    assert existing.read_text() == "{}"
    got = edhdp.evaluate(policy, seeds=1, steps=10, out=existing, force=True)
    assert json.loads(existing.read_text())["cells"] == got["cells"]
    edhdp.evaluate(policy, seeds=1, steps=10, out="/dev/null")


def test_evaluate_names_beta_when_beta_gave_the_rule():
    e = refused(OptionError, "beta", edhdp.evaluate, Policy([0.0]), beta=0.1)
    assert str(e).startswith("beta: ")
    e = refused(OptionError, "trigger", edhdp.evaluate, Policy([0.0]), trigger="paper:0.1")
    assert str(e).startswith("trigger: ")


# bench, sweep, lqr_gain, to_rliable.


def test_numpy_integers_and_floats_are_taken_where_python_ones_are():
    a = edhdp.bench(seeds=np.int64(2), seed=np.uint64(5), steps=np.int32(50), beta=np.float32(0.5))
    b = edhdp.bench(seeds=2, seed=5, steps=50, beta=float(np.float32(0.5)))
    assert [r["metrics"]["cost"] for r in a["cells"][0]["runs"]] == [
        r["metrics"]["cost"] for r in b["cells"][0]["runs"]
    ]
    assert edhdp.bench(seeds=1, steps=10, redraw=(np.int64(6), np.int64(5)))["cells"]
    refused(OptionTypeError, "seeds", edhdp.bench, seeds=np.bool_(True))
    refused(OptionTypeError, "seeds", edhdp.bench, seeds=2.0)
    refused(OptionTypeError, "beta", edhdp.bench, beta=np.bool_(True))
    refused(OptionError, "seeds", edhdp.bench, seeds=np.int64(-1))
    refused(OptionError, "beta", edhdp.bench, beta=10**400)


def test_a_bool_in_a_list_of_numbers_is_refused():
    e = refused(OptionTypeError, "x0", edhdp.bench, x0=[True, 0.0])
    assert str(e) == "x0: expected a list of numbers, got [True, 0.0]"
    refused(OptionTypeError, "betas", edhdp.sweep, "linear", betas=[0, False])
    refused(OptionTypeError, "q", edhdp.bench, q=[1.0, np.bool_(True)])
    refused(OptionTypeError, "input_scale", edhdp.bench, input_scale=np.array([True, True]))
    refused(OptionTypeError, "trial_spread", edhdp.bench, "cartpole", trial_spread=[True] * 4)
    # Nor a plant parameter's value, as a dict or as pairs.
    for given in ({"saturate": True}, [("saturate", True)]):
        refused(OptionTypeError, "plant_param", edhdp.bench, "cartpole", plant_param=given)
    # Numbers, NumPy's too, are taken.
    a = edhdp.bench(seeds=1, steps=20, x0=np.array([0.1, 0.0]), q=[np.float32(1), 1])
    b = edhdp.bench(seeds=1, steps=20, x0=[0.1, 0.0], q=[1.0, 1.0])
    assert [r["metrics"] for r in a["cells"][0]["runs"]] == [
        r["metrics"] for r in b["cells"][0]["runs"]
    ]


def test_path_keywords_refuse_a_nul_byte_before_the_work():
    refused(OptionError, "out", edhdp.bench, seeds=1, steps=10, out="x\0.json")
    refused(OptionError, "trace", edhdp.bench, seeds=1, steps=10, trace="x\0.csv")
    refused(OptionError, "init", edhdp.bench, seeds=1, steps=10, init="x\0.json")


def test_an_empty_plant_or_rule_list_is_refused():
    refused(OptionError, "plant", edhdp.sweep, plant=[], seeds=1, steps=10)
    refused(OptionError, "plant", edhdp.sweep, plant="", seeds=1, steps=10)
    refused(OptionError, "plant", edhdp.sweep, plant="linear,", seeds=1, steps=10)
    refused(OptionError, "betas", edhdp.sweep, plant="linear", betas=[], seeds=1, steps=10)
    refused(OptionError, "triggers", edhdp.sweep, plant="linear", triggers=[], seeds=1, steps=10)


def test_lqr_gain_names_plant():
    refused(OptionTypeError, "plant", edhdp.lqr_gain, 5)
    refused(OptionError, "plant", edhdp.lqr_gain, "nope")
    k, p = edhdp.lqr_gain("linear")
    assert len(k) == 1 and len(p) == 2


def test_to_rliable_names_what_is_not_a_results_file(tmp_path):
    refused(OptionTypeError, "results", edhdp.to_rliable, None)
    refused(OptionTypeError, "results", edhdp.to_rliable, 5)
    refused(OptionError, "results", edhdp.to_rliable, {})
    refused(OptionError, "results", edhdp.to_rliable, {"cells": [{"runs": []}]})
    refused(OptionError, "results", edhdp.to_rliable, {"cells": [{"config": 5, "runs": []}]})
    refused(OptionError, "metric", edhdp.to_rliable, {"cells": []}, metric="cost")
    text = tmp_path / "notes.txt"
    text.write_text("not json at all")
    e = refused(OptionError, "results", edhdp.to_rliable, str(text))
    assert "notes.txt" in str(e)
    assert edhdp.to_rliable({"cells": []}) == {}


# Files the CLI's messages name.


def test_an_output_folder_with_a_newline_is_escaped_in_the_message(tmp_path):
    bad = tmp_path / "bad\ndir"
    bad.write_text("")
    with pytest.raises(OSError) as caught:
        edhdp.bench(seeds=1, steps=10, out=str(bad / "o.json"))
    assert "\n" not in str(caught.value) and str(caught.value).count("bad\\ndir") == 2


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    yield
    assert not [p for p in os.listdir(tmp_path) if p.startswith("runs")]

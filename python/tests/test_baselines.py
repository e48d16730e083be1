"""Stable-Baselines3 through the learner seam (edhdp/baselines.py), and the plants' action
spaces as SB3 needs them: a finite range on the linear plant, the normalised float32 form.

The tests marked `needs_sb3` run only where stable_baselines3 is importable (.ci/baselines.sh
installs it into a venv of its own); the default run, without torch, skips them and says why."""

import importlib.util
import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gymnasium_check_env

import edhdp
import edhdp.baselines

PLANTS = edhdp.plant_names()
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None
needs_sb3 = pytest.mark.skipif(
    not HAS_SB3,
    reason="stable_baselines3 is not installed (the extra baselines, which pulls torch: "
    'pip install "./python[baselines]"; .ci/baselines.sh runs these tests in its own venv)',
)
# A short run under the physics protocol: trials of 100 steps within 5.
SHORT = dict(plant="cartpole", protocol="physics", seeds=1, steps=100, max_trials=5)


def test_the_linear_plant_has_a_stated_finite_action_range():
    env = edhdp.make("linear").unwrapped
    assert edhdp.envs.UNLIMITED_RANGE == 1e6
    assert env.action_space.high.tolist() == [1e6]
    assert env.action_space.low.tolist() == [-1e6]
    # In the space only: the plant still applies any finite command as it is.
    assert env.applied([1e7]).tolist() == [1e7]
    assert "±1e+06" in type(env).__doc__


def test_the_suites_linear_runs_stay_far_inside_the_range(tmp_path):
    # The committed baseline's linear cells (results/sweep.json: the paper's rule at five β, 20
    # seeds each), one run at a time for its trace: the largest command |u| any run gives.
    largest = {False: 0.0, True: 0.0}
    for beta in (0.0, 1e-4, 1e-3, 1e-2, 1e-1):
        for seed in range(20):
            trace = tmp_path / f"{beta}-{seed}.csv"
            got = edhdp.bench("linear", beta=beta, seed=seed, seeds=1, trace=trace)
            diverged = got["cells"][0]["runs"][0]["metrics"]["diverged"]
            rows = trace.read_text().splitlines()
            column = rows[0].split(",").index("u")
            u = [abs(float(r.split(",")[column])) for r in rows[1:]]
            largest[diverged] = max([largest[diverged]] + [v for v in u if math.isfinite(v)])
    # Measured: 5.9e3 in the runs that converge, 2.2e5 in the 8 that diverge (a run stops when
    # its state passes 1e6); the range is 1e6.
    assert largest[False] < edhdp.envs.UNLIMITED_RANGE / 100
    assert largest[True] < edhdp.envs.UNLIMITED_RANGE / 4


@pytest.mark.parametrize("plant", PLANTS)
def test_the_normalised_form_is_float32_in_minus_one_one_and_scales_to_the_command(plant):
    env = edhdp.make(plant, normalised=True)
    plain = edhdp.make(plant)
    assert isinstance(env, edhdp.NormalisedAction)
    box = env.action_space
    assert box.dtype == np.float32
    assert box.low.tolist() == [-1.0] * box.shape[0] and box.high.tolist() == [1.0] * box.shape[0]
    limit = plain.unwrapped.action_space.high
    assert np.all(np.isfinite(limit))
    # The same episode as the plain environment at u = a L.
    env.reset(seed=3)
    plain.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.uniform(-1, 1, box.shape).astype(np.float32)
        got, want = env.step(a), plain.step(a.astype(np.float64) * limit)
        assert got[0].tolist() == want[0].tolist() and got[1:4] == want[1:4]
        if got[2]:
            break


@pytest.mark.parametrize("plant", PLANTS)
def test_gymnasium_check_env_passes_on_the_normalised_form(plant):
    env = edhdp.make(plant, normalised=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gymnasium_check_env(env, skip_render_check=True)  # rendering is the plain one's
    # Only the advice on the unbounded observation components (documented) remains, and the
    # note that a wrapper is applied, which is the point.
    allowed = ("is probably too", "has a wrapper applied to it")
    unexpected = [
        str(w.message) for w in caught if not any(a in str(w.message) for a in allowed)
    ]
    assert unexpected == []


def test_make_normalised_takes_a_bool_and_the_wrapper_a_bounded_box():
    with pytest.raises(edhdp.OptionTypeError, match="normalised: expected True or False"):
        edhdp.make("cartpole", normalised="yes")

    class Open(gymnasium.Env):
        action_space = gymnasium.spaces.Box(-np.inf, np.inf, (1,))
        observation_space = gymnasium.spaces.Box(-1.0, 1.0, (1,))

    with pytest.raises(edhdp.OptionTypeError, match="symmetric, finite Box"):
        edhdp.NormalisedAction(Open())


@pytest.mark.skipif(HAS_SB3, reason="Stable-Baselines3 is installed: the adapters build")
def test_without_sb3_an_adapter_says_how_to_install_it():
    with pytest.raises(ImportError, match=r"pip install \"./python\[baselines\]\""):
        edhdp.baselines.SAC()


@needs_sb3
@pytest.mark.parametrize("normalised", [False, True])
@pytest.mark.parametrize("plant", PLANTS)
def test_sb3_check_env_passes_on_every_plant(plant, normalised):
    from stable_baselines3.common.env_checker import check_env

    env = edhdp.make(plant, normalised=normalised)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped if not normalised else env)
    messages = [str(w.message) for w in caught]
    advice = ("symmetric and normalized Box action space", "we recommend using np.float32")
    if normalised:
        # The two recommendations on actions are met; what is left is about observations.
        assert not [m for m in messages if any(a in m for a in advice)], messages


@needs_sb3
@pytest.mark.parametrize("name", ["SAC", "TD3"])
def test_off_policy_gradient_steps_happen_at_events_only(name):
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    adapter = getattr(edhdp.baselines, name)(learning_starts=20)
    got = edhdp.evaluate(adapter, trigger="periodic:4", **SHORT)
    [cell] = got["cells"]
    assert cell["config"]["learner"] == f"sb3:{name}"
    m = cell["runs"][0]["metrics"]
    model = adapter.model
    # Every step's transition reached the replay buffer: a failed trial of L steps gives L, the
    # trial that succeeds L - 1.
    transitions = m["steps"] - m["success"]
    assert model.replay_buffer.size() == transitions and model.num_timesteps == transitions
    # learn at every event but a trial's first, and at every failure; it trains once more than
    # 20 transitions are in, one gradient step an update (gradient_steps=1), so SB3's own count
    # of gradient steps is the results' updates.
    learn_calls = m["events"] - m["success"]
    assert 0 < m["updates"] < learn_calls and model._n_updates == m["updates"]
    assert m["events"] < m["steps"] / 3  # periodic:4: the steps between events only observe


@needs_sb3
def test_time_driven_sac_takes_one_gradient_step_per_step_past_learning_starts():
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    adapter = edhdp.baselines.SAC(learning_starts=30)
    got = edhdp.evaluate(adapter, trigger="periodic:1", **SHORT)
    m = got["cells"][0]["runs"][0]["metrics"]
    assert m["events"] == m["steps"]
    # Each learn call follows the observe of its step: the i-th sees i transitions and trains
    # when i > 30. Calls: every step but a trial's first, and every failure.
    assert m["updates"] == m["steps"] - m["success"] - 30
    assert adapter.model._n_updates == m["updates"]


@needs_sb3
def test_the_value_rule_runs_on_the_adapters_own_critics():
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    sac = edhdp.baselines.SAC(learning_starts=20)
    got = edhdp.evaluate(sac, trigger="value:0.05", **SHORT)
    m = got["cells"][0]["runs"][0]["metrics"]
    assert 1 < m["events"] < m["steps"] and m["updates"] > 0
    # SAC's value is the smaller of its twin Q at the normalised action.
    model, x, u = sac.model, [0.01, 0.0, 0.02, 0.0], [3.0]
    obs = torch.as_tensor([x], dtype=torch.float32)
    a = torch.as_tensor([[u[0] / sac._scale[0]]], dtype=torch.float32)
    with torch.no_grad():
        q1, q2 = model.critic(obs, a)
    assert sac.value(x, u) == pytest.approx(min(q1.item(), q2.item()), rel=1e-6)
    # PPO's is its state value, whatever the action.
    ppo = edhdp.baselines.PPO(n_steps=16, batch_size=16, n_epochs=1)
    got = edhdp.evaluate(ppo, trigger="value:0.05", **SHORT)
    assert 1 < got["cells"][0]["runs"][0]["metrics"]["events"]
    assert ppo.value(x, [1.0]) == ppo.value(x, [-1.0])


@needs_sb3
def test_ppo_updates_when_its_rollout_is_full():
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    adapter = edhdp.baselines.PPO(n_steps=16, batch_size=16, n_epochs=1)
    got = edhdp.evaluate(adapter, trigger="periodic:2", **SHORT)
    m = got["cells"][0]["runs"][0]["metrics"]
    assert got["cells"][0]["config"]["learner"] == "sb3:PPO"
    # A decision per event, closed by the next event's learn or by the trial's failure (the
    # last one of a trial that succeeds stays open); an update every 16 closed.
    closed = m["events"] - m["success"]
    assert m["events"] < m["steps"] and closed >= 16
    assert m["updates"] == closed // 16


@needs_sb3
def test_the_same_seed_gives_the_same_run_on_this_machine():
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)
    builds = (
        lambda: edhdp.baselines.SAC(learning_starts=20),
        lambda: edhdp.baselines.PPO(n_steps=16, batch_size=16),
    )
    for build in builds:
        a = edhdp.evaluate(build(), trigger="periodic:4", **SHORT)["cells"][0]["runs"]
        b = edhdp.evaluate(build(), trigger="periodic:4", **SHORT)["cells"][0]["runs"]
        assert a[0]["metrics"]["updates"] > 0
        assert [r["metrics"] for r in a] == [r["metrics"] for r in b]


@needs_sb3
def test_adapters_take_sb3_keywords_but_not_env_or_seed():
    assert edhdp.baselines.SAC(learning_rate=1e-3).kwargs == {"learning_rate": 1e-3}
    assert edhdp.baselines.SAC().learner_name == "sb3:SAC"
    for key in ("env", "seed"):
        with pytest.raises(TypeError, match=f"{key} comes from the run"):
            edhdp.baselines.TD3(**{key: 0})
    with pytest.raises(RuntimeError, match="no plant"):
        edhdp.baselines.PPO().reset(0)
    with pytest.raises(TypeError):
        edhdp.evaluate(edhdp.baselines.SAC(no_such_option=1), **SHORT)

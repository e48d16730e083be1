"""The plants as Gymnasium environments: Gymnasium's own checker, determinism, exact resets,
bit-for-bit agreement with `edhdp simulate`, and the spaces, rewards and errors documented in
edhdp/envs.py."""

import math
import subprocess

import gymnasium
import numpy as np
import pytest
from conftest import unexpected_check_env_warnings

import edhdp

PLANTS = edhdp.plant_names()


def test_every_registered_plant_has_an_environment():
    assert set(edhdp.ENV_IDS) == set(PLANTS)
    assert edhdp.ENV_IDS["cartpole"] == "edhdp/CartPole-rapier-v0"
    assert edhdp.ENV_IDS["cartpole-analytic"] == "edhdp/CartPole-analytic-v0"
    assert edhdp.ENV_IDS["double-cartpole-rk4"] == "edhdp/DoubleCartPole-rk4-v0"
    assert edhdp.ENV_IDS["pendulum-rk4"] == "edhdp/Pendulum-rk4-v0"
    assert edhdp.ENV_IDS["linear"] == "edhdp/Linear-v0"
    for env_id in edhdp.ENV_IDS.values():
        assert env_id in gymnasium.registry


@pytest.mark.parametrize("plant", PLANTS)
def test_gymnasium_check_env_passes(plant):
    env = gymnasium.make(edhdp.ENV_IDS[plant])
    assert unexpected_check_env_warnings(env) == []


@pytest.mark.parametrize("plant", PLANTS)
def test_same_seed_same_trajectory(plant):
    def rollout(env, seed, steps=300):
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        out = [obs]
        for _ in range(steps):
            u = rng.uniform(-1, 1, env.action_space.shape)
            obs, reward, terminated, truncated, _ = env.step(u)
            out.append(np.append(obs, [reward, terminated]))
        return np.concatenate(out)

    a = edhdp.make(plant).unwrapped
    b = edhdp.make(plant).unwrapped
    first = rollout(a, 7)
    assert np.array_equal(first, rollout(b, 7))
    # The same environment again after other episodes: resets are exact.
    rollout(a, 8)
    assert np.array_equal(first, rollout(a, 7))
    if any(h > 0 for h in a.plant.initial_spread):
        assert not np.array_equal(first[:4], rollout(b, 8)[:4])


def test_seeded_starts_follow_the_suite_convention():
    env = edhdp.make("cartpole").unwrapped
    spread = np.array(env.plant.initial_spread)
    starts = [env.reset(seed=3)[0]] + [env.reset()[0] for _ in range(50)]
    for x in starts:
        assert np.all(np.abs(x) <= spread)
    assert len({tuple(x) for x in starts}) == len(starts)
    env.reset(seed=3)
    assert np.array_equal(starts[1], env.reset()[0])
    # A plant that never fails starts at its default initial state.
    linear = edhdp.make("linear").unwrapped
    assert linear.reset(seed=1)[0].tolist() == linear.plant.default_x0 == [-1.0, 1.0]


def test_seeded_starts_are_the_trial_starts_of_the_suites_run(edhdp_bin, tmp_path):
    # A run of 3 short trials seeded 5, traced step by step: its second and third trials
    # start where reset(seed=5) and the reset() after it start.
    trace = tmp_path / "trace.csv"
    subprocess.run(
        [edhdp_bin, "bench", "--plant", "cartpole-analytic", "--seeds", "1", "--seed", "5",
         "--max-trials", "3", "--steps", "300", "--out", str(tmp_path / "b.json"),
         "--trace", str(trace)],
        check=True,
        capture_output=True,
    )
    seen = [[float(v) for v in line.split(",")[1:5]] for line in trace.read_text().splitlines()[1:]]
    env = edhdp.make("cartpole-analytic").unwrapped
    second, third = env.reset(seed=5)[0].tolist(), env.reset()[0].tolist()
    assert seen[0] == env.plant.default_x0, "the first trial starts at the default x0"
    assert 0 < seen.index(second) < seen.index(third)


def test_reset_to_an_exact_state_and_its_errors():
    env = edhdp.make("cartpole").unwrapped
    state = [0.1, -0.2, 0.05, 0.3]
    obs, _ = env.reset(options={"state": state})
    assert obs.tolist() == state and obs.dtype == np.float64
    for bad, message in [
        ([0.0, 0.0, 0.0], "3 components"),
        ([0.0, 0.0, math.nan, 0.0], "not finite"),
        ([0.0, 0.0, 1.0, 0.0], "outside the observation space: theta"),
        ([[0.0, 0.0], [0.0, 0.0]], "flat sequence"),
    ]:
        with pytest.raises(ValueError, match=message):
            env.reset(options={"state": bad})
    with pytest.raises(ValueError, match="unknown key"):
        env.reset(options={"stat": state})
    with pytest.raises(ValueError, match="not finite"):
        env.step([math.inf])
    with pytest.raises(ValueError, match="2 components"):
        env.step([1.0, 2.0])
    # A state that stops being finite is an exception, not an observation.
    env = edhdp.make("cartpole", dt=1e300).unwrapped
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="not finite after the step"):
        env.step([1.0])


def test_spaces_reward_and_termination_are_the_plants():
    env = edhdp.make("cartpole").unwrapped
    assert env.observation_space.dtype == np.float64
    assert env.observation_space.high.tolist() == [4.8, math.inf, 2 * math.radians(12), math.inf]
    assert env.action_space.high.tolist() == [10.0]
    assert edhdp.make("linear").unwrapped.action_space.high.tolist() == [1e6]
    assert edhdp.make("pendulum").unwrapped.observation_space.high.tolist() == [math.pi, math.inf]
    # reward = -(x'Qx + u'Ru) at the state the step starts from, with the default cost.
    x = np.array([0.1, -0.2, 0.05, 0.3])
    env.reset(options={"state": x.tolist()})
    q = np.array(env.plant.q).reshape(4, 4)
    r = np.array(env.plant.r).reshape(1, 1)
    u = np.array([2.0])
    _, reward, terminated, truncated, info = env.step(u)
    assert reward == pytest.approx(-(x @ q @ x + u @ r @ u), rel=1e-15)
    assert info == {"cost": -reward} and not terminated and not truncated
    # terminated is the plant's failure; failure_cost is taken on that step.
    env = edhdp.make("cartpole", failure_cost=100.0).unwrapped
    env.reset(options={"state": [2.399, 1.0, 0.0, 0.0]})
    _, reward, terminated, _, info = env.step([0.0])
    assert terminated and reward == -info["cost"] - 100.0
    # truncated comes from the time limit.
    env = edhdp.make("linear", max_episode_steps=3)
    env.reset(seed=0)
    assert [env.step([0.0])[3] for _ in range(3)] == [False, False, True]
    assert edhdp.make("cartpole").spec.max_episode_steps == 5000


def test_make_takes_physical_parameters_and_rejects_bad_ones():
    env = edhdp.make("cartpole-analytic", cart_friction=0.0, force_limit=20.0)
    assert env.unwrapped.parameters["cart_friction"] == 0.0
    assert env.unwrapped.action_space.high.tolist() == [20.0]
    assert edhdp.make("edhdp/Pendulum-rk4-v0").unwrapped.plant.name == "pendulum-rk4"
    assert edhdp.make("Pendulum-rk4-v0").unwrapped.plant.name == "pendulum-rk4"
    for kwargs, message in [
        ({"cart_mass": -1.0}, "cart_mass must be a finite number > 0"),
        ({"mass": 1.0}, "unknown parameter 'mass'"),
        ({"cart_mass": "heavy"}, "not a number"),
        ({"failure_cost": -1.0}, "failure_cost"),
    ]:
        with pytest.raises(ValueError, match=message):
            edhdp.make("cartpole", **kwargs)
    with pytest.raises(ValueError, match="unknown plant or environment"):
        edhdp.make("cartpole-euler")


@pytest.mark.parametrize("plant", PLANTS)
def test_python_rollout_equals_edhdp_simulate_bit_for_bit(plant, edhdp_bin):
    env = edhdp.make(plant).unwrapped
    x0, _ = env.reset(seed=11)
    rng = np.random.default_rng(11)
    limit = min(env.action_space.high[0], 5.0)
    inputs = rng.uniform(-limit, limit, (200, env.action_space.shape[0]))
    states, applied, failed = [x0], [], [env.plant.failed()]
    for u in inputs:
        applied.append(env.applied(u))
        obs, _, terminated, _, _ = env.step(u)
        states.append(obs)
        failed.append(terminated)
    text = "\n".join(",".join(repr(float(v)) for v in u) for u in inputs) + "\n"
    x0_arg = ",".join(repr(float(v)) for v in x0)
    out = subprocess.run(
        [edhdp_bin, "simulate", "--plant", plant, f"--x0={x0_arg}", "--inputs", "-"],
        input=text,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    m, n = len(x0), len(inputs[0])
    assert out[0].split(",")[: 1 + m] == ["k", *env.state_names]
    assert len(out) == 1 + len(states)
    for k, line in enumerate(out[1:]):
        cells = line.split(",")
        assert int(cells[0]) == k
        # Rust prints the shortest text that reads back as the same double.
        assert [float(c) for c in cells[1 : 1 + m]] == states[k].tolist(), f"step {k}"
        if k < len(applied):
            assert [float(c) for c in cells[1 + m : 1 + m + n]] == applied[k].tolist()
        assert cells[-1] == str(int(failed[k])), f"step {k}"


@pytest.mark.parametrize(
    "call, error, needle",
    [
        (lambda: edhdp.make(None), TypeError, "name: expected a plant name"),
        (lambda: edhdp.make("cartpole", failure_cost="x"), ValueError, "failure_cost"),
        (lambda: edhdp.make("cartpole", failure_cost=[1]), TypeError, "failure_cost"),
        (lambda: edhdp.make("cartpole", gravity=10**400), ValueError, "gravity"),
        (lambda: edhdp.make("cartpole", gravity="x"), ValueError, "gravity"),
        (lambda: _stepped([object()]), TypeError, "action: expected a real number"),
        (lambda: _stepped({"u": 1}), TypeError, "action: expected a sequence"),
        (lambda: _stepped(1 + 2j), TypeError, "action: expected a real number"),
        (lambda: _stepped("abc"), TypeError, "action: expected a sequence"),
        (lambda: _stepped([10**400]), ValueError, "action"),
        (lambda: _reset(options="state"), TypeError, "options: expected a dict"),
        (lambda: _reset(options={"state": "abcd"}), TypeError, "state: expected a sequence"),
        (lambda: _reset(seed=-1), ValueError, "seed"),
        (lambda: _reset(seed=1.5), TypeError, "seed: expected an integer"),
        (lambda: edhdp.NativePlant("cartpole").seed(-1), ValueError, "seed"),
        (lambda: edhdp.NativePlant("cartpole").seed("1"), TypeError, "seed"),
    ],
)
def test_wrongly_typed_input_is_named(call, error, needle):
    with pytest.raises(error, match=needle) as e:
        call()
    assert "\n" not in str(e.value)


def _stepped(action):
    env = edhdp.make("cartpole")
    env.reset(seed=0)
    return env.step(action)


def _reset(**kwargs):
    return edhdp.make("cartpole").reset(**kwargs)


@pytest.mark.parametrize(
    "params, action",
    [({}, [1e308]), ({"gravity": 1e300}, [1.0]), ({"pole_mass": 1e-300}, [10.0])],
)
def test_a_non_finite_cost_raises_instead_of_returning_inf(params, action):
    env = edhdp.make("cartpole", **params).unwrapped
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="not finite"):
        for _ in range(200):
            env.step(action)

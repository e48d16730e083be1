"""The native vector environment (edhdp/vector.py): what `gymnasium.make_vec` builds for every
plant, bit for bit the same as `make_vec(..., vectorization_mode="sync")` through
terminations, truncations and next-step autoresets, its resets and its errors."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers.vector import RecordEpisodeStatistics

import edhdp
from edhdp import PlantEnv, PlantVectorEnv

PLANTS = edhdp.plant_names()


def make_vec(plant, num_envs, mode, **kwargs):
    with warnings.catch_warnings():
        # The passive checker's advice on unbounded spaces (see test_envs.py).
        warnings.simplefilter("ignore")
        return gymnasium.make_vec(
            edhdp.ENV_IDS[plant], num_envs=num_envs, vectorization_mode=mode, **kwargs
        )


def assert_identical(a, b, where):
    """`a` and `b` are the same data: same types, keys, dtypes, shapes and bytes."""
    assert type(a) is type(b), (where, type(a), type(b))
    if isinstance(a, dict):
        assert a.keys() == b.keys(), (where, a.keys(), b.keys())
        for key in a:
            assert_identical(a[key], b[key], f"{where}[{key!r}]")
    elif isinstance(a, tuple):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            assert_identical(x, y, f"{where}[{k}]")
    elif isinstance(a, np.ndarray):
        assert (a.dtype, a.shape) == (b.dtype, b.shape), (where, a.dtype, b.dtype, a.shape)
        assert a.tobytes() == b.tobytes(), (where, a, b)
    else:
        assert a == b, (where, a, b)


def random_actions(env, rng):
    limit = env.single_action_space.high
    scale = np.where(np.isfinite(limit), 3.0 * limit, 1.0)
    return rng.uniform(-1.0, 1.0, size=env.action_space.shape) * scale


@pytest.mark.parametrize("plant", PLANTS)
def test_make_vec_builds_the_native_env(plant):
    single = PlantEnv(plant)
    for mode in ("vector_entry_point", None):
        env = make_vec(plant, 3, mode)
        assert type(env) is edhdp.vector.vector_class(plant) and isinstance(env, PlantVectorEnv)
        assert env.num_envs == 3
        assert env.max_episode_steps == edhdp.NativePlant(plant).default_steps
        assert env.single_observation_space == single.observation_space
        assert env.single_action_space == single.action_space
        m, n = len(single.state_names), single.plant.control_dim
        assert env.observation_space == gymnasium.spaces.Box(
            np.tile(single.observation_space.low, (3, 1)),
            np.tile(single.observation_space.high, (3, 1)),
            dtype=np.float64,
        )
        assert env.observation_space.shape == (3, m)
        assert env.action_space.shape == (3, n)
        assert env.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
        assert env.spec.id == edhdp.ENV_IDS[plant]
    sync = make_vec(plant, 3, "sync")
    assert type(sync) is SyncVectorEnv
    # Sync's are the single environment's; the native one renders rgb_array only.
    assert env.metadata["render_fps"] == sync.metadata["render_fps"]
    assert env.metadata["autoreset_mode"] is sync.metadata["autoreset_mode"]
    assert env.metadata["render_modes"] == ["rgb_array"]
    assert (env.observation_space, env.action_space) == (sync.observation_space, sync.action_space)


@pytest.mark.parametrize("plant", PLANTS)
def test_matches_sync_bit_for_bit(plant):
    """300 steps of 4 sub-environments under random actions (a third beyond the actuator's
    limit), with a short time limit: every reset, step and info is the sync env's."""
    kwargs = {"max_episode_steps": 40}
    if plant != "linear":
        kwargs["failure_cost"] = 2.5
    native, sync = (make_vec(plant, 4, mode, **kwargs) for mode in ("vector_entry_point", "sync"))
    rng = np.random.default_rng(7)
    seen = {"terminated": 0, "truncated": 0, "autoreset": 0}
    assert_identical(native.reset(seed=11), sync.reset(seed=11), "reset")
    done = np.zeros(4, dtype=bool)
    for t in range(300):
        if t == 150:
            # Reseeding mid-episode: a list with None (those continue their streams).
            seeds = [5, None, 2**64 - 1, None]
            assert_identical(native.reset(seed=seeds), sync.reset(seed=seeds), f"reset {t}")
            done[:] = False
        if t == 220:
            assert_identical(native.reset(), sync.reset(), f"reset {t}")
            done[:] = False
        actions = random_actions(native, rng)
        out = native.step(actions)
        assert_identical(out, sync.step(actions), f"step {t}")
        obs, reward, terminated, truncated, info = out
        seen["terminated"] += int(terminated.sum())
        seen["truncated"] += int(truncated.sum())
        seen["autoreset"] += int(done.sum())
        # An autoreset step: reward 0, no flags, no cost.
        assert not reward[done].any() and not terminated[done].any()
        assert not truncated[done].any()
        if info:
            assert not info["_cost"][done].any() and info["_cost"][~done].all()
        done = terminated | truncated
    assert seen["truncated"] > 0 and seen["autoreset"] > 0
    if plant != "linear":  # the linear plant never fails
        assert seen["terminated"] > 0


def test_physical_parameters_reach_every_sub_env():
    native, sync = (
        make_vec("cartpole-analytic", 3, mode, pole_mass=0.3, max_episode_steps=25)
        for mode in ("vector_entry_point", "sync")
    )
    assert native.parameters["pole_mass"] == 0.3
    default = make_vec("cartpole-analytic", 3, "vector_entry_point")
    assert_identical(native.reset(seed=2), sync.reset(seed=2), "reset")
    default.reset(seed=2)
    rng = np.random.default_rng(3)
    for t in range(100):
        actions = random_actions(native, rng)
        out = native.step(actions)
        assert_identical(out, sync.step(actions), f"step {t}")
        if t == 0:
            assert out[0].tobytes() != default.step(actions)[0].tobytes()


def test_matches_sync_at_the_registered_time_limit():
    """Without max_episode_steps the registered limit applies (1000 steps for the linear
    plant)."""
    native, sync = (make_vec("linear", 3, mode) for mode in ("vector_entry_point", "sync"))
    assert_identical(native.reset(seed=0), sync.reset(seed=0), "reset")
    rng = np.random.default_rng(1)
    truncated_at = []
    for t in range(1005):
        actions = rng.uniform(-0.1, 0.1, size=(3,))  # (N,) is accepted when n is 1
        out = native.step(actions)
        assert_identical(out, sync.step(actions), f"step {t}")
        if out[3].any():
            truncated_at.append(t)
    assert truncated_at == [999]


@pytest.mark.parametrize("plant", ["cartpole-analytic", "pendulum"])
def test_sub_env_seeded_s_is_plant_env_seeded_s(plant):
    env = PlantVectorEnv(3, plant=plant, max_episode_steps=-1)
    assert env.max_episode_steps is None
    obs, info = env.reset(seed=[9, 100, 3])
    assert info == {}
    for i, s in enumerate([9, 100, 3]):
        single_obs, _ = PlantEnv(plant).reset(seed=s)
        assert obs[i].tobytes() == single_obs.tobytes()
    obs, _ = env.reset(seed=40)
    for i in range(3):
        single = PlantEnv(plant)
        assert obs[i].tobytes() == single.reset(seed=40 + i)[0].tobytes()


def test_reset_options_state_and_mask_match_sync():
    native, sync = (
        make_vec("cartpole-analytic", 3, mode, max_episode_steps=30)
        for mode in ("vector_entry_point", "sync")
    )
    state = [0.1, 0.0, -0.02, 0.0]
    assert_identical(
        native.reset(seed=1, options={"state": state}),
        sync.reset(seed=1, options={"state": state}),
        "reset state",
    )
    actions = np.full((3, 1), 4.0)
    for t in range(40):
        assert_identical(native.step(actions), sync.step(actions), f"step {t}")
    mask = np.array([True, False, True])
    assert_identical(
        native.reset(seed=[3, 4, 5], options={"reset_mask": mask}),
        sync.reset(seed=[3, 4, 5], options={"reset_mask": mask}),
        "reset mask",
    )
    for t in range(40):
        assert_identical(native.step(actions), sync.step(actions), f"step after mask {t}")
    # One state per sub-environment, as three PlantEnv reset at them.
    states = np.array([[0.0, 0.1, 0.0, 0.0], [0.5, 0.0, 0.1, 0.0], [-1.0, 0.0, 0.0, 0.2]])
    obs, _ = native.reset(options={"state": states})
    assert obs.tobytes() == states.tobytes()
    out = native.step(actions)
    for i in range(3):
        single = PlantEnv("cartpole-analytic")
        single.reset(options={"state": states[i]})
        x, reward, terminated, _, info = single.step(actions[i])
        assert out[0][i].tobytes() == x.tobytes()
        assert (out[1][i], out[2][i], out[4]["cost"][i]) == (reward, terminated, info["cost"])


def test_returned_arrays_are_fresh_and_writable():
    env = PlantVectorEnv(2, plant="cartpole-analytic")
    obs0, _ = env.reset(seed=0)
    keep = obs0.copy()
    obs1, reward, terminated, truncated, info = env.step(np.zeros((2, 1)))
    assert obs0.tobytes() == keep.tobytes()
    for array in (obs0, obs1, reward, terminated, truncated, info["cost"], info["_cost"]):
        assert array.flags.writeable
    assert (obs1.dtype, reward.dtype, terminated.dtype, truncated.dtype) == (
        np.float64,
        np.float64,
        np.bool_,
        np.bool_,
    )
    obs1[:] = 0.0
    assert env.step(np.zeros((2, 1)))[0].any()


def one_line_error(kind, match, call, *args, **kwargs):
    with pytest.raises(kind, match=match) as caught:
        call(*args, **kwargs)
    assert "\n" not in str(caught.value)


def test_bad_arguments_raise_one_line_errors_naming_them():
    err = one_line_error
    err(ValueError, "num_envs", PlantVectorEnv, 0, plant="linear")
    err(ValueError, "num_envs", PlantVectorEnv, -3, plant="linear")
    err(TypeError, "num_envs", PlantVectorEnv, 2.0, plant="linear")
    err(TypeError, "num_envs", PlantVectorEnv, True, plant="linear")
    err(ValueError, "num_envs", gymnasium.make_vec, "edhdp/Linear-v0", num_envs=0)
    err(ValueError, "max_episode_steps", PlantVectorEnv, 2, plant="linear", max_episode_steps=0)
    err(TypeError, "max_episode_steps", PlantVectorEnv, 2, max_episode_steps=2.5)
    err(ValueError, "failure_cost", PlantVectorEnv, 2, failure_cost=-1.0)
    err(ValueError, "render_mode", PlantVectorEnv, 2, render_mode="human")
    err(ValueError, "render_mode", PlantVectorEnv, 2, render_mode="rgb")
    err(ValueError, "no_such", PlantVectorEnv, 2, no_such=1.0)
    err(ValueError, "unknown plant", PlantVectorEnv, 2, plant="nope")
    err(TypeError, "plant: CartPoleRk4VectorEnv is the plant 'cartpole-rk4'; PlantVectorEnv",
        edhdp.vector.vector_class("cartpole-rk4"), 2, plant="cartpole")

    env = PlantVectorEnv(3, plant="cartpole-analytic")
    err(ResetNeeded, "reset", env.step, np.zeros((3, 1)))
    err(TypeError, "seed", env.reset, seed="1")
    err(ValueError, "seed", env.reset, seed=-1)
    err(ValueError, "seed", env.reset, seed=2**64 - 2)  # its third sub-env would get 2**64
    err(ValueError, "seed", env.reset, seed=[1, 2])
    err(TypeError, "seed", env.reset, seed=[1, 2, 3.0])
    err(TypeError, "options", env.reset, options=[1])
    err(ValueError, "options", env.reset, options={"stat": [0.0] * 4})
    err(ValueError, "state", env.reset, options={"state": [0.0] * 3})
    err(ValueError, "state", env.reset, options={"state": [0.0, 0.0, 1.0, 0.0]})
    err(ValueError, "state", env.reset, options={"state": [np.nan, 0.0, 0.0, 0.0]})
    err(ValueError, "state", env.reset, options={"state": np.zeros((2, 4))})
    err(TypeError, "reset_mask", env.reset, options={"reset_mask": [True, False, True]})
    err(ValueError, "reset_mask", env.reset, options={"reset_mask": np.zeros(3, dtype=bool)})
    err(ValueError, "reset_mask", env.reset, options={"reset_mask": np.ones(2, dtype=bool)})

    obs, _ = env.reset(seed=0)
    err(ValueError, "actions", env.step, np.zeros((3, 2)))
    err(ValueError, "actions", env.step, np.zeros((2, 1)))
    err(ValueError, "actions", env.step, np.zeros(4))
    err(TypeError, "actions", env.step, [["a"], ["b"], ["c"]])
    err(TypeError, "actions", env.step, np.ones((3, 1), dtype=bool))
    err(ValueError, "actions: row 1 is not finite", env.step, np.array([[0.0], [np.inf], [0.0]]))
    # Nothing moved on a refused step: the next step is the first step from the reset.
    fresh = PlantVectorEnv(3, plant="cartpole-analytic")
    fresh.reset(seed=0)
    assert_identical(env.step(np.zeros((3, 1))), fresh.step(np.zeros((3, 1))), "after")
    env.reset(seed=0)
    err(RuntimeError, "cost .* not finite", env.step, np.full((3, 1), 1e200))


def test_a_non_finite_action_of_an_autoresetting_sub_env_is_ignored_as_sync_does():
    native, sync = (
        make_vec("cartpole-analytic", 2, mode, max_episode_steps=3)
        for mode in ("vector_entry_point", "sync")
    )
    assert_identical(native.reset(seed=4), sync.reset(seed=4), "reset")
    for t in range(3):
        assert_identical(native.step(np.zeros((2, 1))), sync.step(np.zeros((2, 1))), t)
    nan = np.full((2, 1), np.nan)  # both sub-environments reset on this step
    out = native.step(nan)
    assert_identical(out, sync.step(nan), "autoreset step")
    assert out[4] == {}  # no sub-environment stepped: no cost


def test_gymnasium_vector_wrappers_see_the_same_episodes():
    """RecordEpisodeStatistics (which reads the autoreset mode and the flags) reports the same
    episodes, returns and lengths on the native env as on the sync one."""
    native, sync = (
        RecordEpisodeStatistics(make_vec("cartpole-analytic", 3, mode, max_episode_steps=50))
        for mode in ("vector_entry_point", "sync")
    )
    native.reset(seed=np.array([8, 9, 10]))
    sync.reset(seed=[8, 9, 10])
    rng = np.random.default_rng(5)
    episodes = 0
    for t in range(200):
        actions = random_actions(native, rng)
        info_native, info_sync = native.step(actions)[4], sync.step(actions)[4]
        assert ("episode" in info_native) == ("episode" in info_sync), t
        if "episode" in info_native:
            episodes += int(info_native["_episode"].sum())
            for key in ("r", "l"):
                assert_identical(info_native["episode"][key], info_sync["episode"][key], key)
            assert_identical(info_native["_episode"], info_sync["_episode"], "_episode")
    assert episodes > 3


@pytest.mark.parametrize("plant", ["cartpole-analytic", "linear", "double-cartpole"])
def test_rgb_array_frames_equal_sync_frames(plant):
    """Each sub-environment's frame equals the frame of the same sub-environment under sync,
    through terminations, truncations and autoresets."""
    native = gymnasium.make_vec(
        edhdp.ENV_IDS[plant], num_envs=3, vectorization_mode="vector_entry_point",
        render_mode="rgb_array", max_episode_steps=15,
    )
    sync = gymnasium.make_vec(
        edhdp.ENV_IDS[plant], num_envs=3, vectorization_mode="sync",
        render_mode="rgb_array", max_episode_steps=15,
    )
    rng = np.random.default_rng(3)
    native.reset(seed=11)
    sync.reset(seed=11)
    for step in range(40):
        for a, b in zip(native.render(), sync.render()):
            assert a.dtype == np.uint8 and a.shape == b.shape and np.array_equal(a, b), step
        actions = random_actions(native, rng)
        native.step(actions)
        sync.step(actions)
    frames = native.render()
    assert len(frames) == 3 and frames[0].ndim == 3

"""render_mode="rgb_array" and "human" (edhdp/render.py): frames of every plant, drawn from its
registered parameters and state, deterministic, through Gymnasium's checker and its
RenderCollection wrapper; the missing-extra error of "human"; the render modes' errors."""

import math
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from conftest import unexpected_check_env_warnings
from gymnasium.wrappers import RenderCollection

import edhdp
from edhdp import render

PLANTS = edhdp.plant_names()


def frame_at(plant, state, **params):
    env = edhdp.make(plant, render_mode="rgb_array", **params)
    env.reset(options={"state": state})
    return env.render()


def other_state(env):
    """A state of the observation space away from the origin in every component."""
    bounds = np.array(env.unwrapped.plant.failure_bounds)
    return np.where(np.isfinite(bounds), 0.5 * bounds, 0.5).tolist()


@pytest.mark.parametrize("plant", PLANTS)
def test_a_frame_is_an_rgb_image_of_the_state(plant):
    env = edhdp.make(plant, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (render.HEIGHT, render.WIDTH, 3) == (400, 600, 3)
    assert frame.dtype == np.uint8
    # Something is drawn on the white background, and the frame is the caller's own copy.
    assert (frame != 255).any(axis=2).sum() > 100
    frame[...] = 0
    assert env.render().max() == 255


@pytest.mark.parametrize("plant", PLANTS)
def test_a_frame_changes_with_the_state_and_only_with_it(plant):
    env = edhdp.make(plant, render_mode="rgb_array")
    origin = [0.0] * len(env.unwrapped.state_names)
    other = other_state(env)
    a, b = frame_at(plant, origin), frame_at(plant, other)
    assert not np.array_equal(a, b)
    assert np.array_equal(a, frame_at(plant, origin))
    assert np.array_equal(b, frame_at(plant, other))


@pytest.mark.parametrize("plant", PLANTS)
def test_the_same_episode_gives_the_same_frames(plant):
    def episode():
        env = edhdp.make(plant, render_mode="rgb_array")
        env.reset(seed=3)
        rng = np.random.default_rng(3)
        frames = [env.render()]
        for _ in range(40):
            env.step(rng.uniform(-1, 1, env.action_space.shape))
            frames.append(env.render())
        return np.stack(frames)

    first = episode()
    assert np.array_equal(first, episode())
    assert len({f.tobytes() for f in first}) > 1, "the frames follow the episode"


def test_the_scene_comes_from_the_registry_and_the_parameters():
    for plant in PLANTS:
        native = edhdp.NativePlant(plant)
        assert render.Renderer(native).family == (native.twin_of or plant)
    # A twin shares its rapier plant's parameters, so its frames.
    state = [0.3, 0.0, 0.1, 0.0]
    assert np.array_equal(frame_at("cartpole", state), frame_at("cartpole-analytic", state))
    # The pole is drawn at its registered length: a longer pole reaches higher.
    def top_row(frame):
        return np.argmax((frame != 255).any(axis=(1, 2)))

    state = [0.0, 0.0, 0.0, 0.0]
    assert top_row(frame_at("cartpole", state, pole_half_length=1.0)) < top_row(
        frame_at("cartpole", state)
    )
    # The pendulum's theta is counter-clockwise: a positive angle leans left of the pivot.
    frame = frame_at("pendulum", [0.5, 0.0])
    columns = np.flatnonzero((frame == render._POLE).all(axis=2).any(axis=0))
    assert columns.max() <= render.WIDTH / 2 + 3 and columns.min() < render.WIDTH / 2 - 50
    # The cart-pole's theta leans towards +x, to the right.
    frame = frame_at("cartpole", [0.0, 0.0, 0.2, 0.0])
    columns = np.flatnonzero((frame == render._POLE).all(axis=2).any(axis=0))
    assert columns.min() >= render.WIDTH / 2 - 3 and columns.max() > render.WIDTH / 2 + 10


def test_the_linear_plants_plane_keeps_the_episodes_trace():
    env = edhdp.make("linear", render_mode="rgb_array")
    env.reset(seed=0)
    trace = (env.render() == render._TRACE).all(axis=2).sum()
    assert trace == 0
    for _ in range(200):
        env.step([0.0])
    longer = (env.render() == render._TRACE).all(axis=2).sum()
    assert longer > 200
    env.reset(seed=0)
    assert (env.render() == render._TRACE).all(axis=2).sum() == 0, "a reset starts afresh"
    # A state far beyond the axes widens them, and its dot stays on the frame.
    env.reset(options={"state": [1e6, -1e6]})
    assert ((env.render() == render._DOT).all(axis=2)).sum() > 10


def test_gymnasium_make_renders_the_rapier_cartpole():
    env = gymnasium.make("edhdp/CartPole-rapier-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step([1.0])
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    env.close()


@pytest.mark.parametrize("plant", PLANTS)
def test_gymnasium_check_env_passes_with_rgb_array(plant):
    env = gymnasium.make(edhdp.ENV_IDS[plant], render_mode="rgb_array")
    # check_env renders the environment, then each mode of its metadata (human too).
    assert unexpected_check_env_warnings(env) == []


@pytest.mark.parametrize("plant", PLANTS)
def test_metadata_declares_the_modes_and_the_plants_frame_rate(plant):
    env = edhdp.make(plant, render_mode="rgb_array").unwrapped
    dt = env.plant.dt
    fps = env.metadata["render_fps"]
    assert env.metadata["render_modes"] == ["rgb_array", "human"]
    assert isinstance(fps, int)
    assert fps == (round(1 / dt) if dt is not None else render.DISCRETE_FPS)
    assert type(env).metadata == env.metadata
    assert {"pendulum": 50, "double-cartpole": 100, "linear": 50}.get(plant, fps) == fps


def test_the_frame_rate_follows_the_instances_dt():
    env = edhdp.make("pendulum", dt=0.04, render_mode="rgb_array").unwrapped
    assert env.metadata["render_fps"] == 25
    assert type(env).metadata["render_fps"] == 50


def test_render_collection_captures_an_episode():
    steps = 60
    env = RenderCollection(
        gymnasium.make(
            "edhdp/Pendulum-rapier-v0", render_mode="rgb_array", max_episode_steps=steps
        )
    )
    env.reset(seed=1)
    truncated = terminated = False
    k = 0
    while not (terminated or truncated):
        _, _, terminated, truncated, _ = env.step([0.0])
        k += 1
    frames = env.render()
    assert len(frames) == k + 1 and k <= steps
    assert all(f.shape == (400, 600, 3) and f.dtype == np.uint8 for f in frames)
    # Gymnasium's "rgb_array_list" is the same collection.
    listed = gymnasium.make("edhdp/Pendulum-rapier-v0", render_mode="rgb_array_list")
    listed.reset(seed=1)
    for _ in range(k):
        listed.step([0.0])
    again = listed.render()
    assert len(again) == len(frames)
    assert all(np.array_equal(a, b) for a, b in zip(frames, again))


@pytest.mark.filterwarnings("ignore:.*not in the possible render_modes")
def test_unknown_render_modes_are_named():
    known = r"render_mode: unknown mode 'ansi' \(known: None, 'rgb_array', 'human'\)"
    with pytest.raises(ValueError, match=known):
        edhdp.make("cartpole", render_mode="ansi")
    with pytest.raises(ValueError, match="render_mode"):
        edhdp.PlantEnv("linear", render_mode="rgb")
    with pytest.raises(TypeError, match="render_mode: expected None or one of"):
        edhdp.PlantEnv("linear", render_mode=1)


def test_render_without_a_mode_warns_and_returns_none():
    env = edhdp.make("cartpole").unwrapped
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("no render_mode" in str(w.message) for w in caught)


def test_human_rendering_shows_the_frames():
    pygame = pytest.importorskip("pygame")
    # conftest.py sets SDL_VIDEODRIVER=dummy: a window without a display.
    env = edhdp.make("cartpole", render_mode="human").unwrapped
    env.reset(seed=0)
    for _ in range(3):
        env.step([1.0])
    assert env.render() is None
    shown = np.transpose(pygame.surfarray.array3d(pygame.display.get_surface()), (1, 0, 2))
    assert np.array_equal(shown, env._renderer.frame())
    env.close()
    assert not pygame.display.get_init()


def test_human_rendering_without_pygame_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # `import pygame` raises ImportError
    with pytest.raises(gymnasium.error.DependencyNotInstalled) as caught:
        edhdp.make("pendulum", render_mode="human")
    message = str(caught.value)
    assert message == (
        "render_mode='human' needs pygame: pip install edhdp[render] (or pip install pygame)"
    )
    # The other modes need no pygame.
    assert edhdp.make("pendulum", render_mode="rgb_array").unwrapped.render_mode == "rgb_array"


def test_rendering_leaves_the_episode_unchanged():
    def rollout(**kwargs):
        env = edhdp.make("double-cartpole", **kwargs)
        out = [env.reset(seed=4)[0]]
        for k in range(50):
            obs, reward, terminated, truncated, _ = env.step([math.sin(k)])
            out.append(np.append(obs, [reward, terminated, truncated]))
        return np.concatenate(out)

    assert np.array_equal(rollout(), rollout(render_mode="rgb_array"))

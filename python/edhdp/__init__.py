"""Event-driven dHDP's plants as Gymnasium environments, and its benchmark as a library.

>>> import edhdp
>>> env = edhdp.make("cartpole")            # or gymnasium.make("edhdp/CartPole-rapier-v0")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step([1.0])
>>> results = edhdp.bench(plant="linear", beta=0.01, seeds=2)
>>> results["cells"][0]["aggregate"]["runs"]
2

Every plant of the Rust registry (``plant_names()``) is registered with Gymnasium at import,
under the id :func:`env_id` gives, its entry point the plant's own class
(:func:`plant_class`, whose docstring documents the plant); see :mod:`edhdp.envs` for the
spaces, the reward, the resets and rendering (``render_mode="rgb_array"`` or ``"human"``),
and :mod:`edhdp.vector` for the native vector environment ``gymnasium.make_vec`` builds.
:func:`bench` and :func:`sweep` call the library's runs (what ``edhdp bench`` and
``edhdp sweep`` call) in this process, :func:`evaluate` runs your own learner under the
suite's protocol; each takes its options as typed keyword arguments and returns the results
file as a :class:`~edhdp.results.ResultsFile` (typed dicts of the schema of
docs/results-format.md), written to a file only when ``out`` is given (:mod:`edhdp.runs`).
A bad option raises :class:`OptionError`, one of the wrong type :class:`OptionTypeError`,
each naming it in ``argument`` (:mod:`edhdp.errors`). :func:`to_rliable` gives a results
file's scores in rliable's layout; :func:`report` makes the HTML page of results files that
``edhdp report`` writes (:mod:`edhdp.pages`). The package is typed (``py.typed``; stubs of the native
module in ``_edhdp.pyi``).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from . import _checks
from ._edhdp import NativePlant, lqr_gain, plant_names
from ._edhdp import __version__
from .envs import NormalisedAction, PlantEnv, env_id, plant_class
from .errors import EdhdpError, OptionError, OptionTypeError
from .pages import report
from .results import ResultsFile
from .rliable import to_rliable
from .runs import Learner, RunSettings, bench, evaluate, sweep
from .vector import PlantVectorEnv, vector_class

__all__ = [
    "ENV_IDS",
    "EdhdpError",
    "Learner",
    "NativePlant",
    "NormalisedAction",
    "OptionError",
    "OptionTypeError",
    "PlantEnv",
    "PlantVectorEnv",
    "ResultsFile",
    "RunSettings",
    "bench",
    "env_id",
    "evaluate",
    "lqr_gain",
    "make",
    "plant_class",
    "plant_names",
    "report",
    "sweep",
    "to_rliable",
    "__version__",
]

#: The Gymnasium id of every registered plant, by plant name.
ENV_IDS: dict[str, str] = {}

for _plant in plant_names():
    ENV_IDS[_plant] = env_id(_plant)
    gymnasium.register(
        id=ENV_IDS[_plant],
        entry_point=f"edhdp.envs:{plant_class(_plant).__name__}",
        vector_entry_point=f"edhdp.vector:{vector_class(_plant).__name__}",
        max_episode_steps=NativePlant(_plant).default_steps,
    )
del _plant


def make(name: str, *, normalised: bool = False, **params: Any) -> gymnasium.Env[Any, Any]:
    """``gymnasium.make`` of a plant by its name (``"cartpole"``) or id (``"edhdp/CartPole-rapier-v0"``).

    ``normalised=True`` wraps it in :class:`~edhdp.envs.NormalisedAction`: a float32 action
    space ``[-1, 1]`` scaled to the actuator's range, the form Stable-Baselines3 recommends
    (``edhdp.baselines`` trains on it).

    ``params`` are the plant's physical parameters by name (``cart_friction=0.0``),
    ``failure_cost``, and ``gymnasium.make``'s own (``max_episode_steps=500``). A ``name``
    that is not a str raises :class:`OptionTypeError`, an unknown one :class:`OptionError`
    (both with ``argument == "name"``); a ``render_mode`` that is not ``None`` or a str, an
    :class:`OptionTypeError` of ``render_mode``; a ``max_episode_steps`` that is not a
    positive integer, an ``OptionError`` of it (before Gymnasium sees either).
    """
    if not isinstance(name, str):
        raise OptionTypeError(
            f"name: expected a plant name or a Gymnasium id (a str), got {name!r}", "name"
        )
    if name in ENV_IDS:
        name = ENV_IDS[name]
    elif not name.startswith("edhdp/") and f"edhdp/{name}" in ENV_IDS.values():
        name = f"edhdp/{name}"
    if name not in ENV_IDS.values():
        known = ", ".join(ENV_IDS)
        raise OptionError(f"unknown plant or environment '{name}' (plants: {known})", "name")
    if "render_mode" in params:
        # Checked here: gymnasium.make reads it (rgb_array_list, ...) before the environment.
        mode = params["render_mode"]
        if mode is not None and not isinstance(mode, str):
            raise OptionTypeError(
                f"render_mode: expected None or a mode such as 'rgb_array', got {mode!r}",
                "render_mode",
            )
    if params.get("max_episode_steps") is not None:
        steps = params["max_episode_steps"]
        params["max_episode_steps"] = _checks.integer("max_episode_steps", steps, low=1)
    if not isinstance(normalised, (bool, np.bool_)):
        raise OptionTypeError(
            f"normalised: expected True or False, got {normalised!r}", "normalised"
        )
    env = gymnasium.make(name, **params)
    return NormalisedAction(env) if normalised else env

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
:func:`evaluate` runs your own learner under the suite's protocol; :func:`to_rliable` gives a results file's scores in rliable's layout. :func:`bench` and :func:`sweep` call the library's runs (what ``edhdp bench`` and
``edhdp sweep`` call) in this process and return their results file as Python dicts (the schema of the files, docs/results-format.md).
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any

import gymnasium

from ._edhdp import (
    NativePlant,
    lqr_gain,
    plant_names,
    run_bench,
    run_evaluate,
    run_sweep,
    write_results,
)
from ._edhdp import __version__
from .envs import PlantEnv, env_id, plant_class
from .rliable import to_rliable
from .vector import PlantVectorEnv, vector_class

__all__ = [
    "ENV_IDS",
    "NativePlant",
    "PlantEnv",
    "PlantVectorEnv",
    "bench",
    "env_id",
    "evaluate",
    "lqr_gain",
    "make",
    "plant_class",
    "plant_names",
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


def make(name: str, **params: Any) -> gymnasium.Env:
    """``gymnasium.make`` of a plant by its name (``"cartpole"``) or id (``"edhdp/CartPole-rapier-v0"``).

    ``params`` are the plant's physical parameters by name (``cart_friction=0.0``),
    ``failure_cost``, and ``gymnasium.make``'s own (``max_episode_steps=500``).
    """
    if not isinstance(name, str):
        raise TypeError(
            f"name: expected a plant name or a Gymnasium id (a str), got {name!r}"
        )
    if name in ENV_IDS:
        name = ENV_IDS[name]
    elif not name.startswith("edhdp/") and f"edhdp/{name}" in ENV_IDS.values():
        name = f"edhdp/{name}"
    if name not in ENV_IDS.values():
        known = ", ".join(ENV_IDS)
        raise ValueError(f"unknown plant or environment '{name}' (plants: {known})")
    return gymnasium.make(name, **params)


def _run(native: Any, options: dict[str, Any]) -> dict[str, Any]:
    if options.get("out") is not None:
        return json.loads(native(options))
    with tempfile.TemporaryDirectory(prefix="edhdp-") as tmp:
        options["out"] = os.path.join(tmp, "results.json")
        return json.loads(native(options))


def bench(plant: str = "linear", **options: Any) -> dict[str, Any]:
    """``edhdp bench``: one configuration over several seeds; returns the results file as a dict.

    Options are the command's flags with ``_`` for ``-`` (``edhdp bench --help``): e.g.
    ``beta=0.01, seeds=5, steps=2000, protocol="physics", noise=["sensor:gauss:0,0.01"]``;
    lists of numbers as sequences (``x0=[0.1, 0]``), ``plant_param`` as a dict, ``redraw`` as
    ``(failures, within)`` or ``"off"``. The file is written to ``out`` if given, otherwise to a
    temporary file that is removed. A bad or unknown option raises ``ValueError`` with a
    one-line message that names it; an output that cannot be written ``OSError``. The runs use
    ``threads`` worker threads (0, the default, is one per core) with the GIL released; an
    interrupt (Ctrl-C) is seen once they have finished.
    """
    return _run(run_bench, {"plant": plant, **options})


def sweep(plant: str | list[str] = "all", **options: Any) -> dict[str, Any]:
    """``edhdp sweep``: every (plant, trigger) cell over the same seeds; returns the results
    file as a dict.

    ``plant`` is a name, a list of names or ``"all"``; options are the command's flags with
    ``_`` for ``-`` (``edhdp sweep --help``): e.g. ``betas=[0, 0.01], seeds=3,
    triggers="periodic:2,4"``. Otherwise as :func:`bench`.
    """
    return _run(run_sweep, {"plant": plant, **options})


def evaluate(learner: Any, plant: str = "linear", **options: Any) -> dict[str, Any]:
    """Your own learner under the suite's protocol; returns a results file (a bench) as a dict.

    ``learner`` is an object with ``act(x) -> u`` (a sequence of the plant's control
    dimension, or a number), and optionally ``reset(seed)``, called before each run, and
    ``learn(x, u, r, x_next, failed) -> bool``, true when it updated. The suite runs the same
    trials as ``edhdp bench`` (the same seeded starts, failure rules, trial limits, success
    definition, noise and metrics) with the trigger rule ``trigger`` (a rule that needs only
    the state: ``periodic``, ``relative``, ``absolute``, ``etdhp``, or any at its
    time-driven parameter; default ``paper:0``, every step): at an event it calls ``learn``
    with the last step's transition (from ``x(k-1)`` under ``u(k-1)``, its cost
    ``r = x'Qx + u'Ru``, to ``x(k)``) and then ``act(x(k))``; the control is held between
    events; at a failure it calls ``learn(..., failed=True)`` with the failure cost added.
    Options are :func:`bench`'s (``seeds``, ``steps``, ``max_trials``, ``protocol``,
    ``noise``, ...), and ``out`` (with ``force``) to write the file, but no ``trace`` or
    ``threads``: the runs go one after the other in this thread. The file's learner is
    ``python:<module.Class>``; each run carries the LQR yardstick's cost, so ``edhdp
    compare`` and ``edhdp plot`` read it beside a Rust run. An exception the learner raises
    is raised again.
    """
    out = options.pop("out", None)
    force = bool(options.pop("force", False))
    text = run_evaluate(learner, {"plant": plant, **options})
    if out is not None:
        write_results(text, os.fspath(out), force)
    return json.loads(text)

"""Event-driven dHDP's plants as Gymnasium environments, and its benchmark as a library.

>>> import edhdp
>>> env = edhdp.make("cartpole")            # or gymnasium.make("edhdp/CartPole-rapier-v0")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step([1.0])
>>> results = edhdp.bench(plant="linear", beta=0.01, seeds=2)
>>> results["cells"][0]["aggregate"]["runs"]
2

Every plant of the Rust registry (``plant_names()``) is registered with Gymnasium at import,
under the id :func:`env_id` gives; see :mod:`edhdp.envs` for the spaces, the reward and the
resets. :func:`bench` and :func:`sweep` run ``edhdp bench`` and ``edhdp sweep`` in this
process and return their results file as Python dicts (the schema of the files, docs/results.md).
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any

import gymnasium

from ._edhdp import NativePlant, plant_names, run_results
from ._edhdp import __version__
from .envs import PlantEnv, env_id

__all__ = [
    "ENV_IDS",
    "NativePlant",
    "PlantEnv",
    "bench",
    "env_id",
    "make",
    "plant_names",
    "sweep",
    "__version__",
]

#: The Gymnasium id of every registered plant, by plant name.
ENV_IDS: dict[str, str] = {}

for _plant in plant_names():
    ENV_IDS[_plant] = env_id(_plant)
    gymnasium.register(
        id=ENV_IDS[_plant],
        entry_point="edhdp.envs:PlantEnv",
        kwargs={"plant": _plant},
        max_episode_steps=NativePlant(_plant).default_steps,
    )
del _plant


def make(name: str, **params: Any) -> gymnasium.Env:
    """``gymnasium.make`` of a plant by its name (``"cartpole"``) or id (``"edhdp/CartPole-rapier-v0"``).

    ``params`` are the plant's physical parameters by name (``cart_friction=0.0``),
    ``failure_cost``, and ``gymnasium.make``'s own (``max_episode_steps=500``).
    """
    if name in ENV_IDS:
        name = ENV_IDS[name]
    elif not name.startswith("edhdp/") and f"edhdp/{name}" in ENV_IDS.values():
        name = f"edhdp/{name}"
    if name not in ENV_IDS.values():
        known = ", ".join(ENV_IDS)
        raise ValueError(f"unknown plant or environment '{name}' (plants: {known})")
    return gymnasium.make(name, **params)


# Options that are switches on the command line: present or absent.
_SWITCHES = {"force", "resume"}


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)  # round-trips exactly
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    return str(v)


def _arguments(options: dict[str, Any]) -> list[str]:
    """Command-line arguments for keyword options: ``l_c=0.3`` is ``--l-c=0.3``, a list is
    comma-separated (``x0=[0, 1]``), a list of ``noise`` repeats the flag."""
    args = []
    for key, value in options.items():
        if value is None:
            continue
        flag = "--" + key.replace("_", "-")
        if key in _SWITCHES:
            if value:
                args.append(flag)
        elif key == "noise" and not isinstance(value, str):
            args.extend(f"{flag}={_value(v)}" for v in value)
        elif isinstance(value, (list, tuple)):
            args.append(f"{flag}={','.join(_value(v) for v in value)}")
        else:
            args.append(f"{flag}={_value(value)}")
    return args


def _run(command: str, options: dict[str, Any]) -> dict[str, Any]:
    if options.get("out") is not None:
        return json.loads(run_results([command, *_arguments(options)]))
    with tempfile.TemporaryDirectory(prefix="edhdp-") as tmp:
        options["out"] = os.path.join(tmp, f"{command}.json")
        return json.loads(run_results([command, *_arguments(options)]))


def bench(plant: str = "linear", **options: Any) -> dict[str, Any]:
    """``edhdp bench``: one configuration over several seeds; returns the results file as a dict.

    Options are the command's flags with ``_`` for ``-`` (``edhdp bench --help``): e.g.
    ``beta=0.01, seeds=5, steps=2000, protocol="physics", noise=["sensor:gauss:0,0.01"]``.
    The file is written to ``out`` if given, otherwise to a temporary file that is removed.
    Bad options raise ``ValueError`` with the command line's one-line message. The runs use
    ``threads`` worker threads (0, the default, is one per core) with the GIL released; an
    interrupt (Ctrl-C) is seen once they have finished.
    """
    return _run("bench", {"plant": plant, **options})


def sweep(plant: str | list[str] = "all", **options: Any) -> dict[str, Any]:
    """``edhdp sweep``: every (plant, trigger) cell over the same seeds; returns the results
    file as a dict.

    ``plant`` is a name, a list of names or ``"all"``; options are the command's flags with
    ``_`` for ``-`` (``edhdp sweep --help``): e.g. ``betas=[0, 0.01], seeds=3,
    triggers="periodic:2,4"``. Otherwise as :func:`bench`.
    """
    return _run("sweep", {"plant": plant, **options})

"""Every parameter the library's errors name (``edhdp._edhdp.FIELDS``, the library's own
list), given a bad value through the Python functions: the ``OptionError``'s ``argument`` is
the keyword that sets it, taken from the field the library's error carries."""

import json
import pathlib

import pytest

import edhdp
import edhdp._edhdp
from edhdp import OptionError

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = str(ROOT / "results" / "sweep.json")

# The keyword of each field where the functions spell it otherwise.
KEYWORD = {"plant_parameters": "plant_param"}

# The fields of `edhdp reproduce`, which has no Python function.
COMMAND_LINE_ONLY = {"plants", "parts", "physics_seeds", "frontier_seeds", "si_wang_seeds", "si_wang_steps"}


def weights(path: pathlib.Path) -> str:
    """A weights file for the linear plant, as ``init`` reads it."""
    path.write_text(
        json.dumps(
            {
                "critic_input": [[0.1] * 3] * 6,
                "critic_output": [0.1] * 6,
                "actor_input": [[0.1, -0.2]] * 6,
                "actor_output": [[0.1]] * 6,
            }
        )
    )
    return str(path)


def cases(tmp: pathlib.Path):
    """For each field, a call that gives it a bad value."""
    out = str(tmp / "out.json")
    init = weights(tmp / "init.json")
    return {
        "plant": lambda: edhdp.bench("nope"),
        "beta": lambda: edhdp.bench(beta=-1),
        "betas": lambda: edhdp.sweep("linear", betas=[0, 0]),
        "trigger": lambda: edhdp.bench(learner="lqr", trigger="paper:0.5"),
        "triggers": lambda: edhdp.sweep("linear", triggers="nope"),
        "protocol": lambda: edhdp.bench(protocol="si-wang"),
        "learner": lambda: edhdp.bench(learner="nope"),
        "seeds": lambda: edhdp.bench(seeds=0),
        "seed": lambda: edhdp.bench(seed=2**64 - 1, seeds=2),
        "steps": lambda: edhdp.bench(steps=0),
        "max_trials": lambda: edhdp.bench(max_trials=0),
        "step_budget": lambda: edhdp.bench(step_budget=0),
        "failure_cost": lambda: edhdp.bench(failure_cost=-1),
        "init": lambda: edhdp.bench(learner="lqr", init=init),
        "noise": lambda: edhdp.bench(noise="nowhere:gauss:0,1"),
        "x0": lambda: edhdp.bench(x0=[1, 2, 3]),
        "q": lambda: edhdp.bench(q=[1, 2, 3]),
        "r": lambda: edhdp.bench(r=[-1]),
        "l_c": lambda: edhdp.bench(l_c=-1),
        "l_a": lambda: edhdp.bench(l_a=-1),
        "rate_decrement": lambda: edhdp.bench(rate_decrement=-1),
        "rate_every": lambda: edhdp.bench(rate_every=0),
        "rate_floor": lambda: edhdp.bench(rate_floor=-1),
        "alpha": lambda: edhdp.bench(alpha=-1),
        "critic_hidden": lambda: edhdp.bench(critic_hidden=0),
        "actor_hidden": lambda: edhdp.bench(actor_hidden=0),
        "critic_bias": lambda: edhdp.bench(learner="grhdp", critic_bias=True),
        "input_scale": lambda: edhdp.bench(input_scale=[1]),
        "init_range": lambda: edhdp.bench(init_range=-1),
        "critic_cycles": lambda: edhdp.bench(critic_cycles=0),
        "actor_cycles": lambda: edhdp.bench(actor_cycles=0),
        "critic_tolerance": lambda: edhdp.bench(critic_tolerance=-1),
        "actor_tolerance": lambda: edhdp.bench(actor_tolerance=-1),
        "critic_rescale": lambda: edhdp.bench(critic_rescale=-1),
        "critic_first": lambda: edhdp.bench(learner="grhdp", critic_first=True),
        "bang_bang": lambda: edhdp.bench(bang_bang=-1),
        "dead_band": lambda: edhdp.bench(dead_band=-1),
        "plant_parameters": lambda: edhdp.bench(plant_param={"nope": 1.0}),
        "trial_spread": lambda: edhdp.bench("cartpole", trial_spread=[1]),
        "redraw": lambda: edhdp.bench(redraw=(1, 5)),
        "divergence_limit": lambda: edhdp.bench(divergence_limit=0),
        "trace": lambda: edhdp.bench(out=out, trace=out),
        "threads": lambda: edhdp.bench(threads=10**6),
        "shard": lambda: edhdp.sweep("linear", shard="3/2"),
        "resume": lambda: edhdp.sweep("linear", resume=True),
        "time_threshold": lambda: edhdp.report(SWEEP, time_threshold=-1),
        "base": lambda: edhdp.report(SWEEP, base=[SWEEP, SWEEP]),
    }


def test_every_parameter_error_names_its_argument(tmp_path):
    calls = cases(tmp_path)
    assert set(calls) <= set(edhdp._edhdp.FIELDS), set(calls) - set(edhdp._edhdp.FIELDS)
    for field in edhdp._edhdp.FIELDS:
        if field in COMMAND_LINE_ONLY:
            continue
        assert field in calls, f"no case gives the field {field} a bad value from Python"
        with pytest.raises(OptionError) as refused:
            calls[field]()
        keyword = KEYWORD.get(field, field)
        assert refused.value.argument == keyword, (field, str(refused.value))
        assert "\n" not in str(refused.value), str(refused.value)

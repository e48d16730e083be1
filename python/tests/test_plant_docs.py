"""Each plant's own environment class (edhdp/envs.py) and its documentation (edhdp/plant_docs.py):
Gymnasium's sections, written from the plant's registered data; the ids from the registry's
twin relation, their entry points, and the id tables of docs/plants.md and the README."""

import math
import pathlib
import pydoc
import re

import gymnasium
import numpy as np
import pytest

import edhdp
from edhdp import envs

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANTS = edhdp.plant_names()
SECTIONS = [
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Starting State",
    "Episode End",
    "Arguments",
    "Version History",
]


def section(doc, title):
    """The text of section ``title`` of a class docstring (up to the next heading)."""
    body = doc.split(f"## {title}\n", 1)[1]
    return body.split("\n## ", 1)[0]


@pytest.mark.parametrize("plant", PLANTS)
def test_each_plant_has_its_class_with_gymnasiums_sections(plant):
    cls = edhdp.plant_class(plant)
    assert issubclass(cls, edhdp.PlantEnv) and cls.plant_name == plant
    assert getattr(envs, cls.__name__) is cls and cls.__module__ == "edhdp.envs"
    doc = cls.__doc__
    headings = re.findall(r"^## (.+)$", doc, flags=re.M)
    assert headings == SECTIONS
    assert doc.startswith(f"``{edhdp.ENV_IDS[plant]}``: the plant ``{plant}``")


@pytest.mark.parametrize("plant", PLANTS)
def test_the_documentation_is_the_plants_data(plant):
    native = edhdp.NativePlant(plant)
    doc = edhdp.plant_class(plant).__doc__
    flat = " ".join(doc.split())
    assert " ".join(native.description[1:].split()) in flat
    # The observation table: one row per state component, with its bounds.
    table = [
        line for line in section(doc, "Observation Space").splitlines() if line.startswith("| ")
    ][1:]
    assert len(table) == len(native.state_names)
    for i, (row, name, bound) in enumerate(zip(table, native.state_names, native.failure_bounds)):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[0] == str(i) and cells[1] == f"``{name}``"
        assert float(cells[3]) == pytest.approx(-2 * bound, rel=1e-5)
        assert float(cells[4]) == pytest.approx(2 * bound, rel=1e-5)
    # Every physical parameter with its exact default and unit, then the other arguments.
    arguments = section(doc, "Arguments")
    for name, value, unit in native.parameters:
        assert f"| ``{name}`` | {value!r} | {unit or '–'} |" in arguments
    assert "| ``failure_cost`` | 0.0 |" in arguments and "| ``render_mode`` | None |" in arguments
    # The action space is the environment's own.
    env = edhdp.make(plant).unwrapped
    assert f"``{env.action_space!r}``" in section(doc, "Action Space")
    # The cost, the starts and the end.
    rewards = " ".join(section(doc, "Rewards").split())
    m = len(native.state_names)
    q = np.array(native.q).reshape(m, m)
    if np.count_nonzero(q - np.diag(np.diag(q))) == 0:
        assert "Q = diag(" + ", ".join(f"{v:.6g}" for v in np.diag(q)) + ")" in rewards
    start = " ".join(section(doc, "Starting State").split())
    assert "(" + ", ".join(f"{v:.6g}" for v in native.default_x0) + ")" in start
    if any(h > 0 for h in native.initial_spread):
        assert "reset(seed=s)" in start
    end = " ".join(section(doc, "Episode End").split())
    assert f"``max_episode_steps`` = {native.default_steps} steps" in end
    for name, bound in zip(native.state_names, native.failure_bounds):
        assert (f"``|{name}| > {bound:.6g}" in end) == math.isfinite(bound)
    if all(math.isinf(b) for b in native.failure_bounds):
        assert "never" in end


def test_help_shows_the_pendulums_sections():
    text = pydoc.render_doc(edhdp.make("pendulum").unwrapped, renderer=pydoc.plaintext)
    assert "class PendulumRapierEnv(PlantEnv)" in text
    for title in SECTIONS:
        assert f"## {title}" in text
    assert "``half_length`` | 0.5 | m" in text and "``|theta| > 1.5708 rad (90°)``" in text


def test_the_ids_come_from_the_registrys_twins():
    for plant in PLANTS:
        native = edhdp.NativePlant(plant)
        name, _, version = edhdp.ENV_IDS[plant].rpartition("-v")
        assert version == "0"
        if native.twin_of is not None:
            suffix = plant[len(native.twin_of) + 1 :]
            assert name.endswith(f"-{suffix}")
            assert name[: -len(suffix) - 1] + "-rapier" == edhdp.ENV_IDS[native.twin_of][:-3]
        elif envs.twins(plant):
            assert name.endswith("-rapier")
            assert all(edhdp.NativePlant(t).twin_of == plant for t in envs.twins(plant))
        else:
            assert "-" not in name.split("/", 1)[1]
    assert envs.twins("cartpole") == ["cartpole-analytic", "cartpole-rk4"]
    assert envs.twins("linear") == [] and envs.twins("pendulum-rk4") == []
    with pytest.raises(ValueError, match="unknown plant 'cart'"):
        envs.twins("cart")


@pytest.mark.parametrize("plant", PLANTS)
def test_each_id_is_registered_at_its_plants_class(plant):
    cls = edhdp.plant_class(plant)
    spec = gymnasium.spec(edhdp.ENV_IDS[plant])
    assert spec.entry_point == f"edhdp.envs:{cls.__name__}"
    env = gymnasium.make(edhdp.ENV_IDS[plant])
    assert type(env.unwrapped) is cls and env.unwrapped.plant.name == plant


def test_a_plants_class_is_plantenv_on_that_plant_bit_for_bit():
    def rollout(env):
        out = [env.reset(seed=2)[0]]
        for k in range(100):
            obs, reward, terminated, _, info = env.step([math.cos(k)])
            out.append(np.append(obs, [reward, terminated, info["cost"]]))
        return np.concatenate(out)

    cls = edhdp.plant_class("cartpole-rk4")
    assert np.array_equal(
        rollout(cls(failure_cost=3.0, cart_friction=0.0)),
        rollout(edhdp.PlantEnv("cartpole-rk4", failure_cost=3.0, cart_friction=0.0)),
    )
    with pytest.raises(TypeError, match="plant: CartPoleRk4Env is the plant 'cartpole-rk4'"):
        cls(plant="cartpole")


def test_docs_plants_md_lists_every_id():
    text = (ROOT / "docs" / "plants.md").read_text(encoding="utf-8")
    gym = text.split("## As Gymnasium environments", 1)[1]
    table = gym.split("| plant | Gymnasium id |", 1)[1].split("\n\n", 1)[0]
    listed = dict(re.findall(r"^\| `([^`]+)` \| `([^`]+)` \|$", table, flags=re.M))
    assert listed == edhdp.ENV_IDS


def test_the_readme_names_the_id_of_every_primary_plant():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    sentence = text.split("Every plant is registered with Gymnasium (", 1)[1].split(")", 1)[0]
    for plant in PLANTS:
        if edhdp.NativePlant(plant).twin_of is None:
            assert f"`{edhdp.ENV_IDS[plant]}`" in sentence, plant

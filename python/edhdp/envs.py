"""The suite's plants as Gymnasium environments.

:class:`PlantEnv` serves every plant of the Rust registry; each plant also has its own
subclass, generated at import from the registry (``PendulumRapierEnv`` for ``pendulum``, see
:func:`plant_class`), whose docstring is the plant's documentation in Gymnasium's sections
(Description, Action Space, Observation Space, Rewards, Starting State, Episode End,
Arguments, Version History; ``help(edhdp.make("pendulum").unwrapped)``) written from the
plant's own data (:mod:`edhdp.plant_docs`). ``edhdp`` registers one environment id per plant
at import (``edhdp/CartPole-rapier-v0``, ...; see :func:`env_id`), its entry point the plant's
class.

Spaces, float64 (the plants are double precision):

* observation: the plant's state, in the order of ``state_names``. A component with a failure
  bound ``b`` (the cart-pole's ``x`` 2.4 m and ``theta`` 12 degrees, the pendulum's ``theta``
  90 degrees) lies in ``[-2b, 2b]``, as in Gymnasium's ``CartPole-v1``, so that the state that
  fails is still in the space; every other component is unbounded.
* action: the command ``u``, in ``[-L, L]`` with ``L`` the actuator's limit (``force_limit``
  10 N for the cart-pole, ``torque_limit`` 3 N m for the pendulum). The actuator applies
  ``L tanh(u / L)``, so the applied control never exceeds ``L``; a command outside the box is
  not clipped (the plant takes any finite command). A plant with no actuator limit (the linear
  plant, which applies the command as it is) has the stated range ``[-R, R]``,
  ``R = UNLIMITED_RANGE`` (1e6, the runs' default divergence limit), in its space only, so
  that an agent that samples its space (Stable-Baselines3's SAC) can: the plant itself still
  takes any finite command, and the suite's runs stay far inside the range (docs/plants.md).
* :class:`NormalisedAction` (``edhdp.make(name, normalised=True)``): the same environment with
  a float32 action space ``[-1, 1]`` scaled to ``[-L, L]`` (``[-R, R]``), the form
  Stable-Baselines3 recommends.

Episodes:

* ``reset(seed=s)`` starts where the suite's run seeded ``s`` starts its second trial: each
  component uniform in ``[-h, h]`` with ``h`` the plant's ``initial_spread``, drawn from the
  run's trial-start stream; later ``reset()`` calls draw the next starts of that stream. A plant
  with no spread (the linear plant, which never fails) starts at its ``default_x0``.
  ``reset(options={"state": [...]})`` starts at exactly that state; a state of the wrong length,
  not finite or outside the observation space raises ``ValueError``.
* ``step(u)`` returns ``reward = -(x'Qx + u'Ru)``, the negative of the plant's default cost of
  the state ``x`` the step starts from and the command ``u`` (the cost the suite's runs sum),
  less ``failure_cost`` (default 0) on a step that fails; ``terminated`` is the plant's failure
  after the step; ``truncated`` comes from the time limit (``max_episode_steps``, by default
  the steps a trial lasts to succeed under the plant's protocol: 5000 for the physics plants,
  1000 for the linear plant); ``info`` is ``{"cost": x'Qx + u'Ru}``. A step whose cost is not
  finite (an action or a state too large for it) raises ``RuntimeError``, as the suite's runner
  calls it a divergence: reset the environment.
* Arguments of the wrong type raise :class:`~edhdp.errors.OptionTypeError` (a ``TypeError``),
  values out of range :class:`~edhdp.errors.OptionError` (a ``ValueError``), each with
  ``argument`` naming the argument and a message saying what it accepts (``action: expected
  a sequence of real numbers``); a seed may be a NumPy integer, a number a NumPy number, never
  a ``bool``.

Rendering (``render_mode``, ``metadata["render_modes"]``):

* ``None`` (the default): nothing is drawn, ``render()`` warns and returns ``None``.
* ``"rgb_array"``: ``render()`` returns the current state as a new ``(400, 600, 3)``
  ``uint8`` frame, drawn in NumPy from the plant's parameters (:mod:`edhdp.render`: the
  cart and its pole(s), the pendulum, the linear plant's state plane with the episode's
  trace); the same episode gives the same frames. ``gymnasium.make(...,
  render_mode="rgb_array_list")`` collects them (Gymnasium's ``RenderCollection``).
* ``"human"``: each ``reset`` and ``step`` shows the frame in a pygame window at
  ``metadata["render_fps"]`` frames per second, ``round(1 / dt)`` (50 for the cart-pole and
  the pendulum, 100 for the double-pole cart, 50 for the linear plant, which has no ``dt``),
  and ``render()`` returns ``None``; it needs pygame (``pip install edhdp[render]``), without
  which the constructor raises ``gymnasium.error.DependencyNotInstalled``. ``close()`` closes
  the window.
* Any other mode raises ``ValueError`` naming ``render_mode`` and the modes above.
"""

from __future__ import annotations

from typing import Any, TypeVar, cast

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _checks, plant_docs, render
from ._edhdp import NativePlant, plant_names
from .errors import OptionError, OptionTypeError

__all__ = [
    "UNLIMITED_RANGE",
    "NormalisedAction",
    "PlantEnv",
    "action_range",
    "env_id",
    "plant_class",
    "twins",
]

#: The command range of a plant without an actuator limit, in its Gymnasium space only: the
#: linear plant's ``[-1e6, 1e6]``, the runs' default divergence limit. The plant applies any
#: finite command; the suite's runs stay far inside it (at most 5.9e3 in the committed
#: baseline's linear runs that converge, 2.2e5 in those that diverge: docs/plants.md).
UNLIMITED_RANGE = 1e6

#: The render modes of every plant.
RENDER_MODES = ("rgb_array", "human")

# Readable words of family names; other words are capitalised as they are.
_WORDS = {"cartpole": "CartPole"}
# The registry's twins of each plant that has some, filled on first use.
_TWINS: dict[str, list[str]] = {}


def twins(plant: str) -> list[str]:
    """The registered plants that are analytic twins of ``plant`` (``NativePlant.twin_of``),
    in registry order; empty for a plant that has none (a twin, the linear plant)."""
    if not _TWINS:
        for name in plant_names():
            _TWINS.setdefault(name, [])
            root = NativePlant(name).twin_of
            if root is not None:
                _TWINS.setdefault(root, []).append(name)
    if plant not in _TWINS:
        NativePlant(plant)  # The registry's ValueError for an unknown name.
    return list(_TWINS[plant])


def env_id(plant: str) -> str:
    """The Gymnasium id of a plant: ``cartpole`` -> ``edhdp/CartPole-rapier-v0``,
    ``cartpole-analytic`` -> ``edhdp/CartPole-analytic-v0``, ``linear`` -> ``edhdp/Linear-v0``,
    ``double-cartpole`` -> ``edhdp/DoubleCartPole-rapier-v0``.

    From the registry's twin relation (``NativePlant.twin_of``): a plant that has analytic
    twins is the one rapier2d simulates and has the suffix ``rapier``; a twin is named after
    its rapier plant, which gives the id's name, and the rest of its name is its suffix
    (``analytic``, ``rk4``); a plant that is neither has none.
    """
    root = NativePlant(plant).twin_of
    if root is not None:
        family = root
        variant = plant[len(root) + 1 :] if plant.startswith(root + "-") else plant
    else:
        family = plant
        variant = "rapier" if twins(plant) else ""
    name = "".join(_WORDS.get(w, w.capitalize()) for w in family.split("-"))
    return f"edhdp/{name}-{variant}-v0" if variant else f"edhdp/{name}-v0"


def action_range(plant: Any) -> np.ndarray:
    """The half-widths of a plant's action box (a ``NativePlant``): its actuator's limits
    (``control_bounds``), :data:`UNLIMITED_RANGE` for a component that has none."""
    limit = np.array(plant.control_bounds, dtype=np.float64)
    return np.where(np.isfinite(limit), limit, UNLIMITED_RANGE)


def _real(name: str, value: Any) -> float:
    """``value`` as a float, or an error that names ``name`` (:func:`edhdp._checks.number`:
    text that is not a number is an ``OptionError``, a ``ValueError``, as ``float("x")`` is)."""
    return _checks.number(name, value)


def _vector(name: str, value: Any) -> np.ndarray:
    """``value`` as a flat float64 array of real numbers, or an error that names ``name``."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise OptionTypeError(
            f"{name}: expected a sequence of real numbers, got {_checks.shown(value)}", name
        )
    try:
        items = np.asarray(value, dtype=object).reshape(-1)
    except ValueError:  # a ragged sequence
        raise OptionError(
            f"{name}: expected a flat sequence of real numbers, got {_checks.shown(value)}",
            name,
        ) from None
    return np.array([_real(name, v) for v in items], dtype=np.float64)


def _seed(value: Any) -> int:
    """A seed: an integer in ``[0, 2**64)`` (a NumPy integer too, never a ``bool``)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise OptionTypeError(
            f"seed: expected an integer in [0, 2**64), got {_checks.shown(value)}", "seed"
        )
    if not 0 <= value < 2**64:
        raise OptionError(f"seed: {value} is not in [0, 2**64)", "seed")
    return int(value)


def _options(options: Any, known: tuple[str, ...]) -> dict[str, Any]:
    """``reset``'s ``options``: ``None`` or a dict of the keys ``known`` (a copy)."""
    if options is not None and not isinstance(options, dict):
        raise OptionTypeError(
            f"options: expected a dict such as {{'state': [...]}}, got {_checks.shown(options)}",
            "options",
        )
    return dict(options or {})


def _start_state(state: Any, space: spaces.Box, names: tuple[str, ...]) -> list[float]:
    """``reset(options={"state": state})``'s state as a list of floats, or an error that names
    ``state``: a flat sequence of real numbers inside the observation space ``space`` (its
    length and finiteness are the plant's to check, a ``ValueError`` from ``reset``)."""
    if isinstance(state, (str, bytes, dict)):
        raise OptionTypeError(
            f"state: expected a sequence of real numbers, got {_checks.shown(state)}", "state"
        )
    try:
        x = np.asarray(state, dtype=object)
    except ValueError:  # a ragged sequence
        raise OptionError(
            f"state: a flat sequence of numbers, got {_checks.shown(state)}", "state"
        ) from None
    if x.ndim != 1:
        raise OptionError(f"state: a flat sequence of numbers, got shape {x.shape}", "state")
    x = _vector("state", x)
    low, high = space.low, space.high
    if x.shape == low.shape and np.all(np.isfinite(x)):
        outside = [
            f"{names[i]} = {x[i]} (bound {high[i]})"
            for i in range(len(x))
            if not low[i] <= x[i] <= high[i]
        ]
        if outside:
            raise OptionError(
                "state: outside the observation space: " + ", ".join(outside), "state"
            )
    return [float(v) for v in x]


def _render_mode(mode: Any, modes: tuple[str, ...]) -> str | None:
    """``render_mode``: ``None`` or one of ``modes``."""
    if mode is not None and not isinstance(mode, str):
        raise OptionTypeError(
            f"render_mode: expected None or one of {list(modes)}, got {_checks.shown(mode)}",
            "render_mode",
        )
    if mode is not None and mode not in modes:
        raise OptionError(
            f"render_mode: unknown mode {mode!r} (known: None, "
            + ", ".join(repr(m) for m in modes)
            + ")",
            "render_mode",
        )
    return mode


def _failure_cost(value: Any) -> float:
    """``failure_cost``: a finite number ``>= 0``."""
    cost = _real("failure_cost", value)
    if not np.isfinite(cost) or cost < 0:
        raise OptionError(f"failure_cost: {cost} must be a finite number >= 0", "failure_cost")
    return cost


class PlantEnv(gymnasium.Env):
    """A plant of the suite as a Gymnasium environment (see the module's documentation).

    ``PlantEnv(plant, failure_cost=0.0, render_mode=None, **params)``: ``plant`` is a
    registered plant name (``edhdp.plant_names()``), ``params`` its physical parameters by name
    (``edhdp plants`` lists them; e.g. ``cart_friction=0.0``), which keep their defaults
    otherwise; ``render_mode`` is ``None``, ``"rgb_array"`` or ``"human"``. Each plant's own
    subclass (:func:`plant_class`) documents the plant.
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES)}
    #: The state's box (see the module's documentation).
    observation_space: spaces.Box

    def __init__(
        self,
        plant: str = "cartpole",
        failure_cost: float = 0.0,
        render_mode: str | None = None,
        **params: float,
    ):
        render_mode = _render_mode(render_mode, RENDER_MODES)
        failure_cost = _failure_cost(failure_cost)
        overrides = []
        for key, value in params.items():
            overrides.append((key, _real(key, value)))
        self.plant = NativePlant(plant, overrides)
        self.failure_cost = failure_cost
        self.state_names = tuple(self.plant.state_names)
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": render.fps(self.plant)}
        self._renderer: render.Renderer | None = None
        self._window: render.Window | None = None
        if render_mode is not None:
            if render_mode == "human":
                self._window = render.Window(self.metadata["render_fps"])
            self._renderer = render.Renderer(self.plant)
        self._n = self.plant.control_dim
        high = 2.0 * np.array(self.plant.failure_bounds, dtype=np.float64)
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        limit = action_range(self.plant)
        self.action_space = spaces.Box(-limit, limit, dtype=np.float64)
        self._seeded = False

    @property
    def parameters(self) -> dict[str, float]:
        """The plant's physical parameters, by name (SI units, as ``edhdp plants`` lists them)."""
        return {name: value for name, value, _unit in self.plant.parameters}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            seed = _seed(seed)
        options = _options(options, ("state",))
        super().reset(seed=seed)
        if seed is not None:
            self.plant.seed(int(seed))
            self._seeded = True
        elif not self._seeded:
            # An unseeded first reset: a stream drawn from Gymnasium's own generator.
            self.plant.seed(int(self.np_random.integers(2**63)))
            self._seeded = True
        state = options.pop("state", None)
        if options:
            raise OptionError(
                f"options: unknown key(s) {sorted(options)} (known: 'state')", "options"
            )
        if state is None:
            self.plant.reset(self.plant.sample_start())
        else:
            x = _start_state(state, self.observation_space, self.state_names)
            try:
                self.plant.reset(x)
            except ValueError as e:  # the plant's check: a length, a value not finite
                raise OptionError(str(e), "state") from None
        obs = np.array(self.plant.state(), dtype=np.float64)
        if self._renderer is not None:
            self._renderer.reset(obs)
            if self._window is not None:
                self.render()
        return obs, {}

    def step(
        self, action: Any
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        u = _vector("action", action).tolist()
        try:
            x, cost, failed = self.plant.step(u)
        except ValueError as e:  # the plant's check: a length, a value not finite
            raise OptionError(f"action: {e}", "action") from None
        if not np.isfinite(cost):
            # As the suite's runner calls a non-finite cost a divergence: the episode cannot go on.
            raise RuntimeError(
                f"the cost of this step is not finite (x'Qx + u'Ru = {cost}, with u = {u}): "
                "the state or the action is too large; reset the environment"
            )
        reward = -cost - (self.failure_cost if failed else 0.0)
        obs = np.array(x, dtype=np.float64)
        if self._renderer is not None:
            self._renderer.step(obs)
            if self._window is not None:
                self.render()
        return obs, reward, failed, False, {"cost": cost}

    def render(self) -> np.ndarray | None:
        """The current state as an ``(H, W, 3)`` ``uint8`` frame under ``render_mode=
        "rgb_array"``; under ``"human"`` shows it in the window and returns ``None``; without a
        render mode warns and returns ``None``."""
        if self._renderer is None:
            gymnasium.logger.warn(
                "render(): the environment has no render_mode; make it with "
                'render_mode="rgb_array" or "human"'
            )
            return None
        frame = self._renderer.frame()
        if self._window is not None:
            self._window.show(frame)
            return None
        return frame

    def close(self) -> None:
        """Closes the ``"human"`` window, if one is open."""
        if self._window is not None:
            self._window.close()
        super().close()

    def applied(self, action: Any) -> np.ndarray:
        """The control the actuator applies for the command ``action`` (after saturation)."""
        u = _vector("action", action).tolist()
        return np.array(self.plant.applied(u), dtype=np.float64)


class NormalisedAction(
    gymnasium.ActionWrapper[Any, Any, Any],
    gymnasium.utils.RecordConstructorArgs,
):
    """A plant's environment with a float32 action space ``[-1, 1]^n``, the form
    Stable-Baselines3 recommends: the action ``a`` is the command ``u = a L`` (float64), ``L``
    the half-widths of the wrapped environment's action box (the actuator's limits,
    :func:`action_range`). The plant then applies ``L tanh(u / L)`` as always, so ``a = ±1``
    applies ``±tanh(1) L ≈ ±0.76 L``; an action outside ``[-1, 1]`` is scaled, not clipped.
    ``edhdp.make(name, normalised=True)`` gives it; ``NormalisedAction(env)`` wraps any
    environment of a plant (its action space a symmetric, finite ``Box``)."""

    def __init__(self, env: gymnasium.Env[Any, Any]):
        # Its arguments recorded, so that the environment's spec can make it again.
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.ActionWrapper.__init__(self, env)
        box = env.action_space
        if (
            not isinstance(box, spaces.Box)
            or not np.all(np.isfinite(box.high))
            or not np.array_equal(box.low, -box.high)
        ):
            raise OptionTypeError(
                f"env: expected an environment with a symmetric, finite Box action space, "
                f"got {box!r}",
                "env",
            )
        self.scale = np.array(box.high, dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, box.shape, dtype=np.float32)

    def action(self, action: Any) -> np.ndarray:
        """The command ``u = a L`` of the action ``a``."""
        a = _vector("action", action)
        if a.shape != self.scale.shape:
            raise OptionError(
                f"action: expected {self.scale.size} number(s), got {a.size}", "action"
            )
        return a * self.scale


def _class_name(plant: str) -> str:
    """``PendulumRapierEnv`` for ``pendulum`` (``edhdp/Pendulum-rapier-v0``)."""
    words = env_id(plant).split("/", 1)[1].rsplit("-v", 1)[0].split("-")
    return "".join(w[:1].upper() + w[1:] for w in words) + "Env"


_CLASSES: dict[str, type[PlantEnv]] = {}


def plant_class(plant: str) -> type[PlantEnv]:
    """The environment class of one registered plant: a subclass of :class:`PlantEnv` that
    builds that plant, ``Class(failure_cost=0.0, render_mode=None, **params)``, with the plant's
    documentation in Gymnasium's sections as its docstring and ``render_fps`` in its
    ``metadata``. The classes are this module's attributes (``edhdp.envs.PendulumRapierEnv``)
    and the entry points of the registered ids."""
    if plant in _CLASSES:
        return _CLASSES[plant]
    native = NativePlant(plant)
    name = _class_name(plant)
    named = twins(plant) + ([native.twin_of] if native.twin_of is not None else [])
    related = {other: env_id(other) for other in named}

    def __init__(
        self: PlantEnv,
        failure_cost: float = 0.0,
        render_mode: str | None = None,
        **params: float,
    ) -> None:
        """The plant with ``params`` for its physical parameters (see the class)."""
        _refuse_plant(params, name, plant, "PlantEnv(plant)")
        PlantEnv.__init__(self, plant, failure_cost, render_mode, **params)

    cls = _generated(
        globals(),
        PlantEnv,
        name,
        plant,
        __init__,
        doc=plant_docs.docstring(native, env_id(plant), twins(plant), related),
        metadata={"render_modes": list(RENDER_MODES), "render_fps": render.fps(native)},
    )
    _CLASSES[plant] = cls
    return cls


_T = TypeVar("_T")


def _refuse_plant(params: dict[str, float], name: str, plant: str, general: str) -> None:
    """Refuses a ``plant`` among the physical parameters ``params`` of the class ``name``, made
    for the plant ``plant``: ``general`` (``"PlantEnv(plant)"``) builds any other."""
    if "plant" in params:
        raise OptionTypeError(
            f"plant: {name} is the plant {plant!r}; {general} builds any other", "plant"
        )


def _generated(
    module: dict[str, Any],
    base: type[_T],
    name: str,
    plant: str,
    init: Any,
    doc: str,
    **attributes: Any,
) -> type[_T]:
    """A subclass ``name`` of ``base`` for one plant, with ``init`` as its ``__init__``,
    ``doc`` as its docstring and ``attributes``, made an attribute of ``module`` (a module's
    ``globals()``) and listed in its ``__all__``: the per-plant classes of this module and of
    :mod:`edhdp.vector`."""
    init.__qualname__ = f"{name}.__init__"
    namespace = {
        "__init__": init,
        "__doc__": doc,
        "__module__": module["__name__"],
        "plant_name": plant,
        **attributes,
    }
    cls = cast(type[_T], type(name, (base,), namespace))
    module[name] = cls
    module["__all__"].append(name)
    return cls


for _plant in plant_names():
    plant_class(_plant)
del _plant

"""The suite's plants as Gymnasium environments.

One class, :class:`PlantEnv`, serves every plant of the Rust registry; ``edhdp`` registers one
environment id per plant at import (``edhdp/CartPole-rapier-v0``, ...), see :func:`env_id`.

Spaces, float64 (the plants are double precision):

* observation: the plant's state, in the order of ``state_names``. A component with a failure
  bound ``b`` (the cart-pole's ``x`` 2.4 m and ``theta`` 12 degrees, the pendulum's ``theta``
  90 degrees) lies in ``[-2b, 2b]``, as in Gymnasium's ``CartPole-v1``, so that the state that
  fails is still in the space; every other component is unbounded.
* action: the command ``u``, in ``[-L, L]`` with ``L`` the actuator's limit (``force_limit``
  10 N for the cart-pole, ``torque_limit`` 3 N m for the pendulum), unbounded for the linear
  plant. The actuator applies ``L tanh(u / L)``, so the applied control never exceeds ``L``;
  a command outside the box is not clipped (the plant takes any finite command).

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
* Arguments of the wrong type raise ``TypeError``, values out of range ``ValueError``, each
  naming the argument and what it accepts (``action: expected a sequence of real numbers``).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ._edhdp import NativePlant

__all__ = ["PlantEnv", "env_id"]

# Readable words of family names; other words are capitalised as they are.
_WORDS = {"cartpole": "CartPole"}
# The suffixes of the analytic twins of a rapier plant.
_TWINS = ("analytic", "rk4")


def env_id(plant: str) -> str:
    """The Gymnasium id of a plant: ``cartpole`` -> ``edhdp/CartPole-rapier-v0``,
    ``cartpole-analytic`` -> ``edhdp/CartPole-analytic-v0``, ``linear`` -> ``edhdp/Linear-v0``,
    ``double-cartpole`` -> ``edhdp/DoubleCartPole-rapier-v0``.

    A plant simulated by rapier2d has the suffix ``rapier``, a twin its own (``analytic``,
    ``rk4``).
    """
    family, variant = plant, ""
    head, _, tail = plant.rpartition("-")
    if head and tail in _TWINS:
        family, variant = head, tail
    name = "".join(_WORDS.get(w, w.capitalize()) for w in family.split("-"))
    if not variant and "rapier" in NativePlant(plant).description:
        variant = "rapier"
    return f"edhdp/{name}-{variant}-v0" if variant else f"edhdp/{name}-v0"


def _real(name: str, value: Any) -> float:
    """``value`` as a float, or a ``TypeError``/``ValueError`` that names ``name`` (text that is
    not a number is a ``ValueError``, as ``float("x")`` is)."""
    if isinstance(value, str):
        raise ValueError(f"{name}: {value!r} is not a number")
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"{name}: expected a real number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{name}: {value!r} is too large for a float") from None


def _vector(name: str, value: Any) -> np.ndarray:
    """``value`` as a flat float64 array of real numbers, or an error that names ``name``."""
    if isinstance(value, (str, bytes, dict)) or value is None:
        raise TypeError(f"{name}: expected a sequence of real numbers, got {value!r}")
    items = np.asarray(value, dtype=object).reshape(-1)
    return np.array([_real(name, v) for v in items], dtype=np.float64)


class PlantEnv(gymnasium.Env):
    """A plant of the suite as a Gymnasium environment (see the module's documentation).

    ``PlantEnv(plant, failure_cost=0.0, **params)``: ``plant`` is a registered plant name
    (``edhdp.plant_names()``), ``params`` its physical parameters by name (``edhdp plants``
    lists them; e.g. ``cart_friction=0.0``), which keep their defaults otherwise.
    """

    metadata = {"render_modes": []}
    #: The state's box (see the module's documentation).
    observation_space: spaces.Box

    def __init__(
        self,
        plant: str = "cartpole",
        failure_cost: float = 0.0,
        render_mode: str | None = None,
        **params: float,
    ):
        if render_mode is not None:
            raise ValueError(f"render_mode: the plants do not render (got {render_mode!r})")
        failure_cost = _real("failure_cost", failure_cost)
        if not np.isfinite(failure_cost) or failure_cost < 0:
            raise ValueError(f"failure_cost: {failure_cost} must be a finite number >= 0")
        overrides = []
        for key, value in params.items():
            overrides.append((key, _real(key, value)))
        self.plant = NativePlant(plant, overrides)
        self.failure_cost = failure_cost
        self.state_names = tuple(self.plant.state_names)
        self.render_mode = None
        self._n = self.plant.control_dim
        high = 2.0 * np.array(self.plant.failure_bounds, dtype=np.float64)
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        limit = np.array(self.plant.control_bounds, dtype=np.float64)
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
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
                raise TypeError(f"seed: expected an integer in [0, 2**64), got {seed!r}")
            if not 0 <= seed < 2**64:
                raise ValueError(f"seed: {seed} is not in [0, 2**64)")
            seed = int(seed)
        super().reset(seed=seed)
        if seed is not None:
            self.plant.seed(int(seed))
            self._seeded = True
        elif not self._seeded:
            # An unseeded first reset: a stream drawn from Gymnasium's own generator.
            self.plant.seed(int(self.np_random.integers(2**63)))
            self._seeded = True
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options: expected a dict such as {{'state': [...]}}, got {options!r}")
        options = dict(options or {})
        state = options.pop("state", None)
        if options:
            raise ValueError(f"options: unknown key(s) {sorted(options)} (known: 'state')")
        if state is None:
            self.plant.reset(self.plant.sample_start())
        else:
            if isinstance(state, (str, bytes, dict)):
                raise TypeError(f"state: expected a sequence of real numbers, got {state!r}")
            x = np.asarray(state, dtype=object)
            if x.ndim != 1:
                raise ValueError(f"state: a flat sequence of numbers, got shape {x.shape}")
            x = _vector("state", x)
            low, high = self.observation_space.low, self.observation_space.high
            if x.shape == low.shape and np.all(np.isfinite(x)):
                outside = [
                    f"{self.state_names[i]} = {x[i]} (bound {high[i]})"
                    for i in range(len(x))
                    if not low[i] <= x[i] <= high[i]
                ]
                if outside:
                    raise ValueError(
                        "state: outside the observation space: " + ", ".join(outside)
                    )
            # The length and finiteness are the plant's to check (ValueError).
            self.plant.reset(x.tolist())
        return np.array(self.plant.state(), dtype=np.float64), {}

    def step(
        self, action: Any
    ) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        u = _vector("action", action).tolist()
        x, cost, failed = self.plant.step(u)
        if not np.isfinite(cost):
            # As the suite's runner calls a non-finite cost a divergence: the episode cannot go on.
            raise RuntimeError(
                f"the cost of this step is not finite (x'Qx + u'Ru = {cost}, with u = {u}): "
                "the state or the action is too large; reset the environment"
            )
        reward = -cost - (self.failure_cost if failed else 0.0)
        return np.array(x, dtype=np.float64), reward, failed, False, {"cost": cost}

    def applied(self, action: Any) -> np.ndarray:
        """The control the actuator applies for the command ``action`` (after saturation)."""
        u = _vector("action", action).tolist()
        return np.array(self.plant.applied(u), dtype=np.float64)

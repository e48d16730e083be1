"""The suite's plants as native Gymnasium vector environments.

:class:`PlantVectorEnv` steps ``num_envs`` copies of one plant in a single call into Rust
(``NativeVectorPlant``, with the GIL released), and is what
``gymnasium.make_vec(id, num_envs=N)`` builds for every ``edhdp/...`` id (its
``vector_entry_point``). It gives, bit for bit, what
``gymnasium.make_vec(id, num_envs=N, vectorization_mode="sync")`` gives: N
:class:`~edhdp.envs.PlantEnv` each under ``gymnasium.make``'s time limit, with Gymnasium's
next-step autoreset.

* Spaces: ``single_observation_space`` and ``single_action_space`` are a ``PlantEnv``'s;
  ``observation_space`` is ``(N, m)`` and ``action_space`` ``(N, n)``, float64.
* ``reset(seed=s)`` seeds sub-environment ``i`` with ``s + i`` (a list or an array gives one
  seed per sub-environment, ``None`` entries left as they are), each drawing its starts from
  the suite's trial-start stream as a ``PlantEnv`` seeded so draws them.
  ``options={"state": x}`` starts every sub-environment at ``x``, ``options={"state": X}``
  with ``X`` of shape ``(N, m)`` sub-environment ``i`` at ``X[i]``;
  ``options={"reset_mask": mask}`` (a bool array of shape ``(N,)``) resets only the
  sub-environments it marks, as ``SyncVectorEnv`` does. A mask may leave out only
  sub-environments that have been reset before: on the first reset, a mask that leaves one out
  raises :class:`~edhdp.errors.OptionError` of ``reset_mask``, before anything moves.
  ``SyncVectorEnv`` cannot do it either (its reset raises numpy's ``ValueError``: the
  sub-environments left out have no observation), so refusing keeps the two alike; resetting
  them silently would give starts the caller did not ask for, and stepping them from the
  all-zero state (as before) a trajectory no ``PlantEnv`` has.
* ``step(actions)`` takes an array of shape ``(N, n)`` (or ``(N,)`` when ``n`` is 1) and
  returns observations ``(N, m)``, rewards ``(N,)`` (float64), terminated and truncated
  ``(N,)`` (bool) and ``infos`` in Gymnasium's vector layout: ``infos["cost"]`` the cost
  ``x'Qx + u'Ru`` of each sub-environment's step and ``infos["_cost"]`` the mask of those that
  stepped (both absent when none did). Reward and termination are a ``PlantEnv``'s; an episode
  is truncated after ``max_episode_steps`` steps. The step after a sub-environment terminates
  or truncates resets it instead (its action is ignored): reward 0, not terminated, not
  truncated, no cost. Every call returns new arrays.
* Rendering: ``render_mode="rgb_array"`` draws each sub-environment as its
  :class:`~edhdp.envs.PlantEnv` does (:mod:`edhdp.render`); ``render()`` returns their frames
  as a tuple, as ``SyncVectorEnv`` does. There is no ``"human"`` mode here (sync has it).
* ``num_envs`` is at most :data:`MAX_NUM_ENVS` (65,536): a larger one is refused before
  anything is allocated (an allocation that fails would abort the process).
* Errors: arguments of the wrong type raise :class:`~edhdp.errors.OptionTypeError` (a
  ``TypeError``), values out of range :class:`~edhdp.errors.OptionError` (a ``ValueError``),
  each with ``argument`` naming the argument (``num_envs``, ``seed``, ``options``, ``state``,
  ``reset_mask``, ``actions``, ...); a row of ``actions`` that is not finite raises ``ValueError``
  before any sub-environment moves; a step whose state or cost is not finite raises
  ``RuntimeError`` (the sub-environments before it have stepped): reset the environment.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _checks, render
from ._edhdp import MAX_NUM_ENVS, NativeVectorPlant, plant_names
from .envs import (
    PlantEnv,
    _failure_cost,
    _generated,
    _options,
    _real,
    _refuse_plant,
    _render_mode,
    _seed,
    _start_state,
    plant_class,
)
from .errors import OptionError, OptionTypeError

__all__ = ["MAX_NUM_ENVS", "PlantVectorEnv", "vector_class"]


class PlantVectorEnv(VectorEnv):
    """``num_envs`` copies of a plant of the suite as one Gymnasium vector environment (see
    the module's documentation).

    ``PlantVectorEnv(num_envs, plant="cartpole", failure_cost=0.0, max_episode_steps=None,
    **params)``: ``plant``, ``failure_cost`` and ``params`` (the physical parameters by name)
    as :class:`~edhdp.envs.PlantEnv` takes them; ``max_episode_steps`` as ``gymnasium.make``
    takes it: ``None`` for the plant's registered limit (``NativePlant(plant).default_steps``),
    a positive integer, or ``-1`` for no limit.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["rgb_array"],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        plant: str = "cartpole",
        failure_cost: float = 0.0,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        **params: float,
    ):
        if isinstance(render_mode, str) and render_mode == "human":
            raise OptionError(
                "render_mode: the native vector environment renders None or 'rgb_array', "
                "got 'human' (make_vec(..., vectorization_mode=\"sync\") shows "
                "each sub-environment with 'human')",
                "render_mode",
            )
        render_mode = _render_mode(render_mode, ("rgb_array",))
        # Bounded before anything is allocated: see MAX_NUM_ENVS.
        num_envs = _checks.integer("num_envs", num_envs, low=1, high=MAX_NUM_ENVS)
        _failure_cost(failure_cost)
        if max_episode_steps is None:
            limit: int | None = None
        else:
            limit = _checks.integer("max_episode_steps", max_episode_steps, low=-1)
            if limit == -1:
                limit = None
            elif limit < 1:
                raise OptionError(
                    f"max_episode_steps: {limit} must be >= 1 (or -1 for no limit)",
                    "max_episode_steps",
                )
        # One PlantEnv checks the arguments as a single environment does and gives the spaces.
        single = PlantEnv(plant, failure_cost, None, **params)
        if max_episode_steps is None:
            limit = single.plant.default_steps
        overrides = [(key, _real(key, value)) for key, value in params.items()]
        self.native = NativeVectorPlant(
            plant, num_envs, overrides, limit, single.failure_cost
        )
        self.num_envs = num_envs
        self.max_episode_steps = limit
        self.failure_cost = single.failure_cost
        self.state_names = single.state_names
        self.render_mode = render_mode
        self.metadata = {**type(self).metadata, "render_fps": render.fps(single.plant)}
        # One renderer per sub-environment under "rgb_array", fed each one's states.
        self._renderers = (
            [render.Renderer(single.plant) for _ in range(num_envs)]
            if render_mode == "rgb_array"
            else None
        )
        self._parameters = single.parameters
        self.single_observation_space = single.observation_space
        self._box = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._m = self.native.state_dim
        self._n = self.native.control_dim
        self._shapes = {(num_envs, self._n)} | ({(num_envs,)} if self._n == 1 else set())
        self._seeded = [False] * num_envs
        # Which sub-environments have been reset once: a reset_mask may leave out only those.
        self._reset = [False] * num_envs
        self._all_reset = False
        self._started = False

    @property
    def parameters(self) -> dict[str, float]:
        """The plant's physical parameters, by name (SI units, as ``edhdp plants`` lists them)."""
        return dict(self._parameters)

    def _seeds(self, seed: Any) -> list[int | None]:
        n = self.num_envs
        if seed is None:
            return [None] * n
        if isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != n:
                raise OptionError(
                    f"seed: a list of {n} seeds (one per sub-environment), got {len(seed)}",
                    "seed",
                )
            return [None if s is None else _seed(s) for s in list(seed)]
        if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
            raise OptionTypeError(
                f"seed: expected an integer, a list of {n} integers or None, "
                f"got {_checks.shown(seed)}",
                "seed",
            )
        if not 0 <= seed <= 2**64 - n:
            raise OptionError(
                f"seed: {seed} gives the sub-environments seeds {seed}..{seed + n - 1}, "
                "which must lie in [0, 2**64)",
                "seed",
            )
        return [int(seed) + i for i in range(n)]

    def _mask(self, mask: Any) -> np.ndarray:
        n = self.num_envs
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
            raise OptionTypeError(
                f"reset_mask: expected a numpy bool array of shape ({n},), "
                f"got {_checks.shown(mask)}",
                "reset_mask",
            )
        if mask.shape != (n,):
            raise OptionError(
                f"reset_mask: expected shape ({n},), got {mask.shape}", "reset_mask"
            )
        if not mask.any():
            raise OptionError("reset_mask: marks no sub-environment", "reset_mask")
        return np.flatnonzero(mask)

    def _start(self, state: Any) -> list[float]:
        x = _start_state(state, self._box, self.state_names)
        if len(x) != self._m:
            raise OptionError(
                f"state has {len(x)} components, the plant takes {self._m}", "state"
            )
        if not np.all(np.isfinite(x)):
            raise OptionError("state is not finite", "state")
        return x

    def _starts(self, state: Any) -> list[list[float] | None]:
        n = self.num_envs
        if state is None:
            return [None] * n
        if not isinstance(state, (str, bytes, dict)):
            try:
                rows = np.asarray(state, dtype=object)
            except ValueError:  # a ragged sequence
                raise OptionError(
                    f"state: a state ({self._m},) or one per sub-environment "
                    f"({n}, {self._m}), got {_checks.shown(state)}",
                    "state",
                ) from None
            if rows.ndim == 2:
                if rows.shape[0] != n:
                    raise OptionError(
                        f"state: one state per sub-environment ({n}, {self._m}), "
                        f"got shape {rows.shape}",
                        "state",
                    )
                return [self._start(row) for row in rows]
            if rows.ndim > 2:
                raise OptionError(
                    f"state: a state ({self._m},) or one per sub-environment "
                    f"({n}, {self._m}), got shape {rows.shape}",
                    "state",
                )
        return [self._start(state)] * n

    def reset(
        self, *, seed: Any = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = self._seeds(seed)
        options = _options(options, ("state", "reset_mask"))
        mask = options.pop("reset_mask", None)
        which = range(self.num_envs) if mask is None else self._mask(mask)
        never: list[int] = []
        if mask is not None and not self._all_reset:
            marked = {int(i) for i in which}
            never = [i for i, done in enumerate(self._reset) if not done and i not in marked]
        if never:
            # SyncVectorEnv cannot do it either (its reset raises numpy's ValueError: the
            # others have no observation yet); refused here before anything moves.
            raise OptionError(
                f"reset_mask: sub-environment(s) {never} have never been reset; the first "
                "reset of a sub-environment cannot be left out (reset without reset_mask)",
                "reset_mask",
            )
        starts = self._starts(options.pop("state", None))
        if options:
            raise OptionError(
                f"options: unknown key(s) {sorted(options)} (known: 'state', 'reset_mask')",
                "options",
            )
        if isinstance(seed, (int, np.integer)):
            super().reset(seed=int(seed))
        for i in which:
            s = seeds[i]
            if s is not None:
                self.native.seed(int(i), s)
            elif not self._seeded[i]:
                # An unseeded first reset: a stream drawn from the vector env's own generator.
                self.native.seed(int(i), int(self.np_random.integers(2**63)))
            self._seeded[i] = True
            self.native.reset(int(i), starts[i])
            self._reset[i] = True
        self._all_reset = all(self._reset)
        self._started = True
        obs = np.frombuffer(self.native.states(), dtype=np.float64)
        obs = obs.reshape(self.num_envs, self._m)
        if self._renderers is not None:
            for i in which:
                self._renderers[i].reset(obs[i])
        return obs, {}

    def step(
        self, actions: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise ResetNeeded("Cannot call env.step() before calling env.reset()")
        try:
            a = actions if isinstance(actions, np.ndarray) else np.asarray(actions)
        except (ValueError, TypeError):  # a ragged sequence, an object numpy cannot take
            raise OptionError(
                f"actions: expected real numbers of shape {self.action_space.shape}, "
                f"got {_checks.shown(actions)}",
                "actions",
            ) from None
        if a.dtype.kind not in "iuf":
            raise OptionTypeError(
                f"actions: expected real numbers of shape {self.action_space.shape}, "
                f"got {a.dtype} values",
                "actions",
            )
        if a.shape not in self._shapes:
            raise OptionError(
                f"actions: expected shape {self.action_space.shape}, got {a.shape}", "actions"
            )
        floats, flags, stepped = self.native.step(a.astype(np.float64, copy=False).tobytes())
        n, k = self.num_envs, self.num_envs * self._m
        f = np.frombuffer(floats, dtype=np.float64)
        b = np.frombuffer(flags, dtype=np.bool_)
        infos = {"cost": f[k + n :], "_cost": b[2 * n :]} if stepped else {}
        obs = f[:k].reshape(n, self._m)
        if self._renderers is not None:
            # A sub-environment that did not step was reset (next-step autoreset).
            for i, renderer in enumerate(self._renderers):
                if b[2 * n + i]:
                    renderer.step(obs[i])
                else:
                    renderer.reset(obs[i])
        return obs, f[k : k + n], b[:n], b[n : 2 * n], infos

    def render(self) -> tuple[np.ndarray, ...] | None:
        """Under ``render_mode="rgb_array"``, each sub-environment's frame of its current state
        (a tuple of ``(H, W, 3)`` ``uint8`` arrays, as ``SyncVectorEnv`` gives them); without
        a render mode warns and returns ``None``."""
        if self._renderers is None:
            gymnasium.logger.warn(
                'render(): the environment has no render_mode; make it with render_mode="rgb_array"'
            )
            return None
        return tuple(r.frame() for r in self._renderers)


_CLASSES: dict[str, type[PlantVectorEnv]] = {}


def vector_class(plant: str) -> type[PlantVectorEnv]:
    """The vector environment class of one registered plant: a subclass of
    :class:`PlantVectorEnv` that builds that plant,
    ``Class(num_envs=1, failure_cost=0.0, max_episode_steps=None, render_mode=None, **params)``,
    named after the plant's environment class (``PendulumRapierVectorEnv`` beside
    :class:`edhdp.envs.PendulumRapierEnv`, whose docstring documents the plant). The classes
    are this module's attributes and the ``vector_entry_point`` of the registered ids."""
    if plant in _CLASSES:
        return _CLASSES[plant]
    single = plant_class(plant)
    name = single.__name__[: -len("Env")] + "VectorEnv"

    def __init__(
        self: PlantVectorEnv,
        num_envs: int = 1,
        failure_cost: float = 0.0,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        **params: float,
    ) -> None:
        """``num_envs`` copies of the plant with ``params`` for its physical parameters."""
        _refuse_plant(params, name, plant, "PlantVectorEnv(plant=...)")
        PlantVectorEnv.__init__(
            self, num_envs, plant, failure_cost, max_episode_steps, render_mode, **params
        )

    cls = _generated(
        globals(),
        PlantVectorEnv,
        name,
        plant,
        __init__,
        doc=f"``num_envs`` copies of the plant ``{plant}`` "
        f"(:class:`edhdp.envs.{single.__name__}` documents it) as one vector environment; "
        "see :class:`PlantVectorEnv`.",
    )
    _CLASSES[plant] = cls
    return cls


for _plant in plant_names():
    vector_class(_plant)
del _plant

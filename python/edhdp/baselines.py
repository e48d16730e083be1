"""Stable-Baselines3's algorithms as learners of :func:`edhdp.evaluate`: the deep-RL agents a
Gymnasium user reaches for, run under the suite's own trials, seeds, failure rules, noise,
trigger and metrics.

It needs the extra ``baselines`` (``pip install "./python[baselines]"``: Stable-Baselines3,
which pulls torch); importing this module does not, building an adapter does.

>>> import edhdp, edhdp.baselines, torch
>>> torch.set_num_threads(1)
>>> results = edhdp.evaluate(edhdp.baselines.SAC(), plant="cartpole", trigger="periodic:1",
...                          protocol="physics", seeds=1, steps=300)

``SAC()``, ``TD3()`` and ``PPO()`` are Stable-Baselines3's algorithms at its defaults
(``"MlpPolicy"``); keyword arguments go to the algorithm's constructor as they are
(``SAC(learning_starts=50, policy_kwargs={"net_arch": [64, 64]})``), but ``env`` and
``seed``, which come from the run. Each run builds a fresh model, seeded with the run's seed
(mod 2**32, which NumPy's seeding needs), on ``edhdp.make(plant, normalised=True, **params)``
for the plant ``evaluate`` runs (its ``setup``): a float32 action ``a`` in ``[-1, 1]`` is the
command ``u = a L`` (:class:`~edhdp.envs.NormalisedAction`). The environment only gives the
model its spaces; the suite's runner steps the plant. Results name the learner ``sb3:SAC``,
``sb3:TD3``, ``sb3:PPO``.

Off-policy (:class:`SAC`, :class:`TD3`): every step's transition goes to the replay buffer
(``observe``), the reward the negative of the step's cost (with the failure cost on a step
that fails), ``done`` the failure; ``act`` at an event is the algorithm's own exploration
(uniform from its action space for the first ``learning_starts`` steps, then the policy's
sample, with its ``action_noise`` when it has one), held until the next event; and
``gradient_steps`` gradient steps (1 by default) happen at each event once more than
``learning_starts`` steps are in the buffer (``learn`` returns True then: one update in the
results is one event's gradient steps). The trigger's events take the place of SB3's
``train_freq``: under ``periodic:1`` this is SB3's default schedule, one gradient step per
environment step; under a state rule it is an event-triggered SAC, which updates only when
the rule fires. ``gradient_steps=-1`` takes as many as the steps since the last event.
Their ``value(x, u)`` is the algorithm's own critic at the normalised action ``u / L``: the
smaller of the twin Q estimates (SAC's and TD3's ``critic`` without its target), which is the
estimate their actor follows. With it the ``value`` rule runs on them: an event when
``Q(x(k), u(δ))`` has moved by more than ``ρ |Q(x(δ), u(δ))|`` (Q is the return of the
reward, the negative of the cost, so it is mostly negative; the rule reads magnitudes).

On-policy (:class:`PPO`): a rollout is made of decisions, one per event: the observation, the
sampled action (clipped to ``[-1, 1]`` for the plant, stored unclipped, as SB3 does), its value
and log-probability, and the reward summed over the steps its control is held (undiscounted
within the hold; under ``periodic:1`` one step, SB3's own rollout). When the rollout holds
``n_steps`` decisions (2048 by default) the next event computes the advantages (bootstrapped
from the value of the state it sees, unless the last step failed) and runs PPO's update:
``learn`` returns True there and only there, so a PPO run has one update every ``n_steps``
events and none in a run shorter than that.
Its ``value(x, u)`` is its critic's state value ``V(x)``, whatever ``u``: under the ``value``
rule a PPO decision lasts until ``V`` has moved.

Learning-rate and clip-range schedules stay at their start (progress 1): a run has no total
step count to schedule against. What Stable-Baselines3 does not make deterministic: a run is
reproducible on one machine with the same torch and SB3 versions, one torch thread
(``torch.set_num_threads(1)``, which these adapters do not set for you) and the CPU; torch's
kernels may differ across versions, CPU instruction sets and thread counts, and on a GPU
(``device="cuda"``) some of them are not deterministic at all.
"""

from __future__ import annotations

import importlib
from typing import Any, Optional

import numpy as np

__all__ = ["PPO", "SAC", "TD3"]


def _sb3(module: str = "stable_baselines3") -> Any:
    """``module`` of Stable-Baselines3 (or torch), or an ``ImportError`` saying how to install
    it (imported by name: the package is typed without the extra installed)."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(
            'edhdp.baselines needs Stable-Baselines3: pip install "./python[baselines]" '
            f"(the extra baselines; {e})"
        ) from e


class _Adapter:
    """A Stable-Baselines3 algorithm as a learner of :func:`edhdp.evaluate` (see the module)."""

    #: The algorithm's class name in ``stable_baselines3``.
    algorithm = ""

    def __init__(self, **kwargs: Any):
        for key in ("env", "seed"):
            if key in kwargs:
                raise TypeError(
                    f"{type(self).__name__}: {key} comes from the run (edhdp.evaluate), "
                    "not from the adapter"
                )
        self._class = getattr(_sb3(), self.algorithm)
        self.kwargs = dict(kwargs)
        self.policy = self.kwargs.pop("policy", "MlpPolicy")
        #: The learner's name in results.
        self.learner_name = f"sb3:{self.algorithm}"
        self._plant: Optional[str] = None
        self._params: dict[str, Any] = {}
        self.model: Any = None
        self._scale = np.ones(1)

    def __repr__(self) -> str:
        given = ", ".join(f"{k}={v!r}" for k, v in self.kwargs.items())
        return f"{type(self).__name__}({given})"

    def setup(self, plant: str, params: dict[str, float]) -> None:
        """The plant the runs are on, and its parameters (``edhdp.evaluate`` calls it)."""
        self._plant = plant
        self._params = dict(params)

    def reset(self, seed: int) -> None:
        """A fresh model for the run seeded ``seed``."""
        if self._plant is None:
            raise RuntimeError(
                f"{type(self).__name__}: no plant; edhdp.evaluate calls setup(plant, params) "
                "before the first run"
            )
        from . import make
        from .envs import NormalisedAction

        Logger = _sb3("stable_baselines3.common.logger").Logger

        env = NormalisedAction(make(self._plant, **self._params))
        self._scale = np.array(env.scale, dtype=np.float64)
        self.model = self._class(self.policy, env, seed=int(seed) % 2**32, **self.kwargs)
        # No output: train() records its statistics into a logger that writes nowhere.
        self.model.set_logger(Logger(folder=None, output_formats=[]))
        self._start()

    def _start(self) -> None:
        """The run's own state, after the model is built."""

    def _command(self, action: np.ndarray) -> list[float]:
        """The plant's command ``u = a L`` of a normalised action ``a``."""
        return [float(v) for v in np.asarray(action, dtype=np.float64) * self._scale]


class _OffPolicy(_Adapter):
    """SAC, TD3: the replay buffer fed at every step, gradient steps at events."""

    def _start(self) -> None:
        self._action = np.zeros((1, self._scale.size), dtype=np.float32)
        self._since_event = 0

    def act(self, x: list[float]) -> list[float]:
        """The algorithm's exploration at ``x``: its own ``_sample_action`` (uniform for the
        first ``learning_starts`` steps, then the policy's sample plus its action noise)."""
        model = self.model
        model._last_obs = np.asarray([x], dtype=np.float64)
        action, buffer_action = model._sample_action(model.learning_starts, model.action_noise, 1)
        self._action = buffer_action
        return self._command(action[0])

    def observe(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> None:
        """The step's transition into the replay buffer, under the action held."""
        model = self.model
        model.replay_buffer.add(
            np.asarray([x], dtype=np.float64),
            np.asarray([x_next], dtype=np.float64),
            self._action,
            np.asarray([-r]),
            np.asarray([failed]),
            [{}],
        )
        model.num_timesteps += 1
        self._since_event += 1
        if failed and model.action_noise is not None:
            model.action_noise.reset()

    def value(self, x: list[float], u: list[float]) -> float:
        """The critic's ``min(Q_1, Q_2)`` at ``x`` and the normalised action ``u / L``."""
        torch = _sb3("torch")

        model = self.model
        obs, _ = model.policy.obs_to_tensor(np.asarray([x], dtype=np.float64))
        action = np.asarray([u], dtype=np.float64) / self._scale
        action = torch.as_tensor(action, dtype=torch.float32, device=model.device)
        with torch.no_grad():
            q = torch.cat(model.critic(obs, action), dim=1)
        return float(q.min())

    def learn(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> bool:
        """``gradient_steps`` gradient steps once past ``learning_starts``; whether it took
        any."""
        model = self.model
        steps = model.gradient_steps if model.gradient_steps >= 0 else self._since_event
        self._since_event = 0
        if model.num_timesteps <= model.learning_starts or steps <= 0:
            return False
        model.train(gradient_steps=steps, batch_size=model.batch_size)
        return True


class SAC(_OffPolicy):
    """Stable-Baselines3's SAC (``stable_baselines3.SAC``, its defaults unless given)."""

    algorithm = "SAC"


class TD3(_OffPolicy):
    """Stable-Baselines3's TD3 (``stable_baselines3.TD3``, its defaults unless given: no action
    noise, as SB3 has it)."""

    algorithm = "TD3"


class PPO(_Adapter):
    """Stable-Baselines3's PPO (``stable_baselines3.PPO``, its defaults unless given): one
    rollout entry per event, an update when ``n_steps`` of them are in."""

    algorithm = "PPO"

    def _start(self) -> None:
        self.model.rollout_buffer.reset()
        self._pending: Optional[tuple[Any, ...]] = None
        self._reward = 0.0
        self._episode_start = True
        if self.model.use_sde:
            self.model.policy.reset_noise(1)

    def act(self, x: list[float]) -> list[float]:
        """The policy's sample at ``x``, clipped to ``[-1, 1]`` for the plant."""
        torch, obs_as_tensor = _sb3("torch"), _sb3("stable_baselines3.common.utils").obs_as_tensor

        model = self.model
        model.policy.set_training_mode(False)
        obs = np.asarray([x], dtype=np.float64)
        with torch.no_grad():
            actions, values, log_probs = model.policy(obs_as_tensor(obs, model.device))
        actions = actions.cpu().numpy()
        self._pending = (obs, actions, values, log_probs)
        self._reward = 0.0
        box = model.action_space
        return self._command(np.clip(actions[0], box.low, box.high))

    def value(self, x: list[float], u: list[float]) -> float:
        """The critic's state value ``V(x)`` (``u`` does not enter it)."""
        torch, obs_as_tensor = _sb3("torch"), _sb3("stable_baselines3.common.utils").obs_as_tensor

        model = self.model
        with torch.no_grad():
            v = model.policy.predict_values(
                obs_as_tensor(np.asarray([x], dtype=np.float64), model.device)
            )
        return float(v.item())

    def observe(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> None:
        """The step's reward, added to the held decision's."""
        self._reward -= r
        self.model.num_timesteps += 1

    def learn(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> bool:
        """The held decision into the rollout; PPO's update when the rollout is full."""
        torch, obs_as_tensor = _sb3("torch"), _sb3("stable_baselines3.common.utils").obs_as_tensor

        if self._pending is None:
            return False
        model = self.model
        obs, actions, values, log_probs = self._pending
        self._pending = None
        buffer = model.rollout_buffer
        reward, start = np.asarray([self._reward]), np.asarray([self._episode_start])
        buffer.add(obs, actions, reward, start, values, log_probs)
        self._episode_start = failed
        if not buffer.full:
            return False
        with torch.no_grad():
            last = model.policy.predict_values(
                obs_as_tensor(np.asarray([x_next], dtype=np.float64), model.device)
            )
        buffer.compute_returns_and_advantage(last_values=last, dones=np.asarray([failed]))
        model.train()
        buffer.reset()
        if model.use_sde:
            model.policy.reset_noise(1)
        return True

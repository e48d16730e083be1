"""The suite's runs from Python: :func:`bench`, :func:`sweep` and :func:`evaluate`, typed.

Each function takes the options of its command (``edhdp bench --help``, ``edhdp sweep
--help``, with ``_`` for ``-``) as keyword arguments, each with its type and default: a
default of ``None`` is the protocol's value (or the plant's), as on the command line. The run
settings the three share are typed once, as :class:`RunSettings` (their ``**settings``);
their signatures (``help``, ``inspect.signature``) list them one by one. They go
as they are to the native module, which builds the library's configuration from them (the
``Settings`` of ``edhdp::experiment::settings``), checks it, runs it with the GIL released
and returns the results file as JSON text, parsed here into a :class:`~edhdp.results.
ResultsFile`. The file is written only to ``out``, when given; without it nothing is
written, not even a temporary file.

Errors (:mod:`edhdp.errors`): a bad or unknown option raises :class:`~edhdp.errors.
OptionError` (a ``ValueError``), a value of the wrong type :class:`~edhdp.errors.
OptionTypeError` (an ``OptionError`` and a ``TypeError``), each with ``argument`` naming it;
an ``out`` that exists without ``force`` is an ``OptionError`` of ``out``; an output that
cannot be written raises ``OSError``. An unknown keyword is also a type checker's error:
``**settings`` takes only the keys of :class:`RunSettings`.
"""

from __future__ import annotations

import inspect
import json
import os  # noqa: F401  (os.PathLike in the Path alias)
import sys
from collections.abc import Mapping, Sequence
from typing import (
    Any,
    Callable,
    ForwardRef,
    Optional,
    Protocol,
    Tuple,
    TypedDict,
    TypeVar,
    Union,
)

if sys.version_info >= (3, 11):
    from typing import Unpack
else:
    from typing_extensions import Unpack

from ._edhdp import run_bench, run_evaluate, run_sweep
from .results import ResultsFile

__all__ = [
    "FullLearner",
    "Learner",
    "Numbers",
    "Path",
    "PlantParams",
    "RedrawRule",
    "RunSettings",
    "bench",
    "evaluate",
    "sweep",
]

#: A file's path.
Path = Union[str, "os.PathLike[str]"]
#: Numbers: a sequence (``[0.1, 0.0]``) or comma-separated text (``"0.1,0"``).
Numbers = Union[Sequence[float], str]
#: Plant parameters by name: ``{"saturate": 0.0}``, ``[("saturate", 0.0)]`` or
#: ``"saturate=0"``.
PlantParams = Union[Mapping[str, float], Sequence[Tuple[str, float]], str]
#: Si & Wang's re-draw: ``(failures, within)``, ``"F,W"``, or ``"off"``.
RedrawRule = Union[Tuple[int, int], str]


class Learner(Protocol):
    """What :func:`evaluate` runs: an object with ``act(x) -> u``.

    ``u`` is a sequence of the plant's control dimension, or a number. The rest is optional,
    used when the object has it (:class:`FullLearner` types all of it):

    * ``setup(plant: str, params: dict[str, float]) -> None``, once before the first run: the
      plant's name and the physical parameters set on it;
    * ``reset(seed: int) -> None`` before each run;
    * ``learn(x, u, r, x_next, failed) -> bool`` at each event and failure (lists of floats,
      the cost ``r`` a float, ``failed`` a bool; true when it updated);
    * ``observe(x, u, r, x_next, failed) -> None`` at every step, events or not, before
      ``learn`` (an object without it costs nothing more per step);
    * ``value(x, u) -> float``, the learner's value of a state under a control (its critic's,
      a Q-function's): the ``value`` rule needs it, and asks it twice a step, at ``x(k)`` and
      at the last event's ``x(δ)``, both under the control held (a rule of another kind never
      asks; a learner without it cannot run under ``value``);
    * ``learner_name: str``, the name results record: ``python:<name>`` or ``sb3:<name>``
      (default ``python:<module.Class>``).
    """

    def act(self, x: list[float]) -> Union[Sequence[float], float]: ...


class FullLearner(Learner, Protocol):
    """A :class:`Learner` with every optional part of the protocol (``edhdp.baselines``'
    adapters are ones)."""

    learner_name: str

    def setup(self, plant: str, params: dict[str, float]) -> None: ...

    def reset(self, seed: int) -> None: ...

    def learn(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> bool: ...

    def observe(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> None: ...

    def value(self, x: list[float], u: list[float]) -> float: ...


class RunSettings(TypedDict, total=False):
    """The run settings :func:`bench`, :func:`sweep` and :func:`evaluate` take alike, each
    the command's flag of that name (``edhdp bench --help``, with ``_`` for ``-``): the type
    of their ``**settings``, whose keywords ``help(edhdp.bench)`` and ``inspect.signature``
    list one by one with their defaults (``None``, the protocol's value or the plant's, but
    ``seeds=10``, ``seed=0``, ``noise=()`` and ``divergence_limit=1e6``). A dict of them can
    be typed and passed on: ``options: RunSettings = {"seeds": 2}; edhdp.bench(**options)``.
    """

    protocol: Optional[str]
    seeds: int
    seed: int
    steps: Optional[int]
    max_trials: Optional[int]
    step_budget: Optional[int]
    failure_cost: Optional[float]
    init: Optional[Path]
    noise: Sequence[str]
    x0: Optional[Numbers]
    q: Optional[Numbers]
    r: Optional[Numbers]
    l_c: Optional[float]
    l_a: Optional[float]
    rate_decrement: Optional[float]
    rate_every: Optional[int]
    rate_floor: Optional[float]
    alpha: Optional[float]
    critic_hidden: Optional[int]
    actor_hidden: Optional[int]
    critic_bias: Optional[bool]
    input_scale: Optional[Numbers]
    init_range: Optional[float]
    critic_cycles: Optional[int]
    actor_cycles: Optional[int]
    critic_tolerance: Optional[float]
    actor_tolerance: Optional[float]
    learn_input_weights: Optional[bool]
    critic_rescale: Optional[float]
    bipolar_output: Optional[bool]
    critic_first: Optional[bool]
    bang_bang: Optional[float]
    dead_band: Optional[float]
    plant_param: Optional[PlantParams]
    trial_spread: Optional[Numbers]
    redraw: Optional[RedrawRule]
    divergence_limit: float


# The default of each of RunSettings: None (the protocol's value, or the plant's) but for the
# fixed ones.
_SETTINGS_DEFAULTS: Mapping[str, Any] = {
    **dict.fromkeys(RunSettings.__annotations__),
    "seeds": 10,
    "seed": 0,
    "noise": (),
    "divergence_limit": 1e6,
}

_Run = TypeVar("_Run", bound=Callable[..., ResultsFile])


def _annotation(hint: object) -> object:
    """A :class:`RunSettings` key's type as a signature shows it: the text it was written as
    (``'Optional[str]'``, as the functions' own keywords show theirs)."""
    return hint.__forward_arg__ if isinstance(hint, ForwardRef) else hint


def _signed(run: _Run) -> _Run:
    """``run``, whose signature (``help``, ``inspect.signature``) lists the keywords of its
    ``**settings`` (:class:`RunSettings`) one by one, typed, with their defaults."""
    own = inspect.signature(run)
    keyword = inspect.Parameter.KEYWORD_ONLY
    parameters = [p for p in own.parameters.values() if p.kind is not p.VAR_KEYWORD]
    for name, hint in RunSettings.__annotations__.items():
        default = _SETTINGS_DEFAULTS[name]
        parameters.append(
            inspect.Parameter(name, keyword, default=default, annotation=_annotation(hint))
        )
    setattr(run, "__signature__", own.replace(parameters=parameters))
    return run


def _options(arguments: Mapping[str, Any]) -> dict[str, Any]:
    """The native side's options of a call's keyword arguments (its ``locals()``): every
    setting, at its default unless given, and unknown keywords too (``**settings`` holds
    them at run time: the native side names them)."""
    options = {**_SETTINGS_DEFAULTS, **arguments}
    options.update(options.pop("settings"))
    return options


def _run(native: Callable[[dict[str, Any]], str], arguments: Mapping[str, Any]) -> ResultsFile:
    """``native`` of the keyword arguments of a call (:func:`_options`); returns the results
    file it gives."""
    results: ResultsFile = json.loads(native(_options(arguments)))
    return results


@_signed
def bench(
    plant: str = "linear",
    *,
    beta: Optional[float] = None,
    trigger: Optional[str] = None,
    out: Optional[Path] = None,
    trace: Optional[Path] = None,
    threads: int = 0,
    force: bool = False,
    learner: Optional[str] = None,
    **settings: Unpack[RunSettings],
) -> ResultsFile:
    """``edhdp bench``: one configuration over ``seeds`` seeds; returns its results file.

    ``plant`` is a plant's name (``edhdp.plant_names()``); the trigger is ``trigger``
    (``"RULE:P"``: ``paper:β``, ``periodic:h``, ``relative:σ``, ...) or ``beta`` (the paper's
    rule, ``paper:β``), at most one; neither is ``paper:0``, time-driven. ``out`` writes the
    file (refusing an existing one unless ``force``), ``trace`` the per-step CSV of the first
    run. The runs use ``threads`` worker threads (0: one per core; the results do not depend
    on it) with the GIL released; an interrupt (Ctrl-C) is seen once they have finished. Every
    other option is the command's flag of that name, e.g. ``noise=["sensor:gauss:0,0.01"]``
    (one spec or several), ``x0=[0.1, 0.0]``, ``plant_param={"saturate": 0.0}``,
    ``redraw=(6, 5)`` or ``"off"``. Errors: see :mod:`edhdp.runs`.
    """
    return _run(run_bench, locals())


@_signed
def sweep(
    plant: Union[str, Sequence[str]] = "all",
    *,
    betas: Optional[Numbers] = None,
    triggers: Optional[Sequence[str]] = None,
    out: Optional[Path] = None,
    shard: Optional[str] = None,
    resume: bool = False,
    force: bool = False,
    threads: int = 0,
    learner: Optional[str] = None,
    **settings: Unpack[RunSettings],
) -> ResultsFile:
    """``edhdp sweep``: every (plant, trigger) cell over the same seeds; returns its results
    file.

    ``plant`` is a name, several (a list, or comma-separated) or ``"all"`` (every primary
    plant). The cells' rules are ``betas`` (the paper's rule at each β) or ``triggers``
    (``"paper:0,1e-4 periodic:2,4"``: space-separated ``RULE:P1,P2,...`` groups, as one string
    or a list), at most one; neither is each plant's own grid under its protocol. ``out``
    writes the file, with a checkpoint after finished cells; ``resume`` reuses the cells of an
    existing ``out`` run with the same configuration (it needs ``out``; ``force`` then discards
    the cells that differ instead of refusing); ``shard="I/N"`` runs every N-th (cell, seed)
    job. Otherwise as :func:`bench`.
    """
    return _run(run_sweep, locals())


@_signed
def evaluate(
    learner: Learner,
    plant: str = "linear",
    *,
    beta: Optional[float] = None,
    trigger: Optional[str] = None,
    out: Optional[Path] = None,
    force: bool = False,
    shard: Optional[str] = None,
    **settings: Unpack[RunSettings],
) -> ResultsFile:
    """Your own learner under the suite's protocol; returns a results file (a bench).

    ``learner`` is a :class:`Learner`: ``act(x) -> u``, and optionally ``setup(plant,
    params)``, called once before the first run, ``reset(seed)``, called before each run,
    ``learn(x, u, r, x_next, failed) -> bool``, true when it updated, ``observe(x, u, r,
    x_next, failed)``, and ``learner_name``. The suite runs the same trials as ``edhdp bench`` (the same seeded starts,
    failure rules, trial limits, success definition, noise and metrics) with the trigger rule
    ``trigger`` (a rule that needs only the state: ``periodic``, ``relative``, ``absolute``,
    ``etdhp``, or any at its time-driven parameter) or ``beta``; neither is ``paper:0``, every
    step. At an event it calls ``learn`` with the last step's transition (from ``x(k-1)``
    under ``u(k-1)``, its cost ``r = x'Qx + u'Ru``, to ``x(k)``) and then ``act(x(k))``; the
    control is held between events; at a failure it calls ``learn(..., failed=True)`` with
    the failure cost added. A learner with ``observe`` is shown every step's transition the
    same way (``failed=True`` at a failure), events or not, before ``learn``: what an
    off-policy learner's replay buffer needs (``edhdp.baselines``). The options are
    :func:`bench`'s but ``learner`` (a name),
    ``trace`` and ``threads``: the runs go one after the other in this thread. ``out`` (with
    ``force``) writes the file. ``shard="I/N"`` runs every N-th seed from the I-th, as
    :func:`sweep`'s shards (``seeds=5, shard="3/5"`` runs the seed ``seed + 2`` alone): run
    the shards in separate processes, then ``edhdp merge`` their files into the whole bench
    (it names a shard that is missing). The file's learner is the object's ``learner_name``
    (``python:<name>`` or ``sb3:<name>``) or else ``python:<module.Class>``; each run
    carries the LQR yardstick's cost, so ``edhdp compare`` and ``edhdp plot`` read it beside
    a Rust run. An exception the learner raises is raised again, as it was.

    Every option, ``out`` and ``force`` too, is checked before the first run (``out`` as
    :func:`bench` prepares it), and ``learner`` too: an object without ``act`` is an
    :class:`~edhdp.errors.OptionError` of ``learner``, one whose ``act``, ``reset``, ``learn``,
    ``observe`` or ``setup`` is not callable, or whose ``learner_name`` is not a str, an
    :class:`~edhdp.errors.OptionTypeError` of it (a ``learner_name`` of another form an
    ``OptionError``). So is what the learner returns, once it is called:
    ``act`` must return the plant's control dimension of real numbers (a sequence, a 1-D
    array, or one number), not ``None``, text, a ``bool`` or a nested sequence
    (``OptionTypeError``), of the right length and finite (``OptionError``); ``learn`` must
    return ``True``, ``False`` or ``None`` (not updated). Each message starts with the
    method's name (``act: expected 1 number (a sequence or a number), got None``) and shows
    the value shortened; the run stops there.
    """
    options = _options(locals())
    del options["learner"]
    results: ResultsFile = json.loads(run_evaluate(learner, options))
    return results

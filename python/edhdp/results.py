"""A typed view of a results file (docs/results-format.md), as :func:`edhdp.bench`,
:func:`edhdp.sweep` and :func:`edhdp.evaluate` return it.

Each object of the file is a :class:`typing.TypedDict`: at run time they are plain dicts (what
:func:`json.loads` gives), and a type checker knows every field, so that
``results["cells"][0]["aggregate"]["runs"]`` is an ``int`` and ``results["cells"][0]["runs"][0]
["metrics"]["success"]`` a ``bool``. A field the format calls optional or absent in some files
(``shard``, ``yardstick``, ``lqr_cost``, ``redraws``, a configuration's ``redraw``, ...) is
declared in the ``total=False`` part of its class: read it with ``.get``. Integers of the file
are ``int``, other numbers ``float``; a 95 % interval is ``[low, high]``.
"""

from __future__ import annotations

from typing import Dict, List, Literal, TypedDict

__all__ = [
    "Aggregate",
    "Cell",
    "Config",
    "Divergence",
    "GrhdpConfig",
    "InitialWeights",
    "Meta",
    "NoiseSource",
    "Parameter",
    "PlantRecord",
    "RateSchedule",
    "Redraw",
    "ResultsFile",
    "Run",
    "RunMetrics",
    "RunTiming",
    "Shard",
    "Summary",
    "Timing",
    "Yardstick",
]


class Meta(TypedDict):
    """Where and how the file was made; never compared as a metric."""

    generator: str
    version: str
    git_commit: str
    git_dirty: str
    rustc: str
    cpu: str
    cores: int
    threads: int
    created_utc: str
    command: str


class Shard(TypedDict):
    """Shard ``index`` of ``count`` of a sweep."""

    index: int
    count: int


class Parameter(TypedDict):
    """A physical parameter of the plant, in SI units."""

    name: str
    value: float
    unit: str


class PlantRecord(TypedDict):
    """A cell's plant: its name, the order of every state array, its parameters."""

    name: str
    state_names: List[str]
    control_dim: int
    parameters: List[Parameter]


class RateSchedule(TypedDict):
    """Learning rate at step k of a trial: ``max(floor, l - decrement * (k // every))``."""

    decrement: float
    every: int
    floor: float


class Redraw(TypedDict):
    """All weights drawn afresh after ``failures`` failed trials within ``within`` steps."""

    failures: int
    within: int


class _NoiseSourceRequired(TypedDict):
    site: Literal["process", "sensor", "actuator", "action"]
    law: Literal["gaussian", "uniform"]
    multiplicative: bool
    start: int


class NoiseSource(_NoiseSourceRequired, total=False):
    """A noise source: ``mean`` and ``std`` (gaussian) or ``low`` and ``high`` (uniform),
    on one ``component`` or all, for ``start <= k < end`` (no ``end``: to the run's end)."""

    component: int
    mean: float
    std: float
    low: float
    high: float
    end: int


class GrhdpConfig(TypedDict, total=False):
    """The goal network of learner ``grhdp``, in a configuration only when set."""

    goal_hidden: int
    l_g: float
    goal_cycles: int
    goal_tolerance: float


class _ConfigRequired(TypedDict):
    plant: str
    protocol: str
    learner: str
    trigger: str
    critic_hidden: int
    actor_hidden: int
    critic_bias: bool
    init_range: float
    l_c: float
    l_a: float
    rate_schedule: RateSchedule
    alpha: float
    critic_cycles: int
    actor_cycles: int
    critic_tolerance: float
    actor_tolerance: float
    time_driven_steps: int
    learn_input_weights: bool
    critic_rescale: float
    steps: int
    max_trials: int
    failure_cost: float
    seeds: int
    seed: int
    q: List[List[float]]
    r: List[List[float]]
    x0: List[float]
    noise: List[NoiseSource]
    divergence_limit: float


class Config(_ConfigRequired, total=False):
    """Everything needed to rerun a cell (``cells[i].config``); the fields of this part are
    absent at their defaults (``bipolar_output`` false, ``bang_bang`` 0, no ``redraw``...)."""

    input_scale: List[float]
    bipolar_output: bool
    critic_first: bool
    bang_bang: float
    dead_band: float
    plant_parameters: Dict[str, float]
    trial_spread: List[float]
    redraw: Redraw
    step_budget: int
    init_file: str
    grhdp: GrhdpConfig


class InitialWeights(TypedDict):
    """``tau_c`` (rows of ``m+n``), ``omega_c``, ``tau_a`` (rows of ``m``), ``omega_a`` (rows
    of ``n``); a row is a hidden unit."""

    critic_input: List[List[float]]
    critic_output: List[float]
    actor_input: List[List[float]]
    actor_output: List[List[float]]


class Divergence(TypedDict):
    """Where and why a run was stopped as diverged."""

    step: int
    cause: str


class _RunMetricsRequired(TypedDict):
    steps: int
    trials: int
    trials_since_redraw: int
    last_trial_steps: int
    success: bool
    events: int
    updates: int
    event_ratio: float
    cost: float
    final_state_norm: float
    max_state_norm: float
    eta: float
    lr_violations: int
    diverged: bool


class RunMetrics(_RunMetricsRequired, total=False):
    """What one run measured (``cells[i].runs[j].metrics``)."""

    divergence: Divergence
    redraws: int
    redraw_trial: int
    critic_cycles: int
    actor_cycles: int
    cycles_per_step: float


class _RunRequired(TypedDict):
    seed: int
    final_state: List[float]
    metrics: RunMetrics


class _RunTimingRequired(TypedDict):
    wall_seconds: float


class RunTiming(_RunTimingRequired, total=False):
    """How long one run took (machine-dependent, never compared); ``cpu_seconds`` is the
    thread's CPU time for a Rust learner, the process's for a Python one, absent when the
    clock could not be read."""

    cpu_seconds: float


class Run(_RunRequired, total=False):
    """One run (one seed) of a cell; ``timing`` is absent in a file of schema 3 or older."""

    lqr_cost: float
    initial_weights: InitialWeights
    timing: RunTiming


class Summary(TypedDict):
    """A metric over the runs that did not diverge (``n`` of them)."""

    n: int
    mean: float
    median: float
    std: float
    min: float
    max: float
    iqm: float
    ci95: List[float]


class _AggregateRequired(TypedDict):
    runs: int
    diverged: int
    diverged_rate: float
    successes: int
    success_rate: float
    success_ci95: List[float]
    diverged_ci95: List[float]
    successes_without_redraw: int
    without_redraw_share: float
    without_redraw_ci95: List[float]


class Aggregate(_AggregateRequired, total=False):
    """Summaries over a cell's runs; ``metrics`` (by metric name: ``trials``, ``cost``, ...)
    is absent when every run diverged; its ``steps_to_success`` summarises the steps of the
    runs that succeeded, absent without successes."""

    metrics: Dict[str, Summary]


class _TimingRequired(TypedDict):
    seconds: float
    steps: int
    ns_per_step: float


class Timing(_TimingRequired, total=False):
    """Machine-dependent: compared only beyond ``--time-threshold``; ``cpu_seconds`` is absent
    where a run did not record its CPU time (a file of schema 3 or older)."""

    cpu_seconds: float


class Yardstick(TypedDict):
    """A cell's cost against the LQR's on the same seeds."""

    runs: int
    cost: float
    lqr_cost: float
    ratio: float
    median_ratio: float


class _CellRequired(TypedDict):
    plant: PlantRecord
    config: Config
    runs: List[Run]
    aggregate: Aggregate
    timing: Timing


class Cell(_CellRequired, total=False):
    """One (plant, trigger) cell over its seeds."""

    yardstick: Yardstick


class _ResultsFileRequired(TypedDict):
    schema_version: int
    kind: Literal["bench", "sweep"]
    meta: Meta
    complete: bool
    cells: List[Cell]


class ResultsFile(_ResultsFileRequired, total=False):
    """A results file: what ``edhdp bench``, ``edhdp sweep`` and ``edhdp merge`` write."""

    shard: Shard

"""edhdp's typed API in one script: make, bench, sweep and evaluate, their results read as
typed dicts (edhdp.results). `mypy --strict` checks it in CI (.ci/run, python stage); it
runs as a test (python/tests/test_typed.py) and as `python python/examples/typed.py`."""

from __future__ import annotations

import edhdp
from edhdp.results import Cell, ResultsFile


class Regulator:
    """A learner for edhdp.evaluate: the LQR gain of the plant's linear model, u = -K x."""

    def __init__(self, plant: str) -> None:
        self.gain, _ = edhdp.lqr_gain(plant)
        self.resets: list[int] = []
        self.updates = 0

    def reset(self, seed: int) -> None:
        self.resets.append(seed)

    def act(self, x: list[float]) -> list[float]:
        return [-sum(k * v for k, v in zip(row, x)) for row in self.gain]

    def learn(
        self, x: list[float], u: list[float], r: float, x_next: list[float], failed: bool
    ) -> bool:
        self.updates += 1
        return False  # a fixed policy: it never updates


def success_rate(cell: Cell) -> float:
    return cell["aggregate"]["success_rate"]


def main() -> None:
    env = edhdp.make("cartpole")
    obs, _ = env.reset(seed=0)
    print(f"cartpole starts at {[round(float(v), 4) for v in obs]}")

    bench: ResultsFile = edhdp.bench("linear", beta=0.01, seeds=2, steps=300, threads=1)
    runs: int = bench["cells"][0]["aggregate"]["runs"]
    first = bench["cells"][0]["runs"][0]["metrics"]
    print(f"bench: {runs} runs, the first {first['events']} events in {first['steps']} steps")

    # The run settings the three functions share, as a typed dict passed on to one of them.
    short: edhdp.RunSettings = {"seeds": 2, "steps": 200}
    sweep = edhdp.sweep(["linear"], betas=[0.0, 0.01], threads=1, **short)
    for cell in sweep["cells"]:
        print(f"sweep: {cell['config']['trigger']}: success rate {success_rate(cell)}")

    learner = Regulator("linear")
    mine = edhdp.evaluate(learner, "linear", trigger="periodic:2", seeds=2, steps=200)
    cell = mine["cells"][0]
    yardstick = cell.get("yardstick")
    ratio = "none" if yardstick is None else f"{yardstick['median_ratio']:.3f}"
    print(
        f"evaluate: {cell['config']['learner']}, {len(learner.resets)} runs, "
        f"{learner.updates} learn calls, J / J_LQR {ratio}"
    )

    try:
        edhdp.bench("linear", seeds=-1)
    except edhdp.OptionError as e:
        print(f"refused: {e.argument}: {type(e).__name__}")


if __name__ == "__main__":
    main()

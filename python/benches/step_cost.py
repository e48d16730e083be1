"""Python-side cost of one env.step: our cart-pole environments next to Gymnasium's CartPole-v1.

    python python/benches/step_cost.py [--steps N] [--repeats R]

Each row is the best of R timings of N steps (the action fixed, reset on termination or
truncation, the reset's cost included), in microseconds per step: through gymnasium.make's
wrappers (TimeLimit, OrderEnforcing, PassiveEnvChecker, as a user gets them) and on the bare
environment (env.unwrapped), and for ours the native plant's step alone (no Gymnasium at all).
"""

import argparse
import time

import gymnasium
import numpy as np

import edhdp


def per_step(env, action, steps, repeats):
    best = float("inf")
    for _ in range(repeats):
        env.reset(seed=0)
        start = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        best = min(best, time.perf_counter() - start)
    return best / steps * 1e6


def native_step(plant, steps, repeats):
    best = float("inf")
    start_state = plant.default_x0
    for _ in range(repeats):
        plant.reset(start_state)
        start = time.perf_counter()
        for _ in range(steps):
            _, _, failed = plant.step([0.0])
            if failed:
                plant.reset(start_state)
        best = min(best, time.perf_counter() - start)
    return best / steps * 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    rows = []
    gym = gymnasium.make("CartPole-v1")
    rows.append(("CartPole-v1 (Gymnasium)", per_step(gym, 1, args.steps, args.repeats),
                 per_step(gym.unwrapped, 1, args.steps, args.repeats), None))
    for plant in ["cartpole-analytic", "cartpole-rk4", "cartpole"]:
        env = edhdp.make(plant)
        action = np.array([0.0])
        rows.append((
            edhdp.ENV_IDS[plant],
            per_step(env, action, args.steps, args.repeats),
            per_step(env.unwrapped, action, args.steps, args.repeats),
            native_step(edhdp.NativePlant(plant), args.steps, args.repeats),
        ))
    print(f"{'environment':30} {'make() us':>10} {'unwrapped us':>13} {'native us':>10}")
    for name, wrapped, bare, native in rows:
        native = f"{native:10.2f}" if native is not None else f"{'-':>10}"
        print(f"{name:30} {wrapped:10.2f} {bare:13.2f} {native}")


if __name__ == "__main__":
    main()

"""Env-steps per second of vector environments: ours native, ours under SyncVectorEnv, and
Gymnasium's own CartPoleVectorEnv.

    python python/benches/vector_env.py [--sizes 1,16,256] [--budget 51200] [--repeats 5]

For each number of sub-environments N, a timing runs ceil(budget / N) steps of the vector
environment (so about `budget` env-steps at every N) under random actions drawn before the
clock starts (uniform in the actuator's range for ours, 0 or 1 for CartPole-v1), after a
warm-up of a tenth as many steps; sub-environments that terminate or truncate autoreset on the
next step, as Gymnasium's vector environments do, and that cost is included. Each row is the
median of `repeats` timings, in env-steps (N per vector step) per second; the environments of
one N take turns, one timing each per round, so that a change of load falls on them alike:

* native: ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")``,
  edhdp's PlantVectorEnv;
* sync: ``gymnasium.make_vec(id, num_envs=N, vectorization_mode="sync")``, N PlantEnv in a
  SyncVectorEnv (the same results, bit for bit);
* CartPoleVectorEnv: ``gymnasium.make_vec("CartPole-v1", num_envs=N,
  vectorization_mode="vector_entry_point")``, Gymnasium's NumPy cart-pole (Euler, float32
  observations).

The last column is a row's rate over CartPoleVectorEnv's at the same N. The load average is
printed before and after: the timings mean little on a busy machine.
"""

import argparse
import math
import os
import statistics
import time
import warnings

import gymnasium
import numpy as np

import edhdp


def rates(cases, repeats):
    """Median env-steps per second of each `(env, actions)` in `cases`, `actions` of shape
    (steps, N, ...); the repeats take turns (one timing of each case, then the next round),
    so that a change of the machine's load falls on every case alike."""
    for env, actions in cases:
        env.reset(seed=0)
        for a in actions[: max(1, len(actions) // 10)]:
            env.step(a)
    timings = [[] for _ in cases]
    for _ in range(repeats):
        for (env, actions), times in zip(cases, timings):
            start = time.perf_counter()
            for a in actions:
                env.step(a)
            times.append(actions.shape[0] * actions.shape[1] / (time.perf_counter() - start))
    for env, _ in cases:
        env.close()
    return [statistics.median(times) for times in timings]


def make(env_id, num_envs, mode):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the passive checker's advice on unbounded spaces
        return gymnasium.make_vec(env_id, num_envs=num_envs, vectorization_mode=mode)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,16,256", help="numbers of sub-environments")
    parser.add_argument("--budget", type=int, default=51200, help="env-steps per timing")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--plants", default="cartpole-analytic,cartpole")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    plants = args.plants.split(",")
    print("load average (1, 5, 15 min) before: %.2f %.2f %.2f" % os.getloadavg())
    rng = np.random.default_rng(0)
    rows = []
    for num_envs in sizes:
        steps = math.ceil(args.budget / num_envs)
        labels = [("CartPoleVectorEnv", "CartPole-v1")]
        cases = [
            (
                make("CartPole-v1", num_envs, "vector_entry_point"),
                rng.integers(0, 2, size=(steps, num_envs)),
            )
        ]
        for plant in plants:
            env_id = edhdp.ENV_IDS[plant]
            limit = edhdp.NativePlant(plant).control_bounds[0]
            actions = rng.uniform(-limit, limit, size=(steps, num_envs, 1))
            for kind, mode in (("native", "vector_entry_point"), ("sync", "sync")):
                labels.append((kind, env_id))
                cases.append((make(env_id, num_envs, mode), actions))
        measured = rates(cases, args.repeats)
        for (kind, env_id), steps_per_s in zip(labels, measured):
            rows.append((kind, env_id, num_envs, steps_per_s, measured[0]))
    print("load average (1, 5, 15 min) after:  %.2f %.2f %.2f" % os.getloadavg())
    print()
    print("| env | id | N | env-steps/s | / CartPoleVectorEnv |")
    print("|---|---|---:|---:|---:|")
    for kind, env_id, num_envs, steps_per_s, gym in rows:
        print(f"| {kind} | {env_id} | {num_envs} | {steps_per_s:,.0f} | {steps_per_s / gym:.2f} |")


if __name__ == "__main__":
    main()

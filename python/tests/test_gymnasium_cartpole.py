"""`cartpole-analytic` against Gymnasium's own `CartPole-v1` over a fixed input sequence.

Both are the cart-pole of Barto, Sutton & Anderson (1983) with the same masses (1.0 kg cart,
0.1 kg pole), half-length 0.5 m, g = 9.8, time step 0.02 s and failure bounds (2.4 m, 12
degrees), and the same sign conventions. They differ in three documented ways:

1. friction: ours has the cart's Coulomb friction (0.0005 N) and the hinge's viscous friction
   (2e-6 N m s/rad) of Si & Wang (2001); Gymnasium has none;
2. force: Gymnasium pushes with exactly +-10 N (action 1 or 0); ours takes a continuous command
   u and applies F_max tanh(u / F_max) with F_max = 10 N, so a command of 10 applies 7.62 N and
   no command applies 10 N;
3. integrator: CartPole-v1 defaults to explicit Euler; ours is semi-implicit Euler, which
   Gymnasium's cart-pole offers as kinematics_integrator = "semi-implicit euler".

With the friction set to 0, F_max set so large that tanh is the identity to rounding, and
Gymnasium's semi-implicit option, the two agree to rounding; each difference alone moves the
trajectory measurably.
"""

import math

import gymnasium
import numpy as np
import pytest

import edhdp

START = [0.01, -0.02, 0.03, 0.04]


def fixed_actions(steps=150):
    """A bang-bang sequence (Gymnasium's actions: 1 pushes +10 N, 0 pushes -10 N), fixed once
    from START by a stabilising feedback on Gymnasium's own cart-pole, so that the pole stays up
    for the whole comparison (checked below); both plants then replay it open loop."""
    env = gymnasium.make("CartPole-v1").unwrapped
    env.reset(seed=0)
    env.kinematics_integrator = "semi-implicit euler"
    env.state = np.array(START, dtype=np.float64)
    actions = []
    for _ in range(steps):
        x, x_dot, theta, theta_dot = env.state
        actions.append(int(theta + 0.3 * theta_dot + 0.02 * x + 0.05 * x_dot > 0))
        env.step(actions[-1])
    return actions


ACTIONS = fixed_actions()
MATCHED = {"cart_friction": 0.0, "pole_friction": 0.0, "force_limit": 1e9}


def gymnasium_run(integrator="euler"):
    env = gymnasium.make("CartPole-v1").unwrapped
    env.reset(seed=0)
    env.kinematics_integrator = integrator
    env.state = np.array(START, dtype=np.float64)
    states, failed = [np.array(START)], []
    for a in ACTIONS:
        env.step(a)
        states.append(env.state.copy())
        x, _, theta, _ = env.state
        failed.append(abs(x) > env.x_threshold or abs(theta) > env.theta_threshold_radians)
        if failed[-1]:
            break  # Gymnasium's steps after a failure are undefined
    return np.array(states), failed


def edhdp_run(**params):
    env = edhdp.make("cartpole-analytic", **params).unwrapped
    env.reset(options={"state": START})
    states, failed = [np.array(START)], []
    for a in ACTIONS:
        obs, _, terminated, _, _ = env.step([10.0 if a == 1 else -10.0])
        states.append(obs)
        failed.append(terminated)
    return np.array(states), failed, env


def test_matched_parameters_agree_with_gymnasium_to_rounding():
    ours, our_failed, env = edhdp_run(**MATCHED)
    theirs, their_failed = gymnasium_run("semi-implicit euler")
    assert not any(their_failed), "the sequence keeps the pole up"
    assert our_failed == their_failed
    assert env.applied([10.0]).tolist() == pytest.approx([10.0], rel=1e-15)
    # The same equations with the operations in another order: rounding, amplified by the
    # upright pole's instability over 150 steps, stays far below any physical difference.
    assert np.max(np.abs(ours - theirs)) < 1e-10
    assert np.max(np.abs(theirs[-1] - theirs[0])) > 0.1, "the sequence moves the cart-pole"


def test_each_documented_difference_moves_the_trajectory():
    theirs, _ = gymnasium_run("semi-implicit euler")
    matched, _, _ = edhdp_run(**MATCHED)
    rounding = np.max(np.abs(matched - theirs))

    # 1. Friction (our defaults) alone.
    friction, _, _ = edhdp_run(force_limit=1e9)
    gap = np.max(np.abs(friction - theirs))
    assert rounding < 1e-10 and 1e-4 < gap < 0.1

    # 2. The saturating force alone: F_max = 10 N applies 10 tanh(1) for a command of 10.
    saturated, _, env = edhdp_run(cart_friction=0.0, pole_friction=0.0)
    assert env.applied([10.0])[0] == pytest.approx(10 * math.tanh(1.0), rel=1e-15)
    assert env.applied([1e6])[0] <= 10.0
    assert np.max(np.abs(saturated - theirs)) > 0.05

    # 3. CartPole-v1's default explicit Euler against our semi-implicit Euler.
    explicit, failed = gymnasium_run("euler")
    assert failed[-1], "the sequence fixed on semi-implicit Euler lets explicit Euler's pole fall"
    assert np.max(np.abs(matched[: len(explicit)] - explicit)) > 0.05

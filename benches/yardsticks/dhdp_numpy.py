"""A NumPy yardstick for edhdp's closed loop: the `linear` plant, the `paper` protocol,
beta = 0 (every step is an event), one trial of K steps; the algorithm of dhdp.c written the
way one writes it in NumPy, a few matrix-vector products per step (see README.md).

    python3 dhdp_numpy.py WEIGHTS K [TRACE.csv]

WEIGHTS is the 42-number file of dhdp.c (tau_c 6x3, omega_c 6, tau_a 6x2, omega_a 6x1, row by
row). Prints the same `name value...` lines as dhdp.c, with us_per_step (time.perf_counter
around the step loop only). Not bit-identical to edhdp: NumPy's products may sum and round
in another order (run.py reports the largest difference)."""

import sys
import time

import numpy as np

A = np.array([[0.9996, 0.0099], [-0.0887, 0.99]])
B = np.array([[0.0], [0.1]])
Q = np.eye(2)
R = np.array([[0.1]])
X0 = np.array([-1.0, 1.0])
L_C = L_A = 0.1
ALPHA = 1.0
LIMIT = 1e6  # divergence_limit
TINY = 1e-75
M, N, NHC, NHA = 2, 1, 6, 6


def phi(s):
    """The bipolar sigmoid tanh(s/2), as edhdp computes it."""
    m = np.expm1(-np.abs(s))
    return np.copysign(-m / (2.0 + m), s)


def run(tau_c, w_c, tau_a, w_a, steps, trace=None):
    x = X0.copy()
    last_good = x.copy()
    x_prev, u_prev, v_prev = None, None, 0.0
    cost = eta = variation = 0.0
    max_norm = np.sqrt(X0 @ X0)
    counts = dict(steps=0, events=0, updates=0, lr_violations=0)
    divergence = None
    k = 0
    for t in range(steps):
        counts["events"] += 1
        phi_a = phi(tau_a @ x)
        u = w_a.T @ phi_a
        phi_c = phi(tau_c @ np.concatenate((x, u)))
        v = w_c @ phi_c
        updated = t > 0
        if updated:
            r_prev = x_prev @ Q @ x_prev + u_prev @ R @ u_prev
            if L_C * (phi_c @ phi_c) >= 1.0 or L_A * (phi_a @ phi_a) >= 1.0:
                counts["lr_violations"] += 1
            grad = (w_c * 0.5 * (1.0 - phi_c**2)) @ tau_c[:, M:]  # dV/du (eq. 18)
            new_a = w_a - L_A * v * np.outer(phi_a, grad)  # eq. 17
            e_c = ALPHA * v + r_prev - v_prev
            new_c = w_c - L_C * e_c * phi_c  # eq. 14
            variation += np.sum((new_c - w_c) ** 2) + np.sum((new_a - w_a) ** 2)
            w_a, w_c = new_a, new_c
            counts["updates"] += 1
        v_prev, x_prev, u_prev = v, x, u
        if trace:
            row = [x[0], x[1], u[0], v, np.linalg.norm(w_c), np.linalg.norm(w_a)]
            trace.write(",".join([str(k)] + [repr(float(c)) for c in row]) + "\n")
        if updated:
            largest = max(w_c @ w_c, np.sum(w_a * w_a))
            if not np.isfinite(largest) or np.sqrt(largest) > LIMIT:
                divergence = (k, "weight norm exceeds the limit or is not finite")
                k += 1
                break
            eta = variation / (NHC + NHA)
        cost += x @ Q @ x + u @ R @ u
        x = A @ x + B @ u
        k += 1
        x[np.abs(x) < TINY] = 0.0
        size = np.sqrt(x @ x)
        if not np.isfinite(size) or size > LIMIT:
            divergence = (k - 1, "state norm exceeds the limit or is not finite")
            break
        last_good = x
        max_norm = max(max_norm, size)
    counts["steps"] = k
    return counts, cost, eta, max_norm, last_good, w_c, w_a, divergence


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(f"usage: {sys.argv[0]} WEIGHTS K [TRACE.csv]")
    w = np.loadtxt(sys.argv[1]).ravel()
    if w.size != 42:
        sys.exit(f"{sys.argv[1]}: expected 42 numbers, got {w.size}")
    tau_c = w[:18].reshape(NHC, M + N)
    w_c = w[18:24].copy()
    tau_a = w[24:36].reshape(NHA, M)
    w_a = w[36:42].reshape(NHA, N).copy()
    steps = int(sys.argv[2])
    trace = open(sys.argv[3], "w") if len(sys.argv) == 4 else None
    if trace:
        trace.write("k,x1,x2,u,V,critic_norm,actor_norm\n")
    start = time.perf_counter()
    counts, cost, eta, max_norm, x, w_c, w_a, divergence = run(
        tau_c, w_c, tau_a, w_a, steps, trace)
    seconds = time.perf_counter() - start
    if trace:
        trace.close()

    def row(name, values):
        print(name, *(repr(float(v)) for v in np.ravel(values)))

    for name, value in counts.items():
        print(name, value)
    print("diverged", "no" if divergence is None else "yes")
    if divergence:
        print("divergence", *divergence)
    row("cost", cost)
    row("eta", eta)
    row("max_state_norm", max_norm)
    row("final_state_norm", np.sqrt(x @ x))
    row("final_state", x)
    row("critic_input", tau_c)
    row("critic_output", w_c)
    row("actor_input", tau_a)
    row("actor_output", w_a)
    print(f"us_per_step {seconds * 1e6 / max(counts['steps'], 1):.3f}")


if __name__ == "__main__":
    main()

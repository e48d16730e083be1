/* A plain-C yardstick for edhdp's closed loop: the `linear` plant, the `paper` protocol,
 * beta = 0 (time-driven: every step is an event), one trial of K steps.
 *
 * The same arithmetic as edhdp (src/algorithm/{agent,networks,math}.rs,
 * src/experiment/runner.rs, plants/src/linear.rs), every floating-point operation in the
 * same order, so that the result is bit-identical; see README.md.
 *
 *   cc -std=c99 -O2 -ffp-contract=off -o dhdp dhdp.c -lm
 *   cc -std=c99 -O3 -mavx2 -ffp-contract=off -DVECTOR_PHI -DNH=128 -o dhdp128 dhdp.c -lm
 *   ./dhdp WEIGHTS K [TRACE.csv]
 *
 * NH (default 6): the hidden units of both networks. VECTOR_PHI: phi over a whole layer
 * without branches (the C of src/algorithm/sigmoid.rs, the same bits), in a loop the compiler
 * vectorises; without it, one call of libm's expm1 per unit.
 *
 * WEIGHTS: 7 NH numbers separated by white space (42 for NH = 6), the run's initial weights in
 * the layout of a results file's `initial_weights`: tau_c (NH rows of 3), omega_c (NH), tau_a
 * (NH rows of 2), omega_a (NH rows of 1). run.py writes it from an edhdp results file.
 * TRACE: a per-step CSV like `edhdp bench --trace` (k, x1, x2, u, V, |omega_c|, |omega_a|);
 * writing it slows the loop, so its timing means nothing.
 *
 * Prints `name value...` lines: the run's metrics, the final state and weights with %.17g,
 * and ns_per_step, timed with clock_gettime around the step loop only. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define M 2   /* state dimension */
#define N 1   /* control dimension */
#ifndef NH
#define NH 6
#endif
#define NHC NH /* critic hidden units */
#define NHA NH /* actor hidden units */

static const double A[M][M] = {{0.9996, 0.0099}, {-0.0887, 0.99}};
static const double B[M] = {0.0, 0.1};
static const double Q[M * M] = {1.0, 0.0, 0.0, 1.0};
static const double R[N * N] = {0.1};
static const double X0[M] = {-1.0, 1.0};
#ifndef RATE
#define RATE 0.1 /* l_c = l_a, the paper's; wide networks need less (run.py --rate) */
#endif
static const double L_C = RATE, L_A = RATE, ALPHA = 1.0;
static const double LIMIT = 1e6; /* divergence_limit */
static const double TINY = 1e-75;

/* Rust's `Iterator::sum` of f64 starts from -0.0, and -0.0 + p == p for every p (signed
 * zeros included): a dot product is p0 + p1 + ... from the left. */
static double dot(const double *a, const double *b, int n) {
    double s = -0.0;
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

static double dist_sq(const double *a, const double *b, int n) {
    double s = -0.0;
    for (int i = 0; i < n; i++) s += (a[i] - b[i]) * (a[i] - b[i]);
    return s;
}

/* v' M v; the outer sum starts from +0.0 as in math::quad_form. */
static double quad_form(const double *m, const double *v, int n) {
    double s = 0.0;
    for (int i = 0; i < n; i++) s += v[i] * dot(m + i * n, v, n);
    return s;
}

/* math::norm: the plain norm unless it overflows or underflows. */
static double norm(const double *a, int n) {
    double plain = sqrt(dot(a, a, n));
    int zero = 1;
    for (int i = 0; i < n; i++) zero &= a[i] == 0.0;
    if (isfinite(plain) && (plain > 0.0 || zero)) return plain;
    double big = 0.0;
    int nan = 0;
    for (int i = 0; i < n; i++) {
        big = fmax(big, fabs(a[i]));
        nan |= isnan(a[i]);
    }
    if (!isfinite(big) || big == 0.0 || nan) return plain;
    double s = -0.0;
    for (int i = 0; i < n; i++) s += (a[i] / big) * (a[i] / big);
    return big * sqrt(s);
}

static const double LN2_HI = 6.93147180369123816490e-01, LN2_LO = 1.90821492927058770002e-10,
                    INVLN2 = 1.44269504088896338700e+00, Q1 = -3.33333333333331316428e-02,
                    Q2 = 1.58730158725481460165e-03, Q3 = -7.93650757867487942473e-05,
                    Q4 = 4.00821782732936239552e-06, Q5 = -2.01099218183624371326e-07;

static double from_bits(uint64_t b) {
    double d;
    memcpy(&d, &b, 8);
    return d;
}

/* fdlibm's expm1 for x <= 0 (FreeBSD's s_expm1.c as the libm crate has it, which edhdp calls):
 * glibc's own expm1 differs from it in the last bit for a few arguments. */
static double fdlibm_expm1(double x) {
    uint64_t ui;
    memcpy(&ui, &x, 8);
    uint32_t hx = (uint32_t)(ui >> 32) & 0x7fffffff;
    double hi, lo, c, t;
    int k;
    if (hx >= 0x4043687A) { /* |x| >= 56 ln 2 */
        if (isnan(x)) return x;
        return -1.0; /* x < 0 here */
    }
    if (hx > 0x3fd62e42) { /* |x| > 0.5 ln 2 */
        if (hx < 0x3FF0A2B2) { /* and |x| < 1.5 ln 2 */
            hi = x + LN2_HI;
            lo = -LN2_LO;
            k = -1;
        } else {
            k = (int)(INVLN2 * x + -0.5);
            t = (double)k;
            hi = x - t * LN2_HI;
            lo = t * LN2_LO;
        }
        x = hi - lo;
        c = (hi - x) - lo;
    } else if (hx < 0x3c900000) { /* |x| < 2^-54 */
        return x;
    } else {
        c = 0.0;
        k = 0;
    }
    double hfx = 0.5 * x, hxs = x * hfx;
    double r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
    t = 3.0 - r1 * hfx;
    double e = hxs * ((r1 - t) / (6.0 - x * t));
    if (k == 0) return x - (x * e - hxs);
    e = x * (e - c) - c;
    e -= hxs;
    if (k == -1) return 0.5 * (x - e) - 0.5;
    double twopk = from_bits((uint64_t)(0x3ff + k) << 52); /* k <= -2 */
    return (x - e + 1.0) * twopk - 1.0;
}

/* The bipolar sigmoid as math::bipolar_sigmoid computes it. */
static inline double phi(double s) {
    /* Below 2^-54, expm1(-|s|) = -|s| and 2 - |s| rounds to 2: phi is s / 2, which is s * 0.5
     * (the same bits, without a division), as sigmoid.rs takes it for a layer at the origin. */
    if (fabs(s) < 0x1p-54) return s * 0.5;
    double m = fdlibm_expm1(-fabs(s));
    return copysign(-m / (2.0 + m), s);
}

#ifdef VECTOR_PHI
/* fdlibm_expm1 with every branch computed and the right one selected per element:
 * sigmoid::bipolar_sigmoid_in_place, the bits of phi(). */
/* fdlibm's bounds on the high word of |x|, as numbers. */
static const double TINY_X = 0x1p-54, HALF_LN2 = 0x1.62e43p-2, THREE_HALVES_LN2 = 0x1.0a2b2p+0,
                    SATURATE = 0x1.3687ap+5;
static const double EXPONENT_BIAS_MAGIC = 4503599627371519.0; /* 2^52 + 1023 */
static const double ROUND_MAGIC = 6755399441055744.0;         /* 1.5 2^52 */

static void phi_layer(double *restrict v, int n) {
    /* A layer whose every input is below 2^-54 (a state at the origin) takes expm1's first
     * branch only, as the calls of phi() would. */
    int past = 0;
    for (int i = 0; i < n; i++) past |= !(fabs(v[i]) < TINY_X);
    if (!past) {
        for (int i = 0; i < n; i++) v[i] *= 0.5; /* phi(s) = s / 2 there: see phi() */
        return;
    }
    for (int i = 0; i < n; i++) {
        double s = v[i], a = fabs(s), x = -a;
        double w = INVLN2 * x + -0.5;
        double r = (w + ROUND_MAGIC) - ROUND_MAGIC;
        double tg = r < w ? r + 1.0 : r; /* (int)w, truncation towards zero, for w < 0 */
        int near = a < THREE_HALVES_LN2;
        double t = near ? -1.0 : tg;
        double hi = near ? x + LN2_HI : x - t * LN2_HI;
        double lo = near ? -LN2_LO : t * LN2_LO;
        double xr = hi - lo;
        double c = (hi - xr) - lo;
        int small = a < HALF_LN2;
        double y = small ? x : xr;
        double hfx = 0.5 * y, hxs = y * hfx;
        double r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
        double t3 = 3.0 - r1 * hfx;
        double e = hxs * ((r1 - t3) / (6.0 - y * t3));
        double m_k0 = y - (y * e - hxs);
        e = y * (e - c) - c;
        e = e - hxs;
        double m_km1 = 0.5 * (y - e) - 0.5;
        double tb = t + EXPONENT_BIAS_MAGIC, twopk;
        uint64_t bits;
        memcpy(&bits, &tb, 8);
        bits <<= 52; /* 2^k */
        memcpy(&twopk, &bits, 8);
        double m_k = (y - e + 1.0) * twopk - 1.0;
        double m = t == -1.0 ? m_km1 : m_k;
        m = small ? m_k0 : m;
        m = a < TINY_X ? -a : m;
        m = a >= SATURATE ? -1.0 : m;
        v[i] = copysign(-m / (2.0 + m), s);
    }
}
#else
static void phi_layer(double *v, int n) {
    for (int i = 0; i < n; i++) v[i] = phi(v[i]);
}
#endif

typedef struct {
    double tau_c[NHC][M + N], w_c[NHC], tau_a[NHA][M], w_a[NHA][N];
} Weights;

typedef struct {
    long steps, events, updates, lr_violations;
    double cost, eta, max_state_norm, final_state_norm;
    double x[M]; /* final state (the last one within the limits) */
    long diverged_at; /* -1: did not diverge */
    const char *cause;
} Outcome;

static Outcome run(Weights *w, long K, FILE *trace) {
    Outcome o = {0};
    o.diverged_at = -1;
    o.cause = "";
    double x[M], last_good[M];
    double x_prev[M] = {0}, u[N] = {0}, u_prev[N] = {0}, v_prev = 0.0;
    double phi_a[NHA], phi_c[NHC], grad[N], w_c_before[NHC], w_a_before[NHA][N];
    double weight_variation = 0.0, actor_norm_sq = dot(&w->w_a[0][0], &w->w_a[0][0], NHA * N);
    double cost = 0.0, eta = 0.0, max_state_norm = norm(X0, M);
    long k = 0;
    for (int i = 0; i < M; i++) x[i] = last_good[i] = X0[i];

    for (long t = 0; t < K; t++) {
        /* Agent::step. beta = 0: every step is an event. */
        int updated = 0;
        o.events++;
        for (int l = 0; l < NHA; l++) phi_a[l] = dot(w->tau_a[l], x, M);
        phi_layer(phi_a, NHA);
        for (int i = 0; i < N; i++) u[i] = 0.0; /* Actor::control_of */
        for (int l = 0; l < NHA; l++)
            for (int i = 0; i < N; i++) u[i] += w->w_a[l][i] * phi_a[l];
        for (int l = 0; l < NHC; l++)
            phi_c[l] = dot(w->tau_c[l], x, M) + dot(w->tau_c[l] + M, u, N);
        phi_layer(phi_c, NHC);
        double v = dot(w->w_c, phi_c, NHC);
        if (t > 0) { /* Agent::update, actor first */
            double r_prev = quad_form(Q, x_prev, M) + quad_form(R, u_prev, N);
            if (L_C * dot(phi_c, phi_c, NHC) >= 1.0 || L_A * dot(phi_a, phi_a, NHA) >= 1.0)
                o.lr_violations++;
            for (int l = 0; l < NHC; l++) w_c_before[l] = w->w_c[l];
            for (int l = 0; l < NHA; l++)
                for (int i = 0; i < N; i++) w_a_before[l][i] = w->w_a[l][i];
            /* dV/du = omega_c' C, C_li = 1/2 (1 - phi_c,l^2) tau_c[l, m+i] (eq. 18) */
            for (int i = 0; i < N; i++) grad[i] = 0.0;
            for (int l = 0; l < NHC; l++) {
                double g = w->w_c[l] * 0.5 * (1.0 - phi_c[l] * phi_c[l]);
                for (int i = 0; i < N; i++) grad[i] += g * w->tau_c[l][M + i];
            }
            /* omega_a <- omega_a - l_a phi_a (dV/du)' V (eq. 17) */
            for (int l = 0; l < NHA; l++) {
                double s = L_A * phi_a[l] * v;
                for (int i = 0; i < N; i++) w->w_a[l][i] -= s * grad[i];
            }
            /* omega_c <- omega_c - l_c phi_c e_c (eq. 14) */
            double e_c = ALPHA * v + r_prev - v_prev;
            for (int l = 0; l < NHC; l++) w->w_c[l] -= L_C * phi_c[l] * e_c;
            weight_variation += dist_sq(w->w_c, w_c_before, NHC) +
                                dist_sq(&w->w_a[0][0], &w_a_before[0][0], NHA * N);
            o.updates++;
            actor_norm_sq = dot(&w->w_a[0][0], &w->w_a[0][0], NHA * N);
            updated = 1;
        }
        v_prev = v;
        for (int i = 0; i < M; i++) x_prev[i] = x[i];
        for (int i = 0; i < N; i++) u_prev[i] = u[i];
        if (trace) {
            double c = dot(w->w_c, w->w_c, NHC);
            fprintf(trace, "%ld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, x[0], x[1], u[0], v,
                    sqrt(c), sqrt(actor_norm_sq));
        }

        /* The runner: weight checks (runner::check_weights), cost, plant, TINY, state check. */
        if (updated) {
            double c = dot(w->w_c, w->w_c, NHC);
            double largest = (isnan(c) || isnan(actor_norm_sq)) ? NAN : fmax(c, actor_norm_sq);
            double e = weight_variation / (double)(NHC + NHA);
            const char *cause = !isfinite(largest)    ? "weights are not finite"
                                : sqrt(largest) > LIMIT ? "weight norm exceeds the limit"
                                : !isfinite(e)          ? "weight variation is not finite"
                                                        : NULL;
            if (cause) {
                o.diverged_at = k++;
                o.cause = cause;
                break;
            }
            eta = e;
        }
        double r = quad_form(Q, x, M) + quad_form(R, u, N);
        if (!isfinite(cost + r)) {
            o.diverged_at = k++;
            o.cause = "cost is not finite";
            break;
        }
        cost += r;
        /* Linear::step */
        double x1 = x[0], x2 = x[1];
        x[0] = A[0][0] * x1 + A[0][1] * x2 + B[0] * u[0];
        x[1] = A[1][0] * x1 + A[1][1] * x2 + B[1] * u[0];
        k++;
        int tiny = 0;
        for (int i = 0; i < M; i++) tiny |= x[i] != 0.0 && fabs(x[i]) < TINY;
        if (tiny)
            for (int i = 0; i < M; i++)
                if (fabs(x[i]) < TINY) x[i] = 0.0;
        int finite = 1;
        for (int i = 0; i < M; i++) finite &= isfinite(x[i]);
        double size = finite ? norm(x, M) : NAN;
        if (!finite || size > LIMIT) {
            o.diverged_at = k - 1;
            o.cause = finite ? "state norm exceeds the limit" : "state is not finite";
            break;
        }
        for (int i = 0; i < M; i++) last_good[i] = x[i];
        max_state_norm = fmax(max_state_norm, size);
    }
    o.steps = k;
    o.cost = cost;
    o.eta = eta;
    o.max_state_norm = max_state_norm;
    o.final_state_norm = norm(last_good, M);
    for (int i = 0; i < M; i++) o.x[i] = last_good[i];
    return o;
}

static void print_row(const char *name, const double *v, int n) {
    printf("%s", name);
    for (int i = 0; i < n; i++) printf(" %.17g", v[i]);
    printf("\n");
}

int main(int argc, char **argv) {
    if (argc < 3 || argc > 4) {
        fprintf(stderr, "usage: %s WEIGHTS K [TRACE.csv]\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        perror(argv[1]);
        return 1;
    }
    Weights w;
    double *all[] = {&w.tau_c[0][0], w.w_c, &w.tau_a[0][0], &w.w_a[0][0]};
    int len[] = {NHC * (M + N), NHC, NHA * M, NHA * N};
    for (int p = 0; p < 4; p++)
        for (int i = 0; i < len[p]; i++)
            if (fscanf(f, "%lf", &all[p][i]) != 1) {
                fprintf(stderr, "%s: expected %d numbers\n", argv[1], 7 * NH);
                return 1;
            }
    fclose(f);
    long K = atol(argv[2]);
    FILE *trace = NULL;
    if (argc == 4) {
        trace = fopen(argv[3], "w");
        if (!trace) {
            perror(argv[3]);
            return 1;
        }
        fprintf(trace, "k,x1,x2,u,V,critic_norm,actor_norm\n");
    }

    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    Outcome o = run(&w, K, trace);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (trace) fclose(trace);

    printf("steps %ld\nevents %ld\nupdates %ld\nlr_violations %ld\n", o.steps, o.events,
           o.updates, o.lr_violations);
    printf("diverged %s\n", o.diverged_at < 0 ? "no" : "yes");
    if (o.diverged_at >= 0) printf("divergence %ld %s\n", o.diverged_at, o.cause);
    printf("cost %.17g\neta %.17g\nmax_state_norm %.17g\nfinal_state_norm %.17g\n", o.cost,
           o.eta, o.max_state_norm, o.final_state_norm);
    print_row("final_state", o.x, M);
    print_row("critic_input", &w.tau_c[0][0], NHC * (M + N));
    print_row("critic_output", w.w_c, NHC);
    print_row("actor_input", &w.tau_a[0][0], NHA * M);
    print_row("actor_output", &w.w_a[0][0], NHA * N);
    printf("ns_per_step %.3f\n", o.steps > 0 ? seconds * 1e9 / (double)o.steps : 0.0);
    return 0;
}

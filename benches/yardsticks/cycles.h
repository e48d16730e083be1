/* The set-up that actor_cycles.c and run_lanes.c share: dhdp.c's phi (its `main` renamed
 * away), the cart-pole protocol's sizes, a seeded uniform draw (splitmix64) and LAYER, phi over
 * a layer or, with -DFREE_PHI, nothing (the floor of everything else). */
#define _POSIX_C_SOURCE 199309L
#define main dhdp_main
#define NH 12
#include "dhdp.c"
#undef main

#define MS 4   /* the cart-pole's state */
#define COLS 5 /* the critic sees [x; u] */
#define H 12

static uint64_t rng_state = 0x9e3779b97f4a7c15u;
static double uniform(double lo, double hi) { /* splitmix64 */
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    z ^= z >> 31;
    return lo + (hi - lo) * (double)(z >> 11) * 0x1p-53;
}

#ifdef FREE_PHI
#define LAYER(v, n) ((void)(v), (void)(n))
#else
#define LAYER(v, n) phi_layer(v, n)
#endif

/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * sim_rng.h — the simulator's own deterministic random numbers: xoshiro256**
 * seeded through splitmix64, uniform doubles and Box-Muller Gaussians.
 * Every random stream of lms511-sim (range noise, faults, survey noise) is a
 * separate struct sim_rng derived from --seed, so enabling a fault never
 * changes the ranges of a scan.  Not for cryptography.
 */
#ifndef LMSCAL_SIM_RNG_H
#define LMSCAL_SIM_RNG_H

#include <stdint.h>

struct sim_rng {
	uint64_t s[4];
	int      have_spare;   /* Box-Muller makes two normals per draw */
	double   spare;
};

/* Seeds the state from (seed, stream): equal pairs give equal sequences. */
void     sim_rng_seed(struct sim_rng *r, uint64_t seed, uint64_t stream);
uint64_t sim_rng_next(struct sim_rng *r);
/* Uniform in [0, 1), 53 random bits. */
double   sim_rng_uniform(struct sim_rng *r);
/* Uniform integer in [lo, hi] (hi >= lo). */
uint32_t sim_rng_range(struct sim_rng *r, uint32_t lo, uint32_t hi);
/* 1 with probability p (p <= 0: never, p >= 1: always). */
int      sim_rng_chance(struct sim_rng *r, double p);
/* Standard normal N(0, 1). */
double   sim_rng_gauss(struct sim_rng *r);

#endif

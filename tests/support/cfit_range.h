/* SPDX-License-Identifier: BSD-2-Clause */
/*
 * cfit_range.h — range-space maximum-likelihood circle fit, kept for
 * research beside the detector's fitters (fixmodel/circlefit.h): measured in
 * bench_detect (a better radius, a centre at 1.17–1.41× the KCR bound, and
 * too slow for the detector's budget), not adopted by the daemon.
 */
#ifndef LMSCAL_CFIT_RANGE_H
#define LMSCAL_CFIT_RANGE_H

#include "circlefit.h"

/* Maximum-likelihood fit for range noise along the beams: the scanner at
 * the origin, the beam directions p_i/|p_i| exact and the ranges |p_i|
 * noisy with σ_r, so the residual of point i is its range minus the range
 * ρ_i(xc, yc, r) at which beam i meets the circle (near side).  A plain
 * nonlinear regression with exact regressors, unlike the geometric fits.
 * Needs a close start (e.g. the cfit_beam fit).  flags:
 * CFIT_RANGE_CORRECT_BIAS subtracts the second-order bias of its mean
 * (Box 1971), CFIT_RANGE_MEDIAN that of its median instead; out->bias
 * holds the one chosen (the mean's when neither).  out->rms is the RMS range residual, out->chi2
 * Σ e_i²/σ_r², out->cov σ_r²·(JᵀJ)⁻¹. */
#define CFIT_RANGE_CORRECT_BIAS 1u
#define CFIT_RANGE_MEDIAN 2u
/* The centre only, by the mean's (or with CFIT_RANGE_MEDIAN the median's)
 * bias; the radius stays the ML value unless a flag above is set too. */
#define CFIT_RANGE_CORRECT_CENTRE 4u
int cfit_range(const double *x, const double *y, int n, double sigma_r,
               const struct cfit_circle *init, unsigned flags,
               struct cfit_beam_fit *out, const char **why);

/* Beams at |cos ψ| below this (nearly tangent) take the range model's
 * continuation ρ = b·c − CFIT_RANGE_COS_MIN·r (see circlefit.c). */
#define CFIT_RANGE_COS_MIN 0.2

#endif

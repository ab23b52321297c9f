/* SPDX-License-Identifier: BSD-2-Clause */
/* sample.h — the size of the statistical tests' samples.
 *
 * Under the sanitizers (make check) a test checks memory and undefined
 * behaviour along its code paths, which half the seeds (or half the places
 * of a grid) walk as well, at
 * two to three times the processor time of a plain run; the statistics
 * themselves are make test's.  So a sanitized build runs TEST_SEEDS(n)
 * seeds where a plain one runs n, and the bounds a test derives from its
 * sample size follow.
 */
#ifndef LMSCAL_TEST_SAMPLE_H
#define LMSCAL_TEST_SAMPLE_H

#if defined(__SANITIZE_ADDRESS__)
#define TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_SANITIZED 1
#endif
#endif
#ifndef TEST_SANITIZED
#define TEST_SANITIZED 0
#endif

#define TEST_SEEDS(n) (TEST_SANITIZED ? ((n) + 1) / 2 : (n))
/* A grid of places is walked in steps of TEST_STRIDE: every place in a
 * plain build, every second one under the sanitizers (a grid that already
 * runs one seed per place). */
#define TEST_STRIDE (TEST_SANITIZED ? 2 : 1)

#endif

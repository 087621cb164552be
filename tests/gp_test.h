/* gp_test.h: the few macros our ctest programs use.  Each test program
 * returns 0 when every check passed, 1 otherwise, and prints each failed
 * check with file, line and the values compared. */
#ifndef GP_TEST_H
#define GP_TEST_H

#include <math.h>
#include <stdio.h>

static int gp_test_failures = 0;

#define CHECK(cond)                                                              \
  do {                                                                           \
    if (!(cond)) {                                                               \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);   \
      gp_test_failures++;                                                        \
    }                                                                            \
  } while (0)

/* |a - b| <= tol */
#define CHECK_NEAR(a, b, tol)                                                    \
  do {                                                                           \
    double gp_a_ = (a), gp_b_ = (b), gp_t_ = (tol);                              \
    if (!(fabs(gp_a_ - gp_b_) <= gp_t_)) {                                       \
      fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.17g, %s = %.17g, tol %g\n", \
              __FILE__, __LINE__, #a, gp_a_, #b, gp_b_, gp_t_);                  \
      gp_test_failures++;                                                        \
    }                                                                            \
  } while (0)

/* |a - b| <= rel * max(|a|, |b|) */
#define CHECK_REL(a, b, rel)                                                     \
  do {                                                                           \
    double gp_a_ = (a), gp_b_ = (b), gp_r_ = (rel);                              \
    double gp_m_ = fmax(fabs(gp_a_), fabs(gp_b_));                               \
    if (!(fabs(gp_a_ - gp_b_) <= gp_r_ * gp_m_)) {                               \
      fprintf(stderr, "%s:%d: CHECK_REL failed: %s = %.17g, %s = %.17g, rel %g\n", \
              __FILE__, __LINE__, #a, gp_a_, #b, gp_b_, gp_r_);                  \
      gp_test_failures++;                                                        \
    }                                                                            \
  } while (0)

#define CHECK_OK(expr, errp)                                                     \
  do {                                                                           \
    int gp_rc_ = (expr);                                                         \
    if (gp_rc_ != 0) {                                                           \
      fprintf(stderr, "%s:%d: %s returned %d: %s\n", __FILE__, __LINE__, #expr,  \
              gp_rc_, (errp)->msg);                                              \
      gp_test_failures++;                                                        \
    }                                                                            \
  } while (0)

#define TEST_END()                                                               \
  do {                                                                           \
    if (gp_test_failures) fprintf(stderr, "%d check(s) failed\n", gp_test_failures); \
    return gp_test_failures ? 1 : 0;                                             \
  } while (0)

#endif

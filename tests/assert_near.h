/* assert_near.h - a cmocka assertion for doubles, shared by every test. */
#ifndef ASSERT_NEAR_H
#define ASSERT_NEAR_H

/* |a - b| <= tol, with both values in the message when not */
#define assert_near(a, b, tol)                                                                                     \
    do {                                                                                                           \
        double a_ = (a), b_ = (b);                                                                                 \
        if (!(a_ - b_ <= (tol) && b_ - a_ <= (tol)))                                                               \
            fail_msg("%s = %.9g, %s = %.9g, tolerance %g", #a, a_, #b, b_, (double)(tol));                        \
    } while (0)

#endif

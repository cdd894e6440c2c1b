/* search_check.h - hp_search must equal hp_search_exhaustive. */
#ifndef SEARCH_CHECK_H
#define SEARCH_CHECK_H

#include "test_util.h"

static inline void check_search_equal(const hp_db *db, const hp_features *q, int32_t seed)
{
    hp_match fast, ref;
    int a = hp_search(db, q, seed, &fast), b = hp_search_exhaustive(db, q, &ref);
    assert_int_equal(a, b);
    assert_int_equal(fast.index, ref.index);
    assert_int_equal(fast.e_q8, ref.e_q8);
    assert_int_equal(fast.p1, ref.p1);
    assert_int_equal(fast.p2, ref.p2);
    assert_int_equal(fast.runner_up, ref.runner_up);
    assert_int_equal(fast.runner_up_e_q8, ref.runner_up_e_q8);
    assert_int_equal(fast.dropped_p1 + fast.dropped_p2 + fast.pruned + fast.evaluated, db->count);
    assert_int_equal(ref.dropped_p1 + ref.dropped_p2 + ref.evaluated, db->count);
    assert_int_equal(ref.pruned, 0);
}

#endif /* SEARCH_CHECK_H */

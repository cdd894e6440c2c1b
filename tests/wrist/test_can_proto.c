/* test_can_proto.c - CAN frame encoding byte by byte, rounding and
 * saturation, and the DBC text. (The DBC is decoded by cantools in
 * tests/e2e/test_hp_wrist.py.) */
#include "wrist_test.h"

#include "wrist/can_proto.h"

static void frames_byte_by_byte(void **state)
{
    wr_can_status st = {7, WR_FLAG_ENABLED | WR_FLAG_TRACKING, 5, 12345, 0xbeef, WR_CAL_DONE};
    int16_t slot[32] = {100, -100, 32767, -32767, 4500};
    wr_can_frame f[9];
    static const uint8_t s0[8] = {7, 3, 123, 0, 5, WR_CAL_DONE, 0xef, 0xbe};
    static const uint8_t t0[8] = {100, 0, 0x9c, 0xff, 0xff, 0x7f, 0x01, 0x80};
    static const uint8_t t1[8] = {0x94, 0x11, 0x00, 0x80, 0x00, 0x80, 0x00, 0x80};
    (void)state;
    assert_int_equal(wr_can_encode(0x300, &st, slot, 5, f), 3);
    assert_int_equal(f[0].id, 0x300);
    assert_int_equal(f[0].len, 8);
    assert_memory_equal(f[0].data, s0, 8); /* latency 12345 us = 123 x 0.1 ms */
    assert_int_equal(f[1].id, 0x301);
    assert_memory_equal(f[1].data, t0, 8);
    assert_int_equal(f[2].id, 0x302);
    assert_memory_equal(f[2].data, t1, 8); /* slots 5..7 are empty: -32768 */
    st.latency_us = 10000000;               /* 10 s saturates */
    assert_int_equal(wr_can_encode(0x300, &st, slot, 0, f), 1);
    assert_int_equal(f[0].data[2] | f[0].data[3] << 8, 0xffff);
    assert_int_equal(wr_can_encode(0x7f0, &st, slot, 32, f), 9); /* 0x7f8 is the last id */
    assert_int_equal(wr_can_encode(0x7f8, &st, slot, 32, f), -1);
    assert_int_equal(wr_can_encode(0x300, &st, slot, 33, f), -1);
}

static void centidegrees_round_and_saturate(void **state)
{
    (void)state;
    assert_int_equal(wr_can_cdeg(12.345), 1235);
    assert_int_equal(wr_can_cdeg(-12.345), -1235);
    assert_int_equal(wr_can_cdeg(0.004), 0);
    assert_int_equal(wr_can_cdeg(400), 32767);
    assert_int_equal(wr_can_cdeg(-400), -32767); /* never the "no channel" value */
    assert_int_equal(wr_can_cdeg(0.0 / 0.0), WR_CAN_NO_CHANNEL);
}

static void dbc_names_and_ids(void **state)
{
    static char buf[65536];
    const char *names[6] = {"thumb", NULL, "", "index", "middle", "ring"};
    int n;
    (void)state;
    n = wr_can_dbc(0x120, 6, names, buf, sizeof buf);
    assert_true(n > 0 && (size_t)n == strlen(buf));
    assert_non_null(strstr(buf, "BO_ 288 HP_STATUS: 8 HP_WRIST"));
    assert_non_null(strstr(buf, "BO_ 289 HP_TARGETS_0: 8 HP_WRIST"));
    assert_non_null(strstr(buf, "BO_ 290 HP_TARGETS_1: 8 HP_WRIST"));
    assert_null(strstr(buf, "BO_ 291"));
    assert_non_null(strstr(buf, " SG_ thumb : 0|16@1- (0.01,0)"));
    assert_non_null(strstr(buf, " SG_ ch1 : 16|16@1-"));
    assert_non_null(strstr(buf, " SG_ ch2 : 32|16@1-"));
    assert_non_null(strstr(buf, " SG_ ring : 16|16@1-"));
    assert_non_null(strstr(buf, " SG_ ch7 : 48|16@1-"));
    assert_int_equal(wr_can_dbc(0x300, 32, NULL, buf, 100), -1); /* too small: refused, terminated */
    assert_true(strlen(buf) < 100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(frames_byte_by_byte),
        cmocka_unit_test(centidegrees_round_and_saturate),
        cmocka_unit_test(dbc_names_and_ids),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

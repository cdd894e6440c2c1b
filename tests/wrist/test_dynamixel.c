/* test_dynamixel.c - Protocol 2.0 packets against the ROBOTIS e-Manual's
 * worked examples (ping, read, write, sync read, sync write, a status),
 * byte stuffing both ways, status parsing through noise, cut packets and
 * bad CRCs, and the unit conversions. (Every packet hp_wrist sends is also
 * compared with the official SDK's, and a simulated chain answers it, in
 * tests/e2e/test_hp_wrist_dynamixel.py.) */
#include "wrist_test.h"

#include "wrist/dynamixel.h"

static void hex(const char *h, uint8_t *out, size_t *n)
{
    unsigned v;
    *n = 0;
    while (sscanf(h, "%2x", &v) == 1) {
        out[(*n)++] = (uint8_t)v;
        h += 2;
        while (*h == ' ')
            h++;
    }
}

static void packet_is(const uint8_t *got, size_t n, const char *want_hex)
{
    uint8_t want[64];
    size_t m;
    hex(want_hex, want, &m);
    assert_int_equal(n, m);
    assert_memory_equal(got, want, m);
}

static void the_manuals_examples(void **state)
{
    uint8_t p[WR_DXL_MAX_PACKET], ids[2] = {1, 2}, data[8] = {0x96, 0, 0, 0, 0xaa, 0, 0, 0};
    uint8_t goal[4] = {0, 2, 0, 0};
    (void)state;
    packet_is(p, wr_dxl_packet(p, sizeof p, 1, WR_DXL_PING, NULL, 0), "FF FF FD 00 01 03 00 01 19 4E");
    packet_is(p, wr_dxl_read(p, sizeof p, 1, 132, 4), "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15");
    packet_is(p, wr_dxl_write(p, sizeof p, 1, 116, goal, 4), "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89");
    packet_is(p, wr_dxl_sync_read(p, sizeof p, 132, 4, ids, 2), "FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA");
    packet_is(p, wr_dxl_sync_write(p, sizeof p, 116, 4, ids, 2, data),
              "FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87");
    assert_int_equal(wr_dxl_packet(p, 9, 1, WR_DXL_PING, NULL, 0), 0); /* does not fit */
}

/* FF FF FD in the parameters gets an FD after it; the length counts it */
static void stuffing_both_ways(void **state)
{
    uint8_t p[WR_DXL_MAX_PACKET], param[6] = {0x74, 0x00, 0xff, 0xff, 0xfd, 0x01}, buf[80];
    wr_dxl_status st;
    size_t n, used, k;
    (void)state;
    n = wr_dxl_packet(p, sizeof p, 3, WR_DXL_WRITE, param, 6);
    assert_int_equal(n, 7 + 1 + 6 + 1 + 2);
    assert_int_equal(p[5] | p[6] << 8, 1 + 6 + 1 + 2);
    assert_int_equal(p[12], 0xfd);
    assert_int_equal(p[13], 0xfd); /* the stuffing */
    assert_int_equal(p[14], 0x01);
    assert_int_equal(wr_dxl_crc(0, p, n - 2), p[n - 2] | p[n - 1] << 8);
    /* a status packet with the same data comes back unstuffed */
    n = wr_dxl_packet(p, sizeof p, 3, WR_DXL_STATUS, (const uint8_t[]){0x00, 0xff, 0xff, 0xfd, 0xfd, 0x07}, 6);
    assert_int_equal(wr_dxl_parse_status(p, n, &st, &used), 1);
    assert_int_equal(used, n);
    assert_int_equal(st.id, 3);
    assert_int_equal(st.error, 0);
    assert_int_equal(st.n, 5);
    assert_memory_equal(st.data, ((const uint8_t[]){0xff, 0xff, 0xfd, 0xfd, 0x07}), 5);
    /* a pattern that is not one: FF FD and FF FF FC are left alone */
    for (k = 0; k < 6; k++)
        buf[k] = (uint8_t[]){0x74, 0, 0xff, 0xfd, 0xff, 0xfc}[k];
    assert_int_equal(wr_dxl_packet(p, sizeof p, 3, WR_DXL_WRITE, buf, 6), 7 + 1 + 6 + 2);
}

static void status_through_noise_cuts_and_bad_crcs(void **state)
{
    uint8_t buf[256], pkt[64];
    wr_dxl_status st;
    size_t n = 0, m, used;
    (void)state;
    /* noise, a status (the manual's ping answer), a bad-CRC copy of it, then the status cut short */
    buf[n++] = 0x00;
    buf[n++] = 0xff;
    hex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D", pkt, &m);
    memcpy(buf + n, pkt, m);
    n += m;
    memcpy(buf + n, pkt, m);
    buf[n + m - 1] ^= 1;
    n += m;
    memcpy(buf + n, pkt, 9);
    n += 9;
    assert_int_equal(wr_dxl_parse_status(buf, n, &st, &used), 1);
    assert_int_equal(used, 2 + m);
    assert_int_equal(st.id, 1);
    assert_int_equal(st.n, 3);
    assert_int_equal(st.data[0] | st.data[1] << 8, 1030); /* model number */
    assert_int_equal(wr_dxl_parse_status(buf + used, n - used, &st, &m), -1);
    n -= used + m;
    memmove(buf, buf + used + m, n);
    /* the rest of the bad copy holds no header; then the cut one: not complete yet, its header kept */
    assert_int_equal(wr_dxl_parse_status(buf, n, &st, &used), 0);
    assert_int_equal(n - used, 9);
    assert_int_equal(buf[used], 0xff);
    assert_int_equal(buf[used + 2], 0xfd);
    /* an instruction packet (not a status) is skipped as bad */
    m = wr_dxl_read(pkt, sizeof pkt, 1, 132, 4);
    assert_int_equal(wr_dxl_parse_status(pkt, m, &st, &used), -1);
}

static void goals_and_velocities_in_the_servos_units(void **state)
{
    wr_channel_cfg ch;
    (void)state;
    memset(&ch, 0, sizeof ch);
    ch.dxl_zero = 2048;
    ch.dxl_direction = 1;
    assert_int_equal(wr_dxl_goal(&ch, 0, 4096), 2048);
    assert_int_equal(wr_dxl_goal(&ch, 90, 4096), 3072);
    assert_int_equal(wr_dxl_goal(&ch, -45, 4096), 1536);
    assert_int_equal(wr_dxl_goal(&ch, 400, 4096), 4095); /* clamped to the turn */
    ch.dxl_direction = -1;
    assert_int_equal(wr_dxl_goal(&ch, 90, 4096), 1024);
    assert_int_equal(wr_dxl_goal(&ch, 360, 4096), 0);
    /* 360 deg/s = 60 rpm = 262 x 0.229 rpm; never 0 (unlimited) */
    assert_int_equal(wr_dxl_profile_velocity(360, 0.229), 262);
    assert_int_equal(wr_dxl_profile_velocity(0.1, 0.229), 1);
    assert_int_equal(wr_dxl_i32((const uint8_t[]){0xfe, 0xff, 0xff, 0xff}), -2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_manuals_examples),
        cmocka_unit_test(stuffing_both_ways),
        cmocka_unit_test(status_through_noise_cuts_and_bad_crcs),
        cmocka_unit_test(goals_and_velocities_in_the_servos_units),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

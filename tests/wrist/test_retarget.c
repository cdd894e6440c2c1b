/* test_retarget.c - weighted sums, gain and offset, clamps, the speed
 * limit, holds, and the ramps at start, on re-enable and after a hold. */
#include "wrist_test.h"

#include "wrist/retarget.h"

static wr_channel_cfg one(double max_speed)
{
    wr_channel_cfg c;
    memset(&c, 0, sizeof c);
    snprintf(c.name, sizeof c.name, "index");
    c.nterms = 2;
    c.joint[0] = 4; /* index_mcp_flex */
    c.weight[0] = 0.5;
    c.joint[1] = 6; /* index_pip_flex */
    c.weight[1] = 0.5;
    c.gain = 2;
    c.offset = 10;
    c.min = 0;
    c.max = 150;
    c.neutral = 20;
    c.safe = 5;
    c.max_speed = max_speed;
    c.min_cutoff = 0; /* no filter: exact arithmetic below */
    c.can_slot = 0;
    c.maestro_channel = -1;
    return c;
}

static void pose_with(double mcp, double pip, double *p)
{
    int k;
    for (k = 0; k < 20; k++)
        p[k] = 0;
    p[4] = mcp;
    p[6] = pip;
}

static void weighted_sum_gain_offset_and_clamp(void **state)
{
    wr_channel_cfg c = one(1e4);
    wr_retarget r;
    double p[20];
    (void)state;
    wr_retarget_init(&r, &c, 1, 1e4, 1.0);
    pose_with(30, 50, p);
    wr_retarget_step(&r, 0.0, p, 1);
    wr_retarget_step(&r, 0.1, p, 1);
    assert_near(wr_retarget_out(&r, 0), 2 * (0.5 * 30 + 0.5 * 50) + 10, 1e-9); /* 90 */
    pose_with(90, 110, p);                                                     /* 210: clamped */
    wr_retarget_step(&r, 0.2, p, 1);
    assert_near(wr_retarget_out(&r, 0), 150, 1e-9);
    pose_with(-50, -50, p); /* -90: clamped */
    wr_retarget_step(&r, 0.3, p, 1);
    assert_near(wr_retarget_out(&r, 0), 0, 1e-9);
}

static void speed_limit_and_start_ramp(void **state)
{
    wr_channel_cfg c = one(100); /* deg/s */
    wr_retarget r;
    double p[20];
    int k;
    (void)state;
    wr_retarget_init(&r, &c, 1, 30, 1.0); /* ramps at 30 deg/s */
    assert_near(wr_retarget_out(&r, 0), 20, 0); /* starts at neutral */
    pose_with(60, 60, p);                       /* target 130 */
    wr_retarget_step(&r, 0.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 20, 1e-9); /* no time has passed */
    for (k = 1; k <= 10; k++)
        wr_retarget_step(&r, k / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 20 + 30 * 10 / 30.0, 1e-9); /* 1 deg per frame */
    for (; k <= 200; k++)
        wr_retarget_step(&r, k / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 130, 1e-9); /* caught up: ramp over */
    pose_with(0, 0, p);                             /* target 10 */
    wr_retarget_step(&r, k++ / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 130 - 100 / 30.0, 1e-9); /* now max_speed */
}

static void release_holds_and_reenable_ramps(void **state)
{
    wr_channel_cfg c = one(300);
    wr_retarget r;
    double p[20], held;
    int k = 0;
    (void)state;
    wr_retarget_init(&r, &c, 1, 30, 10.0);
    pose_with(20, 20, p); /* target 50 */
    for (; k < 300; k++)
        wr_retarget_step(&r, k / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 50, 1e-9);
    pose_with(60, 60, p); /* target 130, deadman released: hold */
    for (; k < 330; k++)
        wr_retarget_step(&r, k / 30.0, p, 0);
    held = wr_retarget_out(&r, 0);
    assert_near(held, 50, 1e-9);
    wr_retarget_step(&r, k++ / 30.0, p, 1); /* pressed again: ramp speed, not 300 deg/s */
    assert_near(wr_retarget_out(&r, 0), 50 + 1, 1e-9);
    wr_retarget_step(&r, k++ / 30.0, NULL, 1); /* no pose: hold */
    assert_near(wr_retarget_out(&r, 0), 51, 1e-9);
}

static void long_hold_ramps_short_hold_does_not(void **state)
{
    wr_channel_cfg c = one(300);
    wr_retarget r;
    double p[20];
    int k = 0;
    (void)state;
    wr_retarget_init(&r, &c, 1, 30, 0.5);
    pose_with(20, 20, p);
    for (; k < 300; k++)
        wr_retarget_step(&r, k / 30.0, p, 1);
    for (; k < 305; k++) /* 5 frames (0.17 s) without a pose */
        wr_retarget_step(&r, k / 30.0, NULL, 1);
    pose_with(60, 60, p);
    wr_retarget_step(&r, k++ / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 50 + 10, 1e-9); /* full speed: 300 / 30 */
    for (; k < 340; k++) /* 1 s without a pose */
        wr_retarget_step(&r, k / 30.0, NULL, 1);
    pose_with(0, 0, p);
    wr_retarget_step(&r, k++ / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 60 - 1, 1e-9); /* ramp speed */
}

static void stall_is_bounded_and_safe_pose_reached(void **state)
{
    wr_channel_cfg c = one(100);
    wr_retarget r;
    double p[20], t = 0;
    int k;
    (void)state;
    wr_retarget_init(&r, &c, 1, 1e4, 10);
    pose_with(0, 0, p); /* target 10 */
    for (k = 0; k < 100; k++)
        wr_retarget_step(&r, t += 1 / 30.0, p, 1);
    assert_near(wr_retarget_out(&r, 0), 10, 1e-9);
    pose_with(60, 60, p);
    wr_retarget_step(&r, t += 5.0, p, 1); /* a 5 s gap counts as 0.1 s */
    assert_near(wr_retarget_out(&r, 0), 20, 1e-9);
    for (k = 0; k < 7; k++) { /* to safe (5) at max_speed: 2 deg per 20 ms step */
        assert_int_equal(wr_retarget_to_safe(&r, t += 0.02), 0);
        assert_near(wr_retarget_out(&r, 0), 20 - 2 * (k + 1), 1e-9);
    }
    assert_int_equal(wr_retarget_to_safe(&r, t += 0.02), 1);
    assert_near(wr_retarget_out(&r, 0), 5, 1e-9);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(weighted_sum_gain_offset_and_clamp),
        cmocka_unit_test(speed_limit_and_start_ramp),
        cmocka_unit_test(release_holds_and_reenable_ramps),
        cmocka_unit_test(long_hold_ramps_short_hold_does_not),
        cmocka_unit_test(stall_is_bounded_and_safe_pose_reached),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

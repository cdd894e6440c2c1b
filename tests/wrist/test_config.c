/* test_config.c - the INI configuration: the example configs load, every
 * key lands where it should, and each kind of mistake is refused with the
 * file and line named. */
#include "wrist_test.h"

#include "wrist/config.h"

#include "db_util.h"

static void examples_load(void **state)
{
    static wr_config c;
    (void)state;
    assert_int_equal(wr_config_load(&c, "board/inmoov-maestro.ini"), 0);
    assert_int_equal(c.nch, 6);
    assert_true(c.maestro.enabled);
    assert_false(c.can.enabled);
    assert_int_equal(c.maestro.serial_timeout_ms, 500);
    assert_string_equal(c.ch[4].name, "ring");
    assert_near(c.ch[4].us_min, 2000, 0);
    assert_int_equal(c.ch[2].nterms, 3);
    assert_int_equal(wr_config_load(&c, "board/can-hand-16.ini"), 0);
    assert_int_equal(c.nch, 16);
    assert_true(c.can.enabled);
    assert_int_equal(c.can.base_id, 0x300);
    assert_string_equal(c.gpio.deadman, "17");
    assert_int_equal(c.ch[15].can_slot, 15);
    /* [pose]: the file's blend, and where it is silent the median estimate */
    assert_int_equal(c.pose.params.k, 256);
    assert_int_equal(c.pose.params.blend, HP_POSE_MEDIAN);
    assert_int_equal(c.pose.params.paper, 0);
    /* the robot hands': their joints wait for the database (wr_config_use_robot) */
    assert_int_equal(wr_config_load(&c, "board/shadow-can.ini"), 0);
    assert_string_equal(c.robot.name, "shadow_hand_right");
    assert_int_equal(c.nch, 24);
    assert_string_equal(c.joints_text[23], "THJ1");
    assert_int_equal(wr_config_load(&c, "board/allegro-can.ini"), 0);
    assert_int_equal(wr_config_load(&c, "board/leap-json.ini"), 0);
    assert_true(c.json.enabled);
}

static void keys_land(void **state)
{
    static wr_config c;
    const char *p = tmp_file("keys.ini",
                             "# comment\n[camera]\ndevice = /dev/video7\nformat = grey\nwidth = 640\nheight = 360\n"
                             "fps = 60\nbuffers = 5\n[pose]\nblend = 4\nmin_margin = 0.02\nbinarize = 90\nparts = no\n"
                             "parts_mix = 100\nestimate = mean\npaper = yes\nbudget = 12345\n"
                             "[safety]\nwatchdog_ms = 150\n[can]\nenabled = on\ninterface = vcan0\nbase_id = 0x120\n"
                             "[gpio]\nenabled = yes\ndeadman_active = high\n"
                             "[channel a]\njoints = index_pip_flex * 0.5 + index_dip_flex*0.25\ngain = -1\n"
                             "min = -90\nmax = 0\nsafe = -10\nmax_speed = 90\n");
    (void)state;
    assert_int_equal(wr_config_load(&c, p), 0);
    assert_string_equal(c.camera.device, "/dev/video7");
    assert_int_equal(c.camera.format, HP_FORMAT_GREY);
    assert_int_equal(c.camera.width, 640);
    assert_int_equal(c.camera.fps, 60);
    assert_int_equal(c.camera.buffers, 5);
    assert_int_equal(c.pose.params.k, 4);
    assert_int_equal(c.pose.params.parts, 0);
    assert_int_equal(c.pose.params.parts_mix_q8, 100);
    assert_int_equal(c.pose.params.budget, 12345);
    assert_int_equal(c.pose.params.blend, HP_POSE_MEAN);
    assert_int_equal(c.pose.params.paper, 1);
    assert_string_equal(c.pose.binarize, "90");
    assert_int_equal(c.safety.watchdog_ms, 150);
    assert_string_equal(c.can.iface, "vcan0");
    assert_int_equal(c.can.base_id, 0x120);
    assert_int_equal(c.gpio.deadman_active_low, 0);
    assert_int_equal(c.nch, 1);
    assert_int_equal(c.ch[0].nterms, 2);
    assert_int_equal(c.ch[0].joint[0], 6);
    assert_near(c.ch[0].weight[0], 0.5, 0);
    assert_int_equal(c.ch[0].joint[1], 7);
    assert_near(c.ch[0].weight[1], 0.25, 0);
    assert_near(c.ch[0].gain, -1, 0);
    assert_near(c.ch[0].safe, -10, 0);
}

static void mistakes_name_the_line(void **state)
{
    static const struct {
        const char *text, *want;
    } cases[] = {
        {"[camera]\nwidth = 720\ncolour = yes\n", ":3: unknown key 'colour' in [camera]"},
        {"[camera]\nfps = 30\n[cameras]\nwidth = 720\n", ":3: unknown section [cameras]"},
        {"[camera]\n\nfps = 1000\n", ":3: fps wants an integer 1..240"},
        {"[camera]\nbuffers = 2\n", ":2: buffers wants an integer 3..32"},
        {"[camera]\nformat = rgb\n", ":2: format wants yuyv or grey"},
        {"[pose]\nblend = 0\n", ":2: blend wants an integer 1..256"},
        {"[pose]\nparts = sometimes\n", ":2: parts wants yes or no"},
        {"[pose]\nparts_mix = 257\n", ":2: parts_mix wants an integer 0..256"},
        {"[pose]\nbudget = -1\n", ":2: budget wants an integer 0..10000000"},
        {"[pose]\nestimate = mode\n", ":2: estimate wants median or mean, not 'mode'"},
        {"[can]\nbase_id = 0x7fc\n", ":2: base_id wants an integer"},
        {"[can]\nenabled = maybe\n", ":2: enabled wants yes or no"},
        {"[channel x]\njoints = index_pip\n", ":2: joints: 'index_pip' is not a list"},
        {"[channel x]\njoints = index_pip_flex*two\n", ":2: joints:"},
        {"[channel x]\njoints = index_pip_flex\nmin = 10\nmax = 5\n", ":1: channel 'x' wants min < max"},
        {"[channel x]\njoints = index_pip_flex\nneutral = 100\n", ":1: channel 'x' wants min <= neutral <= max"},
        {"[channel x]\nmax = 9\n", ":1: channel 'x' has no joints"},
        {"[channel x]\njoints = index_pip_flex\n[channel x]\njoints = index_dip_flex\n", ":3: a channel defined twice: [channel x]"},
        {"[channel x]\njoints=index_pip_flex\nmaestro_channel=1\n[channel y]\njoints=index_dip_flex\nmaestro_channel=1\n",
         ":4: channel 'y' uses a Maestro channel another channel uses"},
        {"[channel x]\njoints = index_pip_flex\nspeed = 3\n", ":3: unknown key 'speed' in a [channel] section"},
        {"[camera]\nthis is not ini\n", ":2: not a 'key = value' line"},
        {"[safety]\nwatchdog_ms = 20x\n", ":2: watchdog_ms wants an integer"},
    };
    static wr_config c;
    size_t k;
    (void)state;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const char *p = tmp_file("bad.ini", cases[k].text);
        if (wr_config_load(&c, p) != -1)
            fail_msg("case %zu: accepted", k);
        if (!strstr(c.err, cases[k].want) || strncmp(c.err, p, strlen(p)))
            fail_msg("case %zu: got '%s', want '%s'", k, c.err, cases[k].want);
    }
    assert_int_equal(wr_config_load(&c, "/nonexistent/x.ini"), -1);
    assert_non_null(strstr(c.err, "No such file"));
}

/* [robot] name: the channels' joints are the robot's, read once its
 * database is open; a robot the database has not, or a joint the robot
 * has not, is refused naming it; without [robot] a robot's joint name is
 * a mistake at its line. */
static void robot_channels_read_the_robots_joints(void **state)
{
    static wr_config c;
    static const uint8_t parts[3] = {0, 1, HP_ROBOT_WHOLE_HAND};
    tdb t = tdb_make(6, 31, 0);
    static const char good[] = "[robot]\nname = arm\n[channel a]\njoints = arm_j2*0.5 + arm_j0\n"
                               "[channel b]\njoints = arm_j1\n";
    static const char wrong[] = "[robot]\nname = arm\n[channel a]\njoints = arm_j0\n"
                                "[channel b]\n\njoints = index_pip_flex\n";
    (void)state;
    assert_int_equal(wr_config_load(&c, tmp_file("robot.ini", good)), 0);
    assert_string_equal(c.robot.name, "arm");
    assert_int_equal(wr_config_use_robot(&c, &t.db), -1); /* a database without robots */
    assert_non_null(strstr(c.err, "[robot] name = arm: the database has no such robot (it has: none"));
    tdb_add_robot(&t, "hand", 3, parts, NULL);
    tdb_add_robot(&t, "arm", 3, parts, NULL);
    assert_int_equal(wr_config_load(&c, tmp_file("robot.ini", good)), 0);
    assert_int_equal(wr_config_use_robot(&c, &t.db), 0);
    assert_int_equal(c.pose.params.robot, 1);
    assert_int_equal(c.ch[0].nterms, 2);
    assert_int_equal(c.ch[0].joint[0], 2);
    assert_near(c.ch[0].weight[0], 0.5, 0);
    assert_int_equal(c.ch[0].joint[1], 0);
    assert_int_equal(c.ch[1].joint[0], 1);
    assert_int_equal(wr_config_load(&c, tmp_file("robot-wrong.ini", wrong)), 0);
    assert_int_equal(wr_config_use_robot(&c, &t.db), -1);
    assert_non_null(strstr(c.err, "robot-wrong.ini:7: joints: 'index_pip_flex' is not a list of joint[*weight] "
                                  "with robot arm's joint names"));
    assert_int_equal(wr_config_load(&c, tmp_file("robot-none.ini", "[channel a]\njoints = arm_j0\n")), -1);
    assert_non_null(strstr(c.err, "robot-none.ini:2: joints: 'arm_j0' is not a list of joint[*weight] with the "
                                  "spec's joint names"));
    assert_int_equal(wr_config_load(&c, "board/can-hand-16.ini"), 0);
    assert_int_equal(wr_config_use_robot(&c, &t.db), 0); /* no [robot]: nothing to do */
    assert_int_equal(c.pose.params.robot, -1);
    tdb_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(examples_load),
        cmocka_unit_test(keys_land),
        cmocka_unit_test(mistakes_name_the_line),
        cmocka_unit_test(robot_channels_read_the_robots_joints),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

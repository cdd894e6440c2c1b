/* config.h - hp_wrist's INI configuration (parsed by inih), every key
 * checked: an unknown section or key, a malformed or out-of-range value
 * is an error naming the file and line. docs/hp_wrist.md lists the keys. */
#ifndef WR_CONFIG_H
#define WR_CONFIG_H

#include <stdint.h>

#include "handpose.h"
#include "retarget.h"

typedef struct {
    char device[128];
    int width, height, fps, buffers, timeout_ms;
    hp_format format;                /* HP_FORMAT_YUYV or HP_FORMAT_GREY */
    char profile[256];               /* an operator profile (docs/calibration.md); "" = none */
    int left;                        /* handedness = left: the camera is on a left hand */
} wr_camera_cfg;

typedef struct {
    char db[256];
    char binarize[16];               /* auto, skin, otsu or a threshold 0..255 (binarize_spec.h) */
    hp_pose_params params;           /* hp_pose_estimate's: blend (k), estimate, parts, parts_mix, paper;
                                        the product's (hp_pose_params_default) where the file is silent */
    double min_margin;               /* E2 - E1 < min_margin * max(E1, 1): low confidence; 0 off */
} wr_pose_cfg;

typedef struct {
    int watchdog_ms, exit_ramp_ms;
    double ramp_speed, hold_ramp_s;
} wr_safety_cfg;

typedef struct {
    int enabled;
    char iface[16];
    uint32_t base_id;                /* standard 11-bit ids base_id .. base_id + 8 */
} wr_can_cfg;

typedef struct {
    int enabled;
    int serial_timeout_ms;           /* 0: leave the device's setting alone */
} wr_maestro_cfg;

/* [dynamixel]: servos on one Protocol 2.0 bus (dynamixel.h) */
typedef struct {
    int enabled;
    char device[128];                /* the USB serial adapter, e.g. /dev/ttyUSB0 */
    int baud;                        /* 57600 .. 4000000 (the servos' Baud Rate register) */
    double read_hz;                  /* Sync Read of position, temperature, errors: times a second; 0 never */
    int timeout_ms;                  /* a servo that has not answered a read by then is missing */
    int hold;                        /* deadman released, exit: 0 torque off, 1 hold the last goal */
    double units_per_turn;           /* position units in a turn (4096 on the X series) */
    double velocity_unit_rpm;        /* Profile Velocity's unit (0.229 rpm on the X series) */
} wr_dynamixel_cfg;

typedef struct {
    int enabled;
    char target[128];                /* "-" (stdout) or host:port (UDP) */
    int silhouette;                  /* each line carries the 64x64 silhouette (base64 of its rows) */
} wr_json_cfg;

typedef struct {
    int enabled;
    char chip[64];
    char deadman[64], led[64];       /* line name or offset; "" = none */
    int deadman_active_low, led_active_low, debounce_ms;
} wr_gpio_cfg;

typedef struct {
    char name[HP_ROBOT_NAME_LEN];    /* a robot section of the database; "" = the human joints */
} wr_robot_cfg;

typedef struct {
    wr_camera_cfg camera;
    wr_pose_cfg pose;
    wr_safety_cfg safety;
    wr_can_cfg can;
    wr_maestro_cfg maestro;
    wr_dynamixel_cfg dynamixel;
    wr_json_cfg json;
    wr_gpio_cfg gpio;
    wr_robot_cfg robot;
    int nch;
    wr_channel_cfg ch[WR_MAX_CHANNELS];
    char joints_text[WR_MAX_CHANNELS][512]; /* each channel's joints, resolved once the names are known */
    int joints_line[WR_MAX_CHANNELS];
    char path[256];                  /* the file loaded */
    char err[1024];                  /* "file:line: what" after a failed load */
} wr_config;

/* Defaults: camera /dev/video0 YUYV 720x480 at 30 fps with 4 buffers, no
 * outputs, no GPIO, no channels. */
void wr_config_default(wr_config *c);

/* Defaults, then the file. 0, or -1 with c->err set. With [robot], the
 * channels' joints wait for wr_config_use_robot. */
int wr_config_load(wr_config *c, const char *path);

/* Parse a joint list "name[*weight], ..." into ch (for tools and tests). */
int wr_config_parse_joints(wr_channel_cfg *ch, const char *text);

/* The same against n other joint names (a robot's). */
int wr_config_parse_joint_names(wr_channel_cfg *ch, const char *text, const char *const *names, int n);

/* With [robot] name: find that robot in db (c->pose.params.robot) and read
 * every channel's joints as its joint names. 0 (also without [robot]), or
 * -1 with c->err set. */
int wr_config_use_robot(wr_config *c, const hp_db *db);

#endif

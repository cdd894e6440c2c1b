/* config.c - see config.h. inih reads the file (ini_file.h: every error
 * with its line number). */
#define _POSIX_C_SOURCE 200809L
#include "config.h"
#include "../binarize_spec.h"
#include "../ini_file.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    wr_config *c;
    ini_file ini;                    /* the file, its line, the first error */
    char section[80];                /* the section of the last key */
    int ch_line[WR_MAX_CHANNELS];    /* where each channel section began */
} parse_t;

void wr_config_default(wr_config *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->camera.device, sizeof c->camera.device, "/dev/video0");
    c->camera.width = HP_SPEC_WIDTH;
    c->camera.height = HP_SPEC_HEIGHT;
    c->camera.fps = 30;
    c->camera.buffers = 4;
    c->camera.timeout_ms = 1000;
    c->camera.format = HP_FORMAT_YUYV;
    c->pose.db[0] = '\0'; /* the default database (hp_wrist.c) */
    snprintf(c->pose.binarize, sizeof c->pose.binarize, "auto");
    hp_pose_params_default(&c->pose.params);
    c->pose.min_margin = 0;
    c->safety.watchdog_ms = 200;
    c->safety.exit_ramp_ms = 1000;
    c->safety.ramp_speed = 45;
    c->safety.hold_ramp_s = 0.5;
    snprintf(c->can.iface, sizeof c->can.iface, "can0");
    c->can.base_id = 0x300;
    c->maestro.serial_timeout_ms = 500;
    snprintf(c->dynamixel.device, sizeof c->dynamixel.device, "/dev/ttyUSB0");
    c->dynamixel.baud = 4000000;
    c->dynamixel.read_hz = 10;
    c->dynamixel.timeout_ms = 50;
    c->dynamixel.units_per_turn = 4096;
    c->dynamixel.velocity_unit_rpm = 0.229;
    snprintf(c->json.target, sizeof c->json.target, "-");
    snprintf(c->gpio.chip, sizeof c->gpio.chip, "gpiochip0");
    c->gpio.deadman_active_low = 1;
    c->gpio.debounce_ms = 20;
}

static int get_level(parse_t *p, const char *name, const char *v, int *active_low)
{
    if (!strcmp(v, "low"))
        *active_low = 1;
    else if (!strcmp(v, "high"))
        *active_low = 0;
    else
        return ini_bad(&p->ini, "%s wants low or high, not '%s'", name, v);
    return 1;
}

int wr_config_parse_joints(wr_channel_cfg *ch, const char *text)
{
    return wr_config_parse_joint_names(ch, text, hp_joint_names, HP_JOINTS);
}

int wr_config_parse_joint_names(wr_channel_cfg *ch, const char *text, const char *const *names, int n)
{
    char buf[1024], *tok, *save = NULL;
    if (strlen(text) >= sizeof buf)
        return -1;
    strcpy(buf, text);
    ch->nterms = 0;
    for (tok = strtok_r(buf, ",+", &save); tok; tok = strtok_r(NULL, ",+", &save)) {
        char *star, *end, *name = tok;
        double w = 1;
        int j;
        while (isspace((unsigned char)*name))
            name++;
        if ((star = strchr(name, '*'))) {
            *star = 0;
            errno = 0;
            w = strtod(star + 1, &end);
            while (isspace((unsigned char)*end))
                end++;
            if (end == star + 1 || *end || errno || !isfinite(w))
                return -1;
        }
        end = name + strlen(name);
        while (end > name && isspace((unsigned char)end[-1]))
            *--end = 0;
        for (j = 0; j < n && strcmp(name, names[j]); j++)
            ;
        if (j == n || ch->nterms == WR_MAX_TERMS)
            return -1;
        ch->joint[ch->nterms] = j;
        ch->weight[ch->nterms++] = w;
    }
    return ch->nterms ? 0 : -1;
}

static int channel_key(parse_t *p, wr_channel_cfg *ch, const char *n, const char *v)
{
    if (!strcmp(n, "joints")) { /* read once the names are known: the spec's, or [robot]'s */
        int k = (int)(ch - p->c->ch);
        p->c->joints_line[k] = p->ini.line;
        return ini_str(&p->ini, n, v, p->c->joints_text[k], sizeof p->c->joints_text[k]);
    }
    if (!strcmp(n, "gain")) return ini_num(&p->ini, n, v, -100, 100, &ch->gain);
    if (!strcmp(n, "offset")) return ini_num(&p->ini, n, v, -3600, 3600, &ch->offset);
    if (!strcmp(n, "min")) return ini_num(&p->ini, n, v, -3600, 3600, &ch->min);
    if (!strcmp(n, "max")) return ini_num(&p->ini, n, v, -3600, 3600, &ch->max);
    if (!strcmp(n, "neutral")) return ini_num(&p->ini, n, v, -3600, 3600, &ch->neutral);
    if (!strcmp(n, "safe")) return ini_num(&p->ini, n, v, -3600, 3600, &ch->safe);
    if (!strcmp(n, "max_speed")) return ini_num(&p->ini, n, v, 0.1, 10000, &ch->max_speed);
    if (!strcmp(n, "min_cutoff")) return ini_num(&p->ini, n, v, 0, 1000, &ch->min_cutoff);
    if (!strcmp(n, "beta")) return ini_num(&p->ini, n, v, 0, 1000, &ch->beta);
    if (!strcmp(n, "d_cutoff")) return ini_num(&p->ini, n, v, 0.001, 1000, &ch->d_cutoff);
    if (!strcmp(n, "can_slot")) return ini_int(&p->ini, n, v, -1, WR_MAX_CHANNELS - 1, &ch->can_slot);
    if (!strcmp(n, "maestro_channel")) return ini_int(&p->ini, n, v, -1, 23, &ch->maestro_channel);
    if (!strcmp(n, "us_min")) return ini_num(&p->ini, n, v, 64, 4000, &ch->us_min);
    if (!strcmp(n, "us_max")) return ini_num(&p->ini, n, v, 64, 4000, &ch->us_max);
    if (!strcmp(n, "dynamixel_id")) return ini_int(&p->ini, n, v, -1, 252, &ch->dxl_id);
    if (!strcmp(n, "dynamixel_zero")) return ini_num(&p->ini, n, v, -1e6, 1e6, &ch->dxl_zero);
    if (!strcmp(n, "dynamixel_direction")) {
        if (strcmp(v, "1") && strcmp(v, "+1") && strcmp(v, "-1"))
            return ini_bad(&p->ini, "dynamixel_direction wants 1 or -1, not '%s'", v);
        ch->dxl_direction = v[0] == '-' ? -1 : 1;
        return 1;
    }
    return ini_bad(&p->ini, "unknown key '%s' in a [channel] section", n);
}

static void channel_default(wr_channel_cfg *ch, const char *name, int slot)
{
    memset(ch, 0, sizeof *ch);
    snprintf(ch->name, sizeof ch->name, "%s", name);
    ch->gain = 1;
    ch->min = 0;
    ch->max = 90;
    ch->max_speed = 360; /* a brisk finger tap; docs/hp_wrist.md "Commands against the truth" */
    ch->min_cutoff = 1.0;
    ch->beta = 0.02;
    ch->d_cutoff = 1.0;
    ch->can_slot = slot;
    ch->maestro_channel = -1;
    ch->us_min = 1000;
    ch->us_max = 2000;
    ch->dxl_id = -1;
    ch->dxl_zero = 2048; /* the X series' middle: the LEAP hand's flat pose */
    ch->dxl_direction = 1;
}

/* A [channel NAME] section begins: NULL, or what is wrong with it. */
static const char *channel_start(wr_config *c, const char *s, int line, int *ch_line)
{
    const char *name = s + 8;
    int k;
    if (strncmp(s, "channel ", 8))
        return NULL;
    if (c->nch == WR_MAX_CHANNELS)
        return "more than 32 channels";
    if (!*name || strlen(name) >= sizeof c->ch[0].name)
        return "a channel wants a name of 1 to 31 characters";
    for (k = 0; k < c->nch; k++)
        if (!strcmp(c->ch[k].name, name))
            return "a channel defined twice";
    channel_default(&c->ch[c->nch], name, c->nch);
    ch_line[c->nch++] = line;
    return NULL;
}

/* A [pose] key: 1, 0 (reported), or -1 for a key [pose] does not have. */
static int pose_key(parse_t *p, wr_pose_cfg *c, const char *n, const char *v)
{
    if (!strcmp(n, "db")) return ini_str(&p->ini, n, v, c->db, sizeof c->db);
    if (!strcmp(n, "blend")) return ini_int(&p->ini, n, v, 1, HP_SEARCH_MAX_K, &c->params.k);
    if (!strcmp(n, "paper")) return ini_bool(&p->ini, n, v, &c->params.paper);
    if (!strcmp(n, "parts")) {
        if (!strcmp(v, "auto")) {
            c->params.parts = -1;
            return 1;
        }
        return ini_bool(&p->ini, n, v, &c->params.parts);
    }
    if (!strcmp(n, "estimate")) {
        if (!strcmp(v, "median"))
            c->params.blend = HP_POSE_MEDIAN;
        else if (!strcmp(v, "mean"))
            c->params.blend = HP_POSE_MEAN;
        else
            return ini_bad(&p->ini, "estimate wants median or mean, not '%s'", v);
        return 1;
    }
    if (!strcmp(n, "parts_mix")) {
        int mix;
        if (!ini_int(&p->ini, n, v, 0, 256, &mix))
            return 0;
        c->params.parts_mix_q8 = (uint32_t)mix;
        return 1;
    }
    if (!strcmp(n, "min_margin")) return ini_num(&p->ini, n, v, 0, 10, &c->min_margin);
    if (!strcmp(n, "budget")) {
        int b;
        if (!ini_int(&p->ini, n, v, 0, 10000000, &b))
            return 0;
        c->params.budget = (uint32_t)b;
        return 1;
    }
    if (!strcmp(n, "binarize")) {
        hp_binarize_params b;
        if (binarize_spec_parse(v, &b))
            return ini_bad(&p->ini, "binarize wants " BINARIZE_SPEC_HELP ", not '%s'", v);
        return ini_str(&p->ini, n, v, c->binarize, sizeof c->binarize);
    }
    return -1;
}

static int handler(void *user, const char *s, const char *n, const char *v)
{
    parse_t *p = (parse_t *)user;
    wr_config *c = p->c;
    /* the first key of a section (a repeated one too: the reader saw its
     * line; another name: inih did, whatever the reader made of the line) */
    if (p->ini.new_section || strlen(s) >= sizeof p->section || strcmp(s, p->section)) {
        const char *why;
        p->ini.new_section = 0;
        snprintf(p->section, sizeof p->section, "%s", s);
        if ((why = channel_start(c, s, p->ini.section_line, p->ch_line))) {
            int key_line = p->ini.line;
            p->ini.line = p->ini.section_line; /* a section's error names its line */
            ini_bad(&p->ini, "%s: [%s]", why, s);
            p->ini.line = key_line;
            return 0;
        }
    }
    if (!strcmp(s, "camera")) {
        if (!strcmp(n, "device")) return ini_str(&p->ini, n, v, c->camera.device, sizeof c->camera.device);
        if (!strcmp(n, "profile")) return ini_str(&p->ini, n, v, c->camera.profile, sizeof c->camera.profile);
        if (!strcmp(n, "handedness")) {
            if (strcmp(v, "left") && strcmp(v, "right"))
                return ini_bad(&p->ini, "handedness wants left or right, not '%s'", v);
            c->camera.left = !strcmp(v, "left");
            return 1;
        }
        if (!strcmp(n, "width")) return ini_int(&p->ini, n, v, 16, HP_CONFIG_MAX_WIDTH, &c->camera.width);
        if (!strcmp(n, "height")) return ini_int(&p->ini, n, v, 16, HP_CONFIG_MAX_HEIGHT, &c->camera.height);
        if (!strcmp(n, "fps")) return ini_int(&p->ini, n, v, 1, 240, &c->camera.fps);
        if (!strcmp(n, "buffers")) return ini_int(&p->ini, n, v, 3, 32, &c->camera.buffers);
        if (!strcmp(n, "timeout_ms")) return ini_int(&p->ini, n, v, 10, 60000, &c->camera.timeout_ms);
        if (!strcmp(n, "format")) {
            if (!strcmp(v, "yuyv"))
                c->camera.format = HP_FORMAT_YUYV;
            else if (!strcmp(v, "grey"))
                c->camera.format = HP_FORMAT_GREY;
            else
                return ini_bad(&p->ini, "format wants yuyv or grey, not '%s'", v);
            return 1;
        }
    } else if (!strcmp(s, "pose")) {
        int r = pose_key(p, &c->pose, n, v);
        if (r >= 0)
            return r;
    } else if (!strcmp(s, "safety")) {
        if (!strcmp(n, "watchdog_ms")) return ini_int(&p->ini, n, v, 20, 10000, &c->safety.watchdog_ms);
        if (!strcmp(n, "exit_ramp_ms")) return ini_int(&p->ini, n, v, 0, 10000, &c->safety.exit_ramp_ms);
        if (!strcmp(n, "ramp_speed")) return ini_num(&p->ini, n, v, 0.1, 10000, &c->safety.ramp_speed);
        if (!strcmp(n, "hold_ramp_s")) return ini_num(&p->ini, n, v, 0, 3600, &c->safety.hold_ramp_s);
    } else if (!strcmp(s, "can")) {
        if (!strcmp(n, "enabled")) return ini_bool(&p->ini, n, v, &c->can.enabled);
        if (!strcmp(n, "interface")) return ini_str(&p->ini, n, v, c->can.iface, sizeof c->can.iface);
        if (!strcmp(n, "base_id")) {
            int id;
            if (!ini_int(&p->ini, n, v, 0, 0x7ff - 8, &id))
                return 0;
            c->can.base_id = (uint32_t)id;
            return 1;
        }
    } else if (!strcmp(s, "maestro")) {
        if (!strcmp(n, "enabled")) return ini_bool(&p->ini, n, v, &c->maestro.enabled);
        if (!strcmp(n, "serial_timeout_ms")) return ini_int(&p->ini, n, v, 0, 655350, &c->maestro.serial_timeout_ms);
    } else if (!strcmp(s, "dynamixel")) {
        wr_dynamixel_cfg *d = &c->dynamixel;
        if (!strcmp(n, "enabled")) return ini_bool(&p->ini, n, v, &d->enabled);
        if (!strcmp(n, "device")) return ini_str(&p->ini, n, v, d->device, sizeof d->device);
        if (!strcmp(n, "baud")) {
            static const int ok[] = {57600, 115200, 1000000, 2000000, 3000000, 4000000};
            int b, k;
            if (!ini_int(&p->ini, n, v, 1, 4000000, &b))
                return 0;
            for (k = 0; k < (int)(sizeof ok / sizeof ok[0]) && ok[k] != b; k++)
                ;
            if (k == (int)(sizeof ok / sizeof ok[0]))
                return ini_bad(&p->ini, "baud wants 57600, 115200, 1000000, 2000000, 3000000 or 4000000, not '%s'", v);
            d->baud = b;
            return 1;
        }
        if (!strcmp(n, "read_hz")) return ini_num(&p->ini, n, v, 0, 100, &d->read_hz);
        if (!strcmp(n, "timeout_ms")) return ini_int(&p->ini, n, v, 1, 1000, &d->timeout_ms);
        if (!strcmp(n, "release")) {
            if (strcmp(v, "off") && strcmp(v, "hold"))
                return ini_bad(&p->ini, "release wants off or hold, not '%s'", v);
            d->hold = !strcmp(v, "hold");
            return 1;
        }
        if (!strcmp(n, "units_per_turn")) return ini_num(&p->ini, n, v, 16, 1 << 20, &d->units_per_turn);
        if (!strcmp(n, "velocity_unit_rpm")) return ini_num(&p->ini, n, v, 0.001, 100, &d->velocity_unit_rpm);
    } else if (!strcmp(s, "json")) {
        if (!strcmp(n, "enabled")) return ini_bool(&p->ini, n, v, &c->json.enabled);
        if (!strcmp(n, "target")) return ini_str(&p->ini, n, v, c->json.target, sizeof c->json.target);
        if (!strcmp(n, "silhouette")) return ini_bool(&p->ini, n, v, &c->json.silhouette);
    } else if (!strcmp(s, "robot")) {
        if (!strcmp(n, "name")) {
            if (!*v)
                return ini_bad(&p->ini, "name wants a robot section's name");
            return ini_str(&p->ini, n, v, c->robot.name, sizeof c->robot.name);
        }
    } else if (!strcmp(s, "gpio")) {
        if (!strcmp(n, "enabled")) return ini_bool(&p->ini, n, v, &c->gpio.enabled);
        if (!strcmp(n, "chip")) return ini_str(&p->ini, n, v, c->gpio.chip, sizeof c->gpio.chip);
        if (!strcmp(n, "deadman")) return ini_str(&p->ini, n, v, c->gpio.deadman, sizeof c->gpio.deadman);
        if (!strcmp(n, "deadman_active")) return get_level(p, n, v, &c->gpio.deadman_active_low);
        if (!strcmp(n, "debounce_ms")) return ini_int(&p->ini, n, v, 0, 1000, &c->gpio.debounce_ms);
        if (!strcmp(n, "led")) return ini_str(&p->ini, n, v, c->gpio.led, sizeof c->gpio.led);
        if (!strcmp(n, "led_active")) return get_level(p, n, v, &c->gpio.led_active_low);
    } else if (!strncmp(s, "channel ", 8)) {
        if (c->nch == 0) /* cannot happen: channel_start took it, or the key was refused */
            return ini_bad(&p->ini, "a key outside any channel in [%s]", s);
        return channel_key(p, &c->ch[c->nch - 1], n, v);
    } else {
        int r, key_line = p->ini.line;
        p->ini.line = p->ini.section_line;
        r = ini_bad(&p->ini, "unknown section [%s]", s);
        p->ini.line = key_line;
        return r;
    }
    return ini_bad(&p->ini, "unknown key '%s' in [%s]", n, s);
}

/* Every channel's joints against names[0..n) (what): 0, or -1 reported at
 * the joints line. */
static int resolve_joints(wr_config *c, const char *const *names, int n, const char *what)
{
    int k;
    for (k = 0; k < c->nch; k++) {
        if (!c->joints_text[k][0])
            continue; /* check_channels: has no joints */
        if (wr_config_parse_joint_names(&c->ch[k], c->joints_text[k], names, n) < 0) {
            snprintf(c->err, sizeof c->err, "%s:%d: joints: '%.128s' is not a list of joint[*weight] with %s",
                     c->path, c->joints_line[k], c->joints_text[k], what);
            return -1;
        }
    }
    return 0;
}

int wr_config_use_robot(wr_config *c, const hp_db *db)
{
    hp_robot r;
    char what[80];
    int k;
    if (!c->robot.name[0])
        return 0;
    if ((c->pose.params.robot = hp_db_find_robot(db, c->robot.name)) < 0) {
        int n = snprintf(c->err, sizeof c->err, "%s: [robot] name = %s: the database has no such robot (it has:",
                         c->path, c->robot.name);
        for (k = 0; k < (int)db->header.robot_count && n > 0 && (size_t)n < sizeof c->err; k++)
            if (hp_db_robot(db, k, &r) == HP_OK)
                n += snprintf(c->err + n, sizeof c->err - (size_t)n, " %s", r.name);
        if (n > 0 && (size_t)n < sizeof c->err)
            snprintf(c->err + n, sizeof c->err - (size_t)n, "%s; db_tools retarget adds one)",
                     db->header.robot_count ? "" : " none");
        c->pose.params.robot = -1;
        return -1;
    }
    hp_db_robot(db, c->pose.params.robot, &r);
    snprintf(what, sizeof what, "robot %s's joint names", r.name);
    return resolve_joints(c, r.joint_names, r.joints, what);
}

/* what cannot be checked key by key */
static int check_channels(parse_t *p)
{
    wr_config *c = p->c;
    int k, j;
    for (k = 0; k < c->nch; k++) {
        const wr_channel_cfg *ch = &c->ch[k];
        const char *why = NULL;
        p->ini.line = p->ch_line[k];
        if (!c->joints_text[k][0])
            why = "has no joints";
        else if (!(ch->min < ch->max))
            why = "wants min < max";
        else if (ch->neutral < ch->min || ch->neutral > ch->max)
            why = "wants min <= neutral <= max";
        else if (ch->safe < ch->min || ch->safe > ch->max)
            why = "wants min <= safe <= max";
        else if (ch->maestro_channel >= 0 && !(ch->us_min != ch->us_max))
            why = "wants us_min != us_max";
        for (j = 0; !why && j < k; j++) {
            if (ch->maestro_channel >= 0 && ch->maestro_channel == c->ch[j].maestro_channel)
                why = "uses a Maestro channel another channel uses";
            if (ch->can_slot >= 0 && ch->can_slot == c->ch[j].can_slot)
                why = "uses a CAN slot another channel uses";
            if (ch->dxl_id >= 0 && ch->dxl_id == c->ch[j].dxl_id)
                why = "uses a Dynamixel id another channel uses";
        }
        if (why) {
            ini_bad(&p->ini, "channel '%s' %s", ch->name, why);
            return -1;
        }
    }
    return 0;
}

int wr_config_load(wr_config *c, const char *path)
{
    parse_t p;
    wr_config_default(c);
    memset(&p, 0, sizeof p);
    p.c = c;
    snprintf(c->path, sizeof c->path, "%s", path);
    if (ini_file_read(&p.ini, path, c->err, sizeof c->err, handler, &p) < 0)
        return -1;
    if (check_channels(&p) < 0)
        return -1;
    /* the spec's joint names now; a robot's once its database is open */
    return c->robot.name[0] ? 0 : resolve_joints(c, hp_joint_names, HP_JOINTS, "the spec's joint names");
}

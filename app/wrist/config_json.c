/* config_json.c - the effective configuration as JSON (config_json.h). */
#include "config_json.h"

#include <math.h>

/* A JSON string (RFC 8259): quotes, backslashes and control characters
 * escaped; other bytes as they are (paths are the file's bytes). */
static void str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

static void key_str(FILE *f, const char *sep, const char *k, const char *v)
{
    fprintf(f, "%s\"%s\":", sep, k);
    str(f, v);
}

/* %.17g gives back the same double; JSON has no inf or nan (never in a
 * checked configuration, but say null rather than print what is no JSON). */
static void key_num(FILE *f, const char *sep, const char *k, double v)
{
    if (isfinite(v))
        fprintf(f, "%s\"%s\":%.17g", sep, k, v);
    else
        fprintf(f, "%s\"%s\":null", sep, k);
}

static void key_int(FILE *f, const char *sep, const char *k, long v)
{
    fprintf(f, "%s\"%s\":%ld", sep, k, v);
}

static void key_bool(FILE *f, const char *sep, const char *k, int v)
{
    fprintf(f, "%s\"%s\":%s", sep, k, v ? "true" : "false");
}

static void sections(const wr_config *c, FILE *f)
{
    const hp_pose_params *pp = &c->pose.params;
    fputs("\"camera\":{", f);
    key_str(f, "", "device", c->camera.device);
    key_int(f, ",", "width", c->camera.width);
    key_int(f, ",", "height", c->camera.height);
    key_int(f, ",", "fps", c->camera.fps);
    key_int(f, ",", "buffers", c->camera.buffers);
    key_int(f, ",", "timeout_ms", c->camera.timeout_ms);
    key_str(f, ",", "format", c->camera.format == HP_FORMAT_GREY ? "grey" : "yuyv");
    key_str(f, ",", "profile", c->camera.profile);
    key_str(f, ",", "handedness", c->camera.left ? "left" : "right");
    fputs("},\"pose\":{", f);
    key_str(f, "", "db", c->pose.db);
    key_str(f, ",", "binarize", c->pose.binarize);
    key_int(f, ",", "blend", pp->k);
    key_str(f, ",", "estimate", pp->blend == HP_POSE_MEAN ? "mean" : "median");
    key_str(f, ",", "parts", pp->parts < 0 ? "auto" : pp->parts ? "on" : "off");
    key_int(f, ",", "parts_mix", (long)pp->parts_mix_q8);
    key_bool(f, ",", "paper", pp->paper);
    key_num(f, ",", "min_margin", c->pose.min_margin);
    key_int(f, ",", "budget", (long)pp->budget);
    fputs("},\"safety\":{", f);
    key_int(f, "", "watchdog_ms", c->safety.watchdog_ms);
    key_int(f, ",", "exit_ramp_ms", c->safety.exit_ramp_ms);
    key_num(f, ",", "ramp_speed", c->safety.ramp_speed);
    key_num(f, ",", "hold_ramp_s", c->safety.hold_ramp_s);
    fputs("},\"can\":{", f);
    key_bool(f, "", "enabled", c->can.enabled);
    key_str(f, ",", "interface", c->can.iface);
    key_int(f, ",", "base_id", (long)c->can.base_id);
    fputs("},\"maestro\":{", f);
    key_bool(f, "", "enabled", c->maestro.enabled);
    key_int(f, ",", "serial_timeout_ms", c->maestro.serial_timeout_ms);
    fputs("},\"dynamixel\":{", f);
    key_bool(f, "", "enabled", c->dynamixel.enabled);
    key_str(f, ",", "device", c->dynamixel.device);
    key_int(f, ",", "baud", c->dynamixel.baud);
    key_num(f, ",", "read_hz", c->dynamixel.read_hz);
    key_int(f, ",", "timeout_ms", c->dynamixel.timeout_ms);
    key_str(f, ",", "release", c->dynamixel.hold ? "hold" : "off");
    key_num(f, ",", "units_per_turn", c->dynamixel.units_per_turn);
    key_num(f, ",", "velocity_unit_rpm", c->dynamixel.velocity_unit_rpm);
    fputs("},\"json\":{", f);
    key_bool(f, "", "enabled", c->json.enabled);
    key_str(f, ",", "target", c->json.target);
    key_bool(f, ",", "silhouette", c->json.silhouette);
    fputs("},\"gpio\":{", f);
    key_bool(f, "", "enabled", c->gpio.enabled);
    key_str(f, ",", "chip", c->gpio.chip);
    key_str(f, ",", "deadman", c->gpio.deadman);
    key_str(f, ",", "deadman_active", c->gpio.deadman_active_low ? "low" : "high");
    key_str(f, ",", "led", c->gpio.led);
    key_str(f, ",", "led_active", c->gpio.led_active_low ? "low" : "high");
    key_int(f, ",", "debounce_ms", c->gpio.debounce_ms);
    fputs("},\"robot\":{", f);
    key_str(f, "", "name", c->robot.name);
    fputs("}", f);
}

static void channel(const wr_config *c, int k, const char *const *names, int n, FILE *f)
{
    const wr_channel_cfg *ch = &c->ch[k];
    int t;
    fputs("{", f);
    key_str(f, "", "name", ch->name);
    key_str(f, ",", "joints_text", c->joints_text[k]);
    fputs(",\"joints\":[", f);
    for (t = 0; t < ch->nterms; t++) {
        fputs(t ? ",{" : "{", f);
        key_str(f, "", "joint", ch->joint[t] >= 0 && ch->joint[t] < n ? names[ch->joint[t]] : "");
        key_int(f, ",", "index", ch->joint[t]);
        key_num(f, ",", "weight", ch->weight[t]);
        fputs("}", f);
    }
    fputs("]", f);
    key_num(f, ",", "gain", ch->gain);
    key_num(f, ",", "offset", ch->offset);
    key_num(f, ",", "min", ch->min);
    key_num(f, ",", "max", ch->max);
    key_num(f, ",", "neutral", ch->neutral);
    key_num(f, ",", "safe", ch->safe);
    key_num(f, ",", "max_speed", ch->max_speed);
    key_num(f, ",", "min_cutoff", ch->min_cutoff);
    key_num(f, ",", "beta", ch->beta);
    key_num(f, ",", "d_cutoff", ch->d_cutoff);
    key_int(f, ",", "can_slot", ch->can_slot);
    key_int(f, ",", "maestro_channel", ch->maestro_channel);
    key_num(f, ",", "us_min", ch->us_min);
    key_num(f, ",", "us_max", ch->us_max);
    key_int(f, ",", "dynamixel_id", ch->dxl_id);
    key_num(f, ",", "dynamixel_zero", ch->dxl_zero);
    key_int(f, ",", "dynamixel_direction", ch->dxl_direction);
    fputs("}", f);
}

int wr_config_print_json(const wr_config *c, const char *const *names, int n, FILE *f)
{
    int k;
    fputs("{", f);
    key_str(f, "", "file", c->path);
    fputs(",", f);
    sections(c, f);
    fputs(",\"channels\":[", f);
    for (k = 0; k < c->nch; k++) {
        if (k)
            fputs(",", f);
        channel(c, k, names, n, f);
    }
    fputs("]}\n", f);
    return fflush(f) || ferror(f) ? -1 : 0;
}

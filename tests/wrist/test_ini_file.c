/* test_ini_file.c - the INI reading both readers share: values in range
 * or refused with "path:line: NAME wants ...", the first error kept, the
 * line of every key and section counted, a file that does not open or a
 * line that is no INI named. */
#include "wrist_test.h"

#include "ini_file.h"

typedef struct {
    ini_file *f;
    int n, b, keys, last_line, sections;
    double x;
    char s[8];
} seen_t;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    seen_t *s = (seen_t *)user;
    s->keys++;
    s->last_line = s->f->line;
    if (s->f->new_section) {
        s->sections++;
        s->f->new_section = 0;
    }
    (void)section;
    if (!strcmp(name, "n")) return ini_int(s->f, name, value, -5, 10, &s->n);
    if (!strcmp(name, "x")) return ini_num(s->f, name, value, 0, 1.5, &s->x);
    if (!strcmp(name, "b")) return ini_bool(s->f, name, value, &s->b);
    if (!strcmp(name, "s")) return ini_str(s->f, name, value, s->s, sizeof s->s);
    return ini_bad(s->f, "unknown key '%s'", name);
}

static const char *read_text(const char *text, seen_t *s, ini_file *f, char *err, size_t cap, int *rc)
{
    const char *path = tmp_file("ini_file.ini", text);
    memset(s, 0, sizeof *s);
    s->f = f;
    *rc = ini_file_read(f, path, err, cap, handler, s);
    return path;
}

static void values_in_range_are_read(void **state)
{
    seen_t s;
    ini_file f;
    char err[200];
    int rc;
    (void)state;
    read_text("; a comment\n[a]\nn = 0x0a\nx = 1.25\n\n[b]\nb = yes\ns = short\n", &s, &f, err, sizeof err, &rc);
    assert_int_equal(rc, 0);
    assert_string_equal(err, "");
    assert_int_equal(s.n, 10);
    assert_true(s.x == 1.25);
    assert_int_equal(s.b, 1);
    assert_string_equal(s.s, "short");
    assert_int_equal(s.keys, 4);
    assert_int_equal(s.last_line, 8);
    assert_int_equal(s.sections, 2);
    assert_int_equal(f.section_line, 6);
}

static void the_first_error_is_kept_with_its_line(void **state)
{
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"[a]\nn = 11\n", ":2: n wants an integer -5..10"},
        {"[a]\nn = 1x\n", ":2: n wants an integer -5..10"},
        {"[a]\n\nx = 2\n", ":3: x wants a number 0..1.5"},
        {"[a]\nx = nan\n", ":2: x wants a number 0..1.5"},
        {"[a]\nb = maybe\n", ":2: b wants yes or no, not 'maybe'"},
        {"[a]\ns = too long\n", ":2: s is too long"},
        {"[a]\nq = 1\nn = 99\n", ":2: unknown key 'q'"},
        {"[a]\nn = 1\nthis is no ini line\n", ":3: not a 'key = value' line or a [section]"},
    };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        seen_t s;
        ini_file f;
        char err[200];
        int rc;
        const char *path = read_text(bad[k].text, &s, &f, err, sizeof err, &rc);
        assert_int_equal(rc, -1);
        assert_int_equal(strncmp(err, path, strlen(path)), 0);
        assert_string_equal(err + strlen(path), bad[k].want);
    }
}

static void a_file_that_does_not_open_is_named(void **state)
{
    ini_file f;
    char err[200];
    seen_t s;
    (void)state;
    memset(&s, 0, sizeof s);
    s.f = &f;
    assert_int_equal(ini_file_read(&f, "/nonexistent/x.ini", err, sizeof err, handler, &s), -1);
    assert_string_equal(err, "/nonexistent/x.ini: No such file or directory");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(values_in_range_are_read),
        cmocka_unit_test(the_first_error_is_kept_with_its_line),
        cmocka_unit_test(a_file_that_does_not_open_is_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

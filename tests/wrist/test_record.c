/* test_record.c - the session log: records and events round-trip, replay
 * to CSV, a cut or damaged tail is found, reported and cut before
 * appending (events kept), a version 1 log is read and never appended to,
 * and a file that is not a log is never overwritten. */
#include "wrist_test.h"

#include <fcntl.h>
#include <sys/stat.h>

#include "wrist/record.h"

static wr_record sample(uint32_t i)
{
    wr_record r;
    int k;
    memset(&r, 0, sizeof r);
    r.t_capture_ns = 1000000000LL + (int64_t)i * 33333333;
    r.t_command_ns = r.t_capture_ns + 1500000;
    r.frame = i;
    r.status = (uint8_t)(i % 3);
    r.flags = (uint8_t)(i * 7);
    r.db_index = (int32_t)i * 11 - 1;
    r.e = 1000 + i;
    r.e_runner_up = 2000 + i;
    for (k = 0; k < 20; k++)
        r.pose[k] = (int16_t)(k * 100 - (int)i);
    r.nch = 3;
    r.cmd[0] = -9000;
    r.cmd[1] = (int16_t)i;
    r.cmd[2] = 32767;
    r.calibration = (uint8_t)(i % 5);
    for (k = 0; k < 20; k++)
        r.spread[k] = (uint16_t)(k * 50 + i);
    return r;
}

static void records_round_trip(void **state)
{
    uint8_t buf[512];
    wr_record a = sample(5), b;
    size_t n = wr_record_encode(&a, buf, sizeof buf);
    (void)state;
    assert_int_equal(n, 8 + 76 + 6 + 42 + 4);
    assert_int_equal(wr_record_decode(buf, n, &b), (long)n);
    assert_true(b.v2);
    assert_int_equal(b.calibration, 0);
    assert_memory_equal(b.spread, a.spread, sizeof a.spread);
    assert_true(b.t_capture_ns == a.t_capture_ns && b.t_command_ns == a.t_command_ns);
    assert_int_equal(b.frame, 5);
    assert_int_equal(b.db_index, a.db_index);
    assert_memory_equal(b.pose, a.pose, sizeof a.pose);
    assert_int_equal(b.nch, 3);
    assert_memory_equal(b.cmd, a.cmd, 6);
    assert_int_equal(wr_record_decode(buf, n - 1, &b), -1); /* cut */
    buf[20] ^= 1;
    assert_int_equal(wr_record_decode(buf, n, &b), -1); /* CRC */
    assert_int_equal(wr_record_encode(&a, buf, 50), 0);  /* too small */
}

static void events_round_trip(void **state)
{
    uint8_t buf[512];
    wr_event a, b;
    wr_record r;
    size_t n;
    (void)state;
    a.t_ns = 123456789012345LL;
    snprintf(a.text, sizeof a.text, "Dynamixel servo 5 (channel index) is not answering");
    n = wr_event_encode(&a, buf, sizeof buf);
    assert_int_equal(n, 8 + 8 + strlen(a.text) + 4);
    assert_int_equal(wr_event_decode(buf, n, &b), (long)n);
    assert_true(b.t_ns == a.t_ns);
    assert_string_equal(b.text, a.text);
    assert_int_equal(wr_record_decode(buf, n, &r), -1); /* an event is not a frame */
    buf[20] ^= 1;
    assert_int_equal(wr_event_decode(buf, n, &b), -1); /* CRC */
    memset(a.text, 'x', sizeof a.text - 1);           /* the longest text: cut at WR_EVENT_MAX */
    a.text[sizeof a.text - 1] = 0;
    n = wr_event_encode(&a, buf, sizeof buf);
    assert_int_equal(n, 8 + 8 + WR_EVENT_MAX + 4);
    assert_int_equal(wr_event_encode(&a, buf, 100), 0);
}

/* Events between the frames: replay skips them, appending keeps them. */
static void events_between_frames_are_kept(void **state)
{
    char path[128], err[256];
    wr_recorder r;
    wr_record rec;
    FILE *out = tmpfile();
    uint32_t i;
    (void)state;
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld_e.hplog", (long)getpid());
    unlink(path);
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), 0);
    for (i = 0; i < 6; i++) {
        rec = sample(i);
        assert_int_equal(wr_recorder_write(&r, &rec), 0);
        if (i % 2)
            assert_int_equal(wr_recorder_event(&r, "camera lost (no frames); reopening"), 0);
    }
    wr_recorder_close(&r);
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), 0); /* nothing cut: the events are valid */
    assert_int_equal(r.existing, 6);
    rec = sample(6);
    assert_int_equal(wr_recorder_write(&r, &rec), 0);
    wr_recorder_close(&r);
    assert_int_equal(wr_record_replay(path, out, NULL), 7);
    fclose(out);
    unlink(path);
}

/* A version 1 log (six frames hp_wrist wrote before version 2): read, never appended to. */
static void version_1_logs_are_read_not_appended(void **state)
{
    const char *v1 = "tests/wrist/session-v1.hplog";
    char err[256];
    wr_recorder r;
    struct stat before, after;
    FILE *out = tmpfile();
    (void)state;
    assert_int_equal(stat(v1, &before), 0);
    assert_int_equal(wr_record_replay(v1, out, NULL), 6);
    fclose(out);
    assert_int_equal(wr_recorder_open(&r, v1, err, sizeof err), -1);
    assert_non_null(strstr(err, "version 1"));
    assert_int_equal(stat(v1, &after), 0);
    assert_int_equal(after.st_size, before.st_size);
}

static long count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    long n = 0;
    int c;
    while (f && (c = fgetc(f)) != EOF)
        n += c == '\n';
    if (f)
        fclose(f);
    return n;
}

static void cut_tail_is_cut_and_appending_goes_on(void **state)
{
    char path[128], csv[140], err[256];
    wr_recorder r;
    wr_record rec;
    struct stat sb;
    FILE *out;
    uint32_t i;
    int fd;
    (void)state;
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld.hplog", (long)getpid());
    snprintf(csv, sizeof csv, "%s.csv", path);
    unlink(path);
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), 0);
    for (i = 0; i < 10; i++) {
        rec = sample(i);
        assert_int_equal(wr_recorder_write(&r, &rec), 0);
    }
    wr_recorder_close(&r);
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_size, WR_REC_HEADER_SIZE + 10 * 136);
    /* a power cut in the middle of record 11 */
    fd = open(path, O_WRONLY | O_APPEND);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "\x48\x48\x53\x52\x4c\x00\x00\x00garbage", 15), 15);
    close(fd);
    out = fopen(csv, "w");
    assert_int_equal(wr_record_replay(path, out, NULL), 10); /* the 10 good ones; the tail reported */
    fclose(out);
    assert_int_equal(count_lines(csv), 11);
    /* reopened: the tail goes, new records follow the old ones; the counts
     * say the old ones are on the disk, the new ones once a sync ran */
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), 0);
    {
        unsigned long records, on_disk;
        wr_recorder_counts(&r, &records, &on_disk);
        assert_int_equal(records, 10);
        assert_int_equal(on_disk, 10);
        for (i = 10; i < 15; i++) {
            rec = sample(i);
            assert_int_equal(wr_recorder_write(&r, &rec), 0);
        }
        wr_recorder_counts(&r, &records, &on_disk);
        assert_int_equal(records, 15);
        assert_true(on_disk >= 10 && on_disk <= 15);
        sleep(2); /* the once-a-second sync has run since */
        wr_recorder_counts(&r, &records, &on_disk);
        assert_int_equal(on_disk, 15);
    }
    wr_recorder_close(&r);
    out = fopen(csv, "w");
    assert_int_equal(wr_record_replay(path, out, NULL), 15);
    fclose(out);
    assert_int_equal(count_lines(csv), 16);
    unlink(path);
    unlink(csv);
}

static void replay_writes_the_csv(void **state)
{
    char path[128], err[256], line[2048];
    const char *names[3] = {"a", "b", NULL};
    wr_recorder r;
    wr_record rec = sample(3);
    FILE *out = tmpfile();
    (void)state;
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld_b.hplog", (long)getpid());
    unlink(path);
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), 0);
    assert_int_equal(wr_recorder_write(&r, &rec), 0);
    wr_recorder_close(&r);
    assert_int_equal(wr_record_replay(path, out, names), 1);
    rewind(out);
    assert_non_null(fgets(line, sizeof line, out));
    assert_non_null(strstr(line, "t_capture_s,t_command_s,latency_ms,frame,status,flags,db_index,score,"
                                 "runner_up_score,thumb_cmc_flex,"));
    assert_non_null(strstr(line, "little_dip_flex,a,b,ch2\n"));
    assert_non_null(fgets(line, sizeof line, out));
    /* status 0 (3 % 3): pose present */
    assert_non_null(strstr(line, "1.100000,1.101500,1.500,3,ok,21,32,1003,2003,-0.03,0.97,"));
    assert_non_null(strstr(line, ",-90.00,0.03,327.67\n"));
    fclose(out);
    unlink(path);
}

static void other_files_are_never_overwritten(void **state)
{
    char path[128], err[256];
    wr_recorder r;
    struct stat sb;
    FILE *f;
    (void)state;
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld_c.txt", (long)getpid());
    f = fopen(path, "w");
    fputs("precious notes\n", f);
    fclose(f);
    assert_int_equal(wr_recorder_open(&r, path, err, sizeof err), -1);
    assert_non_null(strstr(err, "not a session log"));
    assert_int_equal(stat(path, &sb), 0);
    assert_int_equal(sb.st_size, 15);
    assert_int_equal(wr_record_replay(path, stdout, NULL), -1);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(records_round_trip),
        cmocka_unit_test(events_round_trip),
        cmocka_unit_test(events_between_frames_are_kept),
        cmocka_unit_test(version_1_logs_are_read_not_appended),
        cmocka_unit_test(cut_tail_is_cut_and_appending_goes_on),
        cmocka_unit_test(replay_writes_the_csv),
        cmocka_unit_test(other_files_are_never_overwritten),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* test_can_out.c - the SocketCAN sender with socket(), ioctl(), bind(),
 * setsockopt(), fcntl(), write(), read() and close() replaced: the socket
 * set up as documented, frames written as struct can_frame, a full queue
 * (ENOBUFS, EAGAIN) dropped without waiting, a lost interface reopened with
 * backoff, bus-off and restart followed from error frames, and the candump
 * log. */
#define _DEFAULT_SOURCE
#include "wrist_test.h"

#include <fcntl.h>
#include <sys/ioctl.h>

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>

#include "wrist/can_out.h"

#define FAKE_FD 77

static int n_socket, fail_socket, n_close, write_errno, bound_ifindex, err_mask_set;
static struct can_frame written[64];
static int n_written;
static struct can_frame to_read[4];
static int n_to_read;

int __wrap_socket(int domain, int type, int protocol);
int __wrap_ioctl(int fd, unsigned long req, void *arg);
int __wrap_bind(int fd, const struct sockaddr *a, socklen_t len);
int __wrap_setsockopt(int fd, int level, int name, const void *v, socklen_t len);
int __wrap_fcntl(int fd, int cmd, ...);
ssize_t __wrap_write(int fd, const void *buf, size_t n);
ssize_t __wrap_read(int fd, void *buf, size_t n);
int __wrap_close(int fd);
/* other descriptors than the fake socket are the runtime's (make
 * coverage's data files: opened, locked with fcntl, written, closed) */
int __real_fcntl(int fd, int cmd, ...);
ssize_t __real_write(int fd, const void *buf, size_t n);
ssize_t __real_read(int fd, void *buf, size_t n);
int __real_close(int fd);

int __wrap_socket(int domain, int type, int protocol)
{
    n_socket++;
    assert_int_equal(domain, PF_CAN);
    assert_int_equal(type, SOCK_RAW);
    assert_int_equal(protocol, CAN_RAW);
    if (fail_socket) {
        errno = EAFNOSUPPORT;
        return -1;
    }
    return FAKE_FD;
}

int __wrap_ioctl(int fd, unsigned long req, void *arg)
{
    struct ifreq *ifr = (struct ifreq *)arg;
    assert_int_equal(fd, FAKE_FD);
    assert_int_equal(req, SIOCGIFINDEX);
    if (strcmp(ifr->ifr_name, "can0")) {
        errno = ENODEV;
        return -1;
    }
    ifr->ifr_ifindex = 5;
    return 0;
}

int __wrap_bind(int fd, const struct sockaddr *a, socklen_t len)
{
    const struct sockaddr_can *c = (const struct sockaddr_can *)(const void *)a;
    assert_int_equal(fd, FAKE_FD);
    assert_int_equal(len, sizeof(struct sockaddr_can));
    assert_int_equal(c->can_family, AF_CAN);
    bound_ifindex = c->can_ifindex;
    return 0;
}

int __wrap_setsockopt(int fd, int level, int name, const void *v, socklen_t len)
{
    assert_int_equal(fd, FAKE_FD);
    assert_int_equal(level, SOL_CAN_RAW);
    if (name == CAN_RAW_FILTER) {
        assert_int_equal(len, 0); /* no data frames in */
    } else {
        assert_int_equal(name, CAN_RAW_ERR_FILTER);
        assert_int_equal(*(const can_err_mask_t *)v & (CAN_ERR_BUSOFF | CAN_ERR_RESTARTED),
                         CAN_ERR_BUSOFF | CAN_ERR_RESTARTED);
        err_mask_set = 1;
    }
    return 0;
}

int __wrap_fcntl(int fd, int cmd, ...)
{
    va_list ap;
    int arg;
    va_start(ap, cmd);
    if (fd != FAKE_FD) { /* the runtime's: a lock on its file (a pointer) */
        void *lock = va_arg(ap, void *);
        va_end(ap);
        return __real_fcntl(fd, cmd, lock);
    }
    arg = va_arg(ap, int);
    va_end(ap);
    assert_int_equal(cmd, F_SETFL);
    assert_true(arg & O_NONBLOCK); /* a full queue must never block the loop */
    return 0;
}

ssize_t __wrap_write(int fd, const void *buf, size_t n)
{
    if (fd != FAKE_FD)
        return __real_write(fd, buf, n);
    assert_int_equal(n, sizeof(struct can_frame));
    if (write_errno) {
        errno = write_errno;
        return -1;
    }
    memcpy(&written[n_written++ % 64], buf, n);
    return (ssize_t)n;
}

ssize_t __wrap_read(int fd, void *buf, size_t n)
{
    if (fd != FAKE_FD)
        return __real_read(fd, buf, n);
    if (!n_to_read) {
        errno = EAGAIN;
        return -1;
    }
    memcpy(buf, &to_read[--n_to_read], sizeof(struct can_frame));
    return (ssize_t)n;
}

int __wrap_close(int fd)
{
    if (fd != FAKE_FD)
        return __real_close(fd);
    n_close++;
    return 0;
}

static int reset(void **state)
{
    (void)state;
    n_socket = fail_socket = n_close = write_errno = bound_ifindex = err_mask_set = n_written = n_to_read = 0;
    return 0;
}

static void two_frames(wr_can_frame *f)
{
    memset(f, 0, 2 * sizeof *f);
    f[0].id = 0x300;
    f[0].len = 8;
    f[0].data[0] = 1;
    f[1].id = 0x301;
    f[1].len = 8;
    f[1].data[7] = 0xaa;
}

static void sends_frames_on_a_bound_socket(void **state)
{
    wr_can c;
    wr_can_frame f[2];
    (void)state;
    two_frames(f);
    assert_int_equal(wr_can_open(&c, "can0", NULL, 0), 0);
    assert_int_equal(bound_ifindex, 5);
    assert_true(err_mask_set);
    assert_int_equal(wr_can_send(&c, f, 2, 0.1, 0), 2);
    assert_int_equal(n_written, 2);
    assert_int_equal(written[0].can_id, 0x300);
    assert_int_equal(written[0].can_dlc, 8);
    assert_int_equal(written[1].data[7], 0xaa);
    wr_can_close(&c);
    assert_int_equal(n_close, 1);
}

static void full_queue_drops_without_waiting(void **state)
{
    wr_can c;
    wr_can_frame f[2];
    (void)state;
    two_frames(f);
    wr_can_open(&c, "can0", NULL, 0);
    write_errno = ENOBUFS;
    assert_int_equal(wr_can_send(&c, f, 2, 0.1, 0), 0);
    write_errno = EAGAIN;
    assert_int_equal(wr_can_send(&c, f, 2, 0.2, 0), 0);
    assert_int_equal(c.dropped, 4);
    assert_int_equal(n_close, 0); /* the socket stays */
    write_errno = 0;
    assert_int_equal(wr_can_send(&c, f, 2, 0.3, 0), 2);
    wr_can_close(&c);
}

static void lost_interface_reopens_with_backoff(void **state)
{
    wr_can c;
    wr_can_frame f[2];
    (void)state;
    two_frames(f);
    wr_can_open(&c, "can0", NULL, 0);
    write_errno = ENETDOWN;
    assert_int_equal(wr_can_send(&c, f, 2, 1.0, 0), 0);
    assert_int_equal(n_close, 1);
    write_errno = 0;
    fail_socket = 1;
    assert_int_equal(wr_can_send(&c, f, 2, 1.1, 0), 0); /* before the backoff: no try */
    assert_int_equal(n_socket, 1);
    assert_int_equal(wr_can_send(&c, f, 2, 1.3, 0), 0); /* tried, failed: longer backoff */
    assert_int_equal(n_socket, 2);
    assert_int_equal(wr_can_send(&c, f, 2, 1.6, 0), 0);
    assert_int_equal(n_socket, 2);
    fail_socket = 0;
    assert_int_equal(wr_can_send(&c, f, 2, 1.9, 0), 2); /* back */
    assert_int_equal(n_socket, 3);
    wr_can_close(&c);
}

static void bus_off_and_restart_are_followed(void **state)
{
    wr_can c;
    (void)state;
    wr_can_open(&c, "can0", NULL, 0);
    memset(to_read, 0, sizeof to_read);
    to_read[0].can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
    n_to_read = 1;
    wr_can_poll(&c);
    assert_true(c.bus_off);
    to_read[0].can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
    to_read[1].can_id = 0x123; /* not an error frame: ignored */
    n_to_read = 2;
    wr_can_poll(&c);
    assert_false(c.bus_off);
    wr_can_close(&c);
}

static void log_is_candump_format(void **state)
{
    char path[128], line[128];
    wr_can c;
    wr_can_frame f[2];
    FILE *in;
    (void)state;
    two_frames(f);
    snprintf(path, sizeof path, "/tmp/hp_wrist_test_%ld.log", (long)getpid());
    assert_int_equal(wr_can_open(&c, NULL, path, 0), 0); /* log only: no socket */
    assert_int_equal(n_socket, 0);
    assert_int_equal(wr_can_send(&c, f, 2, 0, 1700000000.25), 0);
    wr_can_close(&c);
    in = fopen(path, "r");
    assert_non_null(fgets(line, sizeof line, in));
    assert_string_equal(line, "(1700000000.250000) can0 300#0100000000000000\n");
    assert_non_null(fgets(line, sizeof line, in));
    assert_string_equal(line, "(1700000000.250000) can0 301#00000000000000AA\n");
    fclose(in);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(sends_frames_on_a_bound_socket, reset),
        cmocka_unit_test_setup(full_queue_drops_without_waiting, reset),
        cmocka_unit_test_setup(lost_interface_reopens_with_backoff, reset),
        cmocka_unit_test_setup(bus_off_and_restart_are_followed, reset),
        cmocka_unit_test_setup(log_is_candump_format, reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

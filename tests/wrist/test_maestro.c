/* test_maestro.c - the Maestro output with libusb replaced: the device
 * found by VID/PID, SET_TARGET as the documented vendor control transfer,
 * asynchronous (a busy channel skips, nothing waits), the serial timeout
 * written only when it differs, unplug noticed and re-plug found again by
 * the looker thread, and a slow re-plug never holding the frame loop. */
#include "wrist_test.h"

#include "wrist/maestro.h"

static int dummy_ctx, dummy_dev[2], dummy_handle;
static uint16_t present_pid;          /* 0: nothing plugged in */
static int n_open, n_close, n_list, n_set_param, n_submit;
static uint16_t param_value, param_index, flash_timeout;
static struct libusb_transfer *inflight[32];
static int n_inflight;
static int n_pool;
static int open_hold_ms;             /* libusb_open takes this long */

int __wrap_libusb_init(libusb_context **ctx);
void __wrap_libusb_exit(libusb_context *ctx);
ssize_t __wrap_libusb_get_device_list(libusb_context *ctx, libusb_device ***list);
void __wrap_libusb_free_device_list(libusb_device **list, int unref);
int __wrap_libusb_get_device_descriptor(libusb_device *dev, struct libusb_device_descriptor *d);
int __wrap_libusb_open(libusb_device *dev, libusb_device_handle **h);
void __wrap_libusb_close(libusb_device_handle *h);
int __wrap_libusb_control_transfer(libusb_device_handle *h, uint8_t rt, uint8_t req, uint16_t value,
                                   uint16_t index, unsigned char *data, uint16_t len, unsigned int timeout);
struct libusb_transfer *__wrap_libusb_alloc_transfer(int iso);
void __wrap_libusb_free_transfer(struct libusb_transfer *t);
int __wrap_libusb_submit_transfer(struct libusb_transfer *t);
int __wrap_libusb_cancel_transfer(struct libusb_transfer *t);
int __wrap_libusb_handle_events_timeout_completed(libusb_context *ctx, struct timeval *tv, int *completed);

int __wrap_libusb_init(libusb_context **ctx)
{
    *ctx = (libusb_context *)(void *)&dummy_ctx;
    return 0;
}

void __wrap_libusb_exit(libusb_context *ctx)
{
    (void)ctx;
}

ssize_t __wrap_libusb_get_device_list(libusb_context *ctx, libusb_device ***list)
{
    static libusb_device *l[3];
    (void)ctx;
    n_list++;
    l[0] = (libusb_device *)(void *)&dummy_dev[0]; /* some other device */
    l[1] = (libusb_device *)(void *)&dummy_dev[1];
    l[2] = NULL;
    *list = l;
    return present_pid ? 2 : 1;
}

void __wrap_libusb_free_device_list(libusb_device **list, int unref)
{
    (void)list;
    (void)unref;
}

int __wrap_libusb_get_device_descriptor(libusb_device *dev, struct libusb_device_descriptor *d)
{
    memset(d, 0, sizeof *d);
    if (dev == (libusb_device *)(void *)&dummy_dev[0]) {
        d->idVendor = 0x1ffb; /* a Pololu product that is not a Maestro */
        d->idProduct = 0x00a0;
    } else {
        d->idVendor = 0x1ffb;
        d->idProduct = present_pid;
    }
    return 0;
}

int __wrap_libusb_open(libusb_device *dev, libusb_device_handle **h)
{
    assert_ptr_equal(dev, &dummy_dev[1]);
    n_open++;
    if (open_hold_ms) {
        struct timespec ts = {open_hold_ms / 1000, (long)(open_hold_ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
    *h = (libusb_device_handle *)(void *)&dummy_handle;
    return 0;
}

void __wrap_libusb_close(libusb_device_handle *h)
{
    assert_ptr_equal(h, &dummy_handle);
    n_close++;
}

int __wrap_libusb_control_transfer(libusb_device_handle *h, uint8_t rt, uint8_t req, uint16_t value,
                                   uint16_t index, unsigned char *data, uint16_t len, unsigned int timeout)
{
    (void)h;
    (void)timeout;
    if (rt == 0xc0 && req == 0x81) { /* GET_PARAMETER */
        assert_int_equal(len, 2);
        data[0] = (uint8_t)flash_timeout;
        data[1] = (uint8_t)(flash_timeout >> 8);
        param_index = index;
        return 2;
    }
    assert_int_equal(rt, 0x40);
    assert_int_equal(req, 0x82); /* SET_PARAMETER: only the serial timeout, synchronously */
    n_set_param++;
    param_value = value;
    param_index = index;
    flash_timeout = value;
    return 0;
}

struct libusb_transfer *__wrap_libusb_alloc_transfer(int iso)
{
    assert_int_equal(iso, 0);
    n_pool++;
    return (struct libusb_transfer *)calloc(1, sizeof(struct libusb_transfer));
}

void __wrap_libusb_free_transfer(struct libusb_transfer *t)
{
    n_pool--;
    free(t);
}

int __wrap_libusb_submit_transfer(struct libusb_transfer *t)
{
    if (!present_pid)
        return LIBUSB_ERROR_NO_DEVICE;
    n_submit++;
    inflight[n_inflight++] = t;
    return 0;
}

int __wrap_libusb_cancel_transfer(struct libusb_transfer *t)
{
    (void)t;
    return 0;
}

/* completes everything in flight, as unplugged or not */
int __wrap_libusb_handle_events_timeout_completed(libusb_context *ctx, struct timeval *tv, int *completed)
{
    int k, n = n_inflight;
    (void)ctx;
    (void)completed;
    assert_true(tv->tv_sec == 0 && tv->tv_usec == 0); /* never waits */
    n_inflight = 0;
    for (k = 0; k < n; k++) {
        inflight[k]->status = present_pid ? LIBUSB_TRANSFER_COMPLETED : LIBUSB_TRANSFER_NO_DEVICE;
        inflight[k]->callback(inflight[k]);
    }
    return 0;
}

static int reset(void **state)
{
    (void)state;
    present_pid = 0x0089;
    n_open = n_close = n_list = n_set_param = n_submit = n_inflight = n_pool = 0;
    param_value = param_index = 0;
    flash_timeout = 0;
    open_hold_ms = 0;
    return 0;
}

static const struct libusb_control_setup *setup_of(const struct libusb_transfer *t)
{
    return (const struct libusb_control_setup *)(const void *)t->buffer;
}

static void set_target_is_the_vendor_request(void **state)
{
    wr_maestro m;
    const struct libusb_control_setup *s;
    (void)state;
    assert_int_equal(wr_maestro_open(&m, 0), 0);
    assert_true(wr_maestro_present(&m));
    assert_int_equal(n_set_param, 0); /* serial timeout 0: left alone */
    assert_int_equal(wr_maestro_set(&m, 3, 6000), 1);
    assert_int_equal(n_inflight, 1);
    s = setup_of(inflight[0]);
    assert_int_equal(s->bmRequestType, 0x40);
    assert_int_equal(s->bRequest, 0x85);
    assert_int_equal(libusb_le16_to_cpu(s->wValue), 6000); /* 1500 us in quarter-microseconds */
    assert_int_equal(libusb_le16_to_cpu(s->wIndex), 3);
    assert_int_equal(libusb_le16_to_cpu(s->wLength), 0);
    /* still in flight: the next target for channel 3 is skipped, others go */
    assert_int_equal(wr_maestro_set(&m, 3, 6100), 0);
    assert_int_equal(wr_maestro_set(&m, 4, 6100), 1);
    wr_maestro_poll(&m);
    assert_int_equal(m.sent, 2);
    assert_int_equal(wr_maestro_set(&m, 3, 6100), 1);
    assert_int_equal(wr_maestro_set(&m, 24, 6100), -1);
    wr_maestro_poll(&m);
    wr_maestro_close(&m);
    assert_int_equal(n_close, 1);
}

static void serial_timeout_written_only_when_different(void **state)
{
    wr_maestro m;
    (void)state;
    wr_maestro_open(&m, 500);
    assert_int_equal(n_set_param, 1);
    assert_int_equal(param_value, 50);              /* units of 10 ms */
    assert_int_equal(param_index, (2 << 8) | 6);    /* 2 bytes, parameter 6 on the Micro */
    wr_maestro_close(&m);
    wr_maestro_open(&m, 500); /* already so: flash left alone */
    assert_int_equal(n_set_param, 1);
    wr_maestro_close(&m);
    present_pid = 0x008b; /* a Mini Maestro 18 */
    wr_maestro_open(&m, 1000);
    assert_int_equal(n_set_param, 2);
    assert_int_equal(param_index, (2 << 8) | 34);
    assert_int_equal(param_value, 100);
    wr_maestro_close(&m);
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* One frame step's Maestro work (poll, then a target), timed. */
static double step(wr_maestro *m, int *sent)
{
    double t0 = mono_s();
    wr_maestro_poll(m);
    *sent = wr_maestro_set(m, 0, 6000);
    return mono_s() - t0;
}

/* steps 20 ms apart until a target goes out or `seconds` pass; the
 * longest step's time in *longest */
static double steps_until_sent(wr_maestro *m, double seconds, double *longest)
{
    double t0 = mono_s(), t;
    int sent = 0;
    *longest = 0;
    while (!sent && mono_s() - t0 < seconds) {
        struct timespec ts = {0, 20000000};
        if ((t = step(m, &sent)) > *longest)
            *longest = t;
        if (!sent)
            nanosleep(&ts, NULL);
    }
    return sent ? mono_s() - t0 : -1;
}

static void unplug_and_replug(void **state)
{
    wr_maestro m;
    double longest;
    int sent;
    (void)state;
    wr_maestro_open(&m, 0);
    assert_int_equal(wr_maestro_set(&m, 0, 6000), 1);
    present_pid = 0; /* unplugged with a transfer in flight */
    wr_maestro_poll(&m);
    assert_false(wr_maestro_present(&m));
    assert_int_equal(n_close, 1);
    assert_int_equal(wr_maestro_set(&m, 0, 6000), 0); /* nothing to send to */
    step(&m, &sent);
    assert_int_equal(sent, 0);
    present_pid = 0x0089; /* plugged back: the looker finds it within its backoff */
    assert_true(steps_until_sent(&m, 3.0, &longest) >= 0);
    assert_true(wr_maestro_present(&m));
    assert_int_equal(n_open, 2);
    assert_true(n_list >= 2);
    wr_maestro_poll(&m);
    wr_maestro_close(&m);
    assert_int_equal(n_pool, 0); /* every transfer freed */
}

/* A re-plugged device that takes 2 s to open (as a real one does while
 * the kernel enumerates it): the frame loop's steps go on at their period
 * meanwhile, each a moment's work, and the device is used once open. */
static void a_slow_reconnect_never_holds_the_frame_loop(void **state)
{
    wr_maestro m;
    double longest, took;
    (void)state;
    wr_maestro_open(&m, 500);
    assert_int_equal(wr_maestro_set(&m, 0, 6000), 1);
    present_pid = 0;
    wr_maestro_poll(&m);
    assert_false(wr_maestro_present(&m));
    open_hold_ms = 2000;
    present_pid = 0x0089;
    took = steps_until_sent(&m, 5.0, &longest);
    assert_true(took >= 2.0);                /* the open took its 2 s ... */
    assert_true(took < 3.5);                 /* ... and the device was taken at once after it */
    assert_true(longest < 0.02);             /* no step waited for it: each within the 20 ms period */
    assert_true(wr_maestro_present(&m));
    wr_maestro_close(&m);
    assert_int_equal(n_pool, 0);
}

static void degrees_to_pulse_widths(void **state)
{
    (void)state;
    assert_int_equal(wr_maestro_quarter_us(0, 0, 90, 1000, 2000), 4000);
    assert_int_equal(wr_maestro_quarter_us(45, 0, 90, 1000, 2000), 6000);
    assert_int_equal(wr_maestro_quarter_us(90, 0, 90, 1000, 2000), 8000);
    assert_int_equal(wr_maestro_quarter_us(30, 0, 90, 2000, 1000), 6667); /* reversed servo */
    assert_int_equal(wr_maestro_quarter_us(120, 0, 90, 1000, 2000), 8000); /* clamped */
    assert_int_equal(wr_maestro_quarter_us(-5, 0, 90, 1000, 2000), 4000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(set_target_is_the_vendor_request, reset),
        cmocka_unit_test_setup(serial_timeout_written_only_when_different, reset),
        cmocka_unit_test_setup(unplug_and_replug, reset),
        cmocka_unit_test_setup(a_slow_reconnect_never_holds_the_frame_loop, reset),
        cmocka_unit_test_setup(degrees_to_pulse_widths, reset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

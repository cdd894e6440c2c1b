/* maestro_gadget.c - the emulated board's Pololu Maestro: a FunctionFS
 * function (in a configfs gadget with VID 0x1FFB, PID 0x0089 on dummy_hcd)
 * that answers the Maestro's vendor control requests the way the device
 * does and logs every one, so the test sees exactly what hp_wrist sent
 * through libusb and the kernel's USB stack.
 *
 *   maestro_gadget FFS_DIR     (FunctionFS mounted there)
 *
 * Log lines on stdout: "SET_TARGET <channel> <quarter-us>",
 * "SET_PARAMETER <index> <value>", "GET_PARAMETER <index>". */
#define _DEFAULT_SOURCE
#include <endian.h>
#include <errno.h>
#include <fcntl.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* FunctionFS wants little-endian fields; the board is little-endian, so the
 * constant initializers below are written as they are */
#if __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "written for a little-endian board"
#endif

/* one vendor-specific interface, no endpoints beyond ep0, full and high speed */
static const struct {
    struct usb_functionfs_descs_head_v2 head;
    __le32 fs_count, hs_count;
    struct usb_interface_descriptor fs, hs;
} __attribute__((packed)) descriptors = {
    {FUNCTIONFS_DESCRIPTORS_MAGIC_V2, sizeof descriptors,
     FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC | FUNCTIONFS_ALL_CTRL_RECIP},
    1,
    1,
    {USB_DT_INTERFACE_SIZE, USB_DT_INTERFACE, 0, 0, 0, USB_CLASS_VENDOR_SPEC, 0, 0, 1},
    {USB_DT_INTERFACE_SIZE, USB_DT_INTERFACE, 0, 0, 0, USB_CLASS_VENDOR_SPEC, 0, 0, 1},
};

static const struct {
    struct usb_functionfs_strings_head head;
    struct {
        __le16 code;
        const char str1[8];
    } __attribute__((packed)) lang0;
} __attribute__((packed)) strings = {
    {FUNCTIONFS_STRINGS_MAGIC, sizeof strings, 1, 1},
    {0x0409, "Maestro"},
};

int main(int argc, char **argv)
{
    char path[256];
    int ep0;
    uint16_t params[256];
    memset(params, 0, sizeof params);
    if (argc != 2) {
        fprintf(stderr, "usage: maestro_gadget FFS_DIR\n");
        return 2;
    }
    snprintf(path, sizeof path, "%s/ep0", argv[1]);
    if ((ep0 = open(path, O_RDWR)) < 0) {
        perror(path);
        return 1;
    }
    if (write(ep0, &descriptors, sizeof descriptors) != (ssize_t)sizeof descriptors ||
        write(ep0, &strings, sizeof strings) != (ssize_t)sizeof strings) {
        perror("descriptors");
        return 1;
    }
    setvbuf(stdout, NULL, _IOLBF, 0);
    printf("READY\n");
    for (;;) {
        struct usb_functionfs_event ev[4];
        ssize_t n = read(ep0, ev, sizeof ev);
        int k;
        if (n < 0) {
            if (errno == EINTR)
                continue;
            if (errno == ESHUTDOWN || errno == EAGAIN || errno == EIDRM) { /* unplugged: wait to be bound again */
                usleep(10000);
                continue;
            }
            perror("read ep0");
            return 1;
        }
        for (k = 0; k < (int)(n / (ssize_t)sizeof ev[0]); k++) {
            const struct usb_ctrlrequest *r = &ev[k].u.setup;
            uint16_t value, index, len;
            if (ev[k].type == FUNCTIONFS_BIND || ev[k].type == FUNCTIONFS_ENABLE)
                printf("%s\n", ev[k].type == FUNCTIONFS_BIND ? "BIND" : "ENABLE");
            if (ev[k].type == FUNCTIONFS_DISABLE || ev[k].type == FUNCTIONFS_UNBIND)
                printf("%s\n", ev[k].type == FUNCTIONFS_DISABLE ? "DISABLE" : "UNBIND");
            if (ev[k].type != FUNCTIONFS_SETUP)
                continue;
            value = le16toh(r->wValue);
            index = le16toh(r->wIndex);
            len = le16toh(r->wLength);
            if (r->bRequestType == 0x40 && r->bRequest == 0x85) {
                printf("SET_TARGET %u %u\n", index, value);
                if (read(ep0, NULL, 0) < 0 && errno != ESHUTDOWN) /* status stage: ack */
                    perror("ack");
            } else if (r->bRequestType == 0x40 && r->bRequest == 0x82) {
                printf("SET_PARAMETER %u %u\n", index, value);
                params[index & 0xff] = value;
                if (read(ep0, NULL, 0) < 0)
                    perror("ack");
            } else if (r->bRequestType == 0xc0 && r->bRequest == 0x81 && len == 2) {
                uint8_t b[2] = {(uint8_t)params[index & 0xff], (uint8_t)(params[index & 0xff] >> 8)};
                printf("GET_PARAMETER %u\n", index);
                if (write(ep0, b, 2) < 0)
                    perror("reply");
            } else {
                ssize_t ignored;
                printf("STALL %02x %02x\n", r->bRequestType, r->bRequest);
                /* the wrong direction on ep0 stalls the request (EL2HLT) */
                if (r->bRequestType & USB_DIR_IN)
                    ignored = read(ep0, NULL, 0);
                else
                    ignored = write(ep0, NULL, 0);
                (void)ignored;
            }
        }
    }
}

/* can_sniff.c - the emulated board's CAN listener: every frame on an
 * interface, in candump -l format on stdout, until killed. (busybox has no
 * candump; the host decodes these lines with docs/handpose.dbc.)
 *
 *   can_sniff IFACE */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    struct ifreq ifr;
    struct sockaddr_can addr;
    struct can_frame f;
    int s, k;
    if (argc != 2) {
        fprintf(stderr, "usage: can_sniff IFACE\n");
        return 2;
    }
    if ((s = socket(PF_CAN, SOCK_RAW, CAN_RAW)) < 0) {
        perror("socket");
        return 1;
    }
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", argv[1]);
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    if (ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
        perror(argv[1]);
        return 1;
    }
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(s, (struct sockaddr *)&addr, sizeof addr) < 0) {
        perror("bind");
        return 1;
    }
    setvbuf(stdout, NULL, _IOLBF, 0);
    for (;;) {
        struct timeval tv;
        ssize_t n = read(s, &f, sizeof f);
        if (n < 0 && (errno == ENETDOWN || errno == EINTR || errno == EAGAIN)) {
            usleep(10000); /* the interface is down (a soak's fault): listen on when it is up */
            continue;
        }
        if (n != (ssize_t)sizeof f)
            break;
        gettimeofday(&tv, NULL);
        printf("(%ld.%06ld) %s %03X#", (long)tv.tv_sec, (long)tv.tv_usec, argv[1], (unsigned)(f.can_id & CAN_SFF_MASK));
        for (k = 0; k < f.can_dlc; k++)
            printf("%02X", f.data[k]);
        putchar('\n');
    }
    return 0;
}

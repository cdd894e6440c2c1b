/* status.c - the names of a frame's status codes (status.h). */
#include "status.h"

const char *wr_status_name(int status)
{
    static const char *const name[WR_STATUS_COUNT] = {"ok", "no_hand", "low_confidence", "camera_lost",
                                                      "calibrating"};
    return status >= 0 && status < WR_STATUS_COUNT ? name[status] : "?";
}

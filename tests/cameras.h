/* cameras.h - the real-world cameras the camera and sampler tests use. */
#ifndef TEST_CAMERAS_H
#define TEST_CAMERAS_H

#include "handpose_stages.h"

/* A 640x480 wide-angle UVC module with barrel distortion (about 88 deg
 * horizontal), invertible over its whole image. */
static inline hp_camera test_uvc_camera(void)
{
    hp_camera c;
    hp_camera_default(&c);
    c.width = 640;
    c.height = 480;
    c.fx = 330.5;
    c.fy = 331.2;
    c.cx = 322.1;
    c.cy = 236.7;
    c.k[0] = -0.21;
    c.k[1] = 0.032;
    c.k[2] = 0.0008;
    c.k[3] = -0.0011;
    c.k[4] = -0.0011;
    return c;
}

#endif

/* camera.c - the camera models of docs/hand-model.md ("Other
 * cameras"): OpenCV's pinhole with radial-tangential distortion (ROS
 * plumb_bob) and OpenCV's fisheye (Kannala-Brandt, ROS equidistant), in
 * OpenCV's coefficient order and pixel convention (integer values at pixel
 * centres).
 *
 * Double precision: a model is evaluated when a table is made from it or a
 * calibration is fitted, never per frame, and a user's coefficients come
 * from OpenCV as doubles; fixed point would only add a rounding to check.
 *
 * The inverse of each model is Newton's method from the undistorted guess:
 * on the pinhole model in the normalized plane (a 2x2 Jacobian), on the
 * fisheye model on the radius alone (theta_d is a function of theta). It
 * is refused where the model folds over (a distortion whose radial factor
 * stops growing with the radius), as OpenCV's own undistortion would give
 * an answer there that does not project back.
 */
#include <math.h>
#include <string.h>

#include "hp_internal.h"

void hp_camera_default(hp_camera *c)
{
    if (!c)
        return;
    memset(c, 0, sizeof *c);
    c->model = HP_CAMERA_PINHOLE;
    c->width = HP_SPEC_WIDTH;
    c->height = HP_SPEC_HEIGHT;
    c->fx = c->fy = HP_SPEC_WIDTH / 2.0; /* (width / 2) / tan(HP_SPEC_HFOV_DEG / 2), 90 deg */
    c->cx = (HP_SPEC_WIDTH - 1) / 2.0;   /* the image centre, pixel centres at integers */
    c->cy = (HP_SPEC_HEIGHT - 1) / 2.0;
}

int hp_camera_check(const hp_camera *c)
{
    int k;
    if (!c)
        return HP_ERR_NULL;
    if (c->model != HP_CAMERA_PINHOLE && c->model != HP_CAMERA_FISHEYE)
        return HP_ERR_FORMAT;
    if (!hp_dims_ok(c->width, c->height))
        return HP_ERR_SIZE;
    if (!hp_dims_in_range(c->width, c->height))
        return HP_ERR_TOO_LARGE;
    if (!(c->fx > 0 && c->fy > 0 && c->fx < 1e6 && c->fy < 1e6) || !isfinite(c->cx) || !isfinite(c->cy) ||
        fabs(c->cx) > 1e6 || fabs(c->cy) > 1e6)
        return HP_ERR_PARAM;
    for (k = 0; k < HP_CAMERA_COEFFS; k++)
        if (!isfinite(c->k[k]) || fabs(c->k[k]) > 1e3)
            return HP_ERR_PARAM;
    if (c->model == HP_CAMERA_FISHEYE && c->k[4] != 0)
        return HP_ERR_PARAM; /* the fisheye model has four coefficients */
    return HP_OK;
}

/* Pinhole: the distorted normalized point of (x, y), and its Jacobian. */
static void pinhole_distort(const hp_camera *c, double x, double y, double *xd, double *yd, double j[4])
{
    const double k1 = c->k[0], k2 = c->k[1], p1 = c->k[2], p2 = c->k[3], k3 = c->k[4];
    double r2 = x * x + y * y, rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    double drad = k1 + r2 * (2 * k2 + 3 * k3 * r2); /* d rad / d r2 */
    *xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    *yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    if (j) {
        j[0] = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x; /* d xd / dx */
        j[1] = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;      /* d xd / dy */
        j[2] = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;      /* d yd / dx */
        j[3] = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x; /* d yd / dy */
    }
}

/* Fisheye: theta_d of theta, and its derivative. */
static double fisheye_theta_d(const hp_camera *c, double t, double *dt)
{
    double t2 = t * t;
    double poly = 1 + t2 * (c->k[0] + t2 * (c->k[1] + t2 * (c->k[2] + t2 * c->k[3])));
    if (dt)
        *dt = 1 + t2 * (3 * c->k[0] + t2 * (5 * c->k[1] + t2 * (7 * c->k[2] + t2 * 9 * c->k[3])));
    return t * poly;
}

int hp_camera_project(const hp_camera *c, const double p[3], double uv[2])
{
    double a, b, xd, yd;
    int st;
    if (!c || !p || !uv)
        return HP_ERR_NULL;
    if ((st = hp_camera_check(c)) != HP_OK)
        return st;
    if (!(p[2] > 0) || !isfinite(p[0]) || !isfinite(p[1]))
        return HP_ERR_PARAM; /* behind the camera, or not a point */
    a = p[0] / p[2];
    b = p[1] / p[2];
    if (c->model == HP_CAMERA_PINHOLE) {
        pinhole_distort(c, a, b, &xd, &yd, NULL);
    } else {
        double r = sqrt(a * a + b * b), th = atan(r), s;
        s = r > 1e-12 ? fisheye_theta_d(c, th, NULL) / r : 1.0; /* theta_d / r -> 1 on the axis */
        xd = s * a;
        yd = s * b;
    }
    uv[0] = c->fx * xd + c->cx;
    uv[1] = c->fy * yd + c->cy;
    return HP_OK;
}

static void unit(double x, double y, double z, double ray[3])
{
    double n = sqrt(x * x + y * y + z * z);
    ray[0] = x / n;
    ray[1] = y / n;
    ray[2] = z / n;
}

int hp_camera_unproject(const hp_camera *c, const double uv[2], double ray[3])
{
    double xd, yd;
    int st, it;
    if (!c || !uv || !ray)
        return HP_ERR_NULL;
    if ((st = hp_camera_check(c)) != HP_OK)
        return st;
    if (!isfinite(uv[0]) || !isfinite(uv[1]))
        return HP_ERR_PARAM;
    xd = (uv[0] - c->cx) / c->fx;
    yd = (uv[1] - c->cy) / c->fy;
    if (c->model == HP_CAMERA_PINHOLE) {
        double x = xd, y = yd, ex, ey, j[4], det;
        for (it = 0; it < 50; it++) {
            double gx, gy;
            pinhole_distort(c, x, y, &gx, &gy, j);
            ex = gx - xd;
            ey = gy - yd;
            if (fabs(ex) < 1e-14 && fabs(ey) < 1e-14)
                break;
            det = j[0] * j[3] - j[1] * j[2];
            if (!(det > 1e-9))
                return HP_ERR_PARAM; /* the model folds over here: no inverse */
            x -= (j[3] * ex - j[1] * ey) / det;
            y -= (j[0] * ey - j[2] * ex) / det;
        }
        pinhole_distort(c, x, y, &ex, &ey, j);
        if (fabs(ex - xd) > 1e-10 || fabs(ey - yd) > 1e-10 || !(j[0] * j[3] - j[1] * j[2] > 1e-9))
            return HP_ERR_PARAM;
        unit(x, y, 1.0, ray);
    } else {
        double rd = sqrt(xd * xd + yd * yd), th = rd, d = 1;
        if (rd < 1e-12) {
            ray[0] = ray[1] = 0;
            ray[2] = 1;
            return HP_OK;
        }
        if (th > 1.5)
            th = 1.5;
        for (it = 0; it < 50; it++) {
            double e = fisheye_theta_d(c, th, &d) - rd;
            if (fabs(e) < 1e-14)
                break;
            if (!(d > 1e-9))
                return HP_ERR_PARAM;
            th -= e / d;
            if (th < 0)
                th = 0;
            if (th > 1.5707963)
                th = 1.5707963; /* the model's rays stay in front of the camera */
        }
        if (fabs(fisheye_theta_d(c, th, &d) - rd) > 1e-10 || !(d > 1e-9) || th >= 1.5707963)
            return HP_ERR_PARAM;
        ray[0] = sin(th) * xd / rd;
        ray[1] = sin(th) * yd / rd;
        ray[2] = cos(th);
    }
    return HP_OK;
}

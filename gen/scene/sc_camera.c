/* sc_camera: orbit look-at and landmark framing; see sc_camera.h.
 *
 * The arithmetic is the dataset pipeline's (float, sp_math), in its order, so its frames stay
 * bit-identical; the other look-ats of the project (the hair and appearance previews, tests,
 * benches) were variants of it and now are it. */
#include "sc_camera.h"

#include <math.h>
#include <string.h>

#include "sp_math.h"

float sc_camera_focal(int height, float fov_deg)
{
    float fov = fov_deg * SP_DEG2RAD;
    return 0.5f * (float)height / tanf(0.5f * fov);
}

void sc_camera_orbit(rt_camera *cam, int width, int height, const sc_orbit *o, float cam_pos[3])
{
    sp_v3 c = sp_v3_make(o->target[0], o->target[1], o->target[2]);
    float yaw = o->yaw_deg * SP_DEG2RAD, pitch = o->pitch_deg * SP_DEG2RAD, roll = o->roll_deg * SP_DEG2RAD;
    sp_v3 dir = sp_v3_make(sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch));
    sp_v3 pos = sp_v3_add(c, sp_v3_scale(dir, o->dist));
    sp_v3 zc = sp_v3_scale(dir, -1.0f);
    sp_v3 xc = sp_v3_norm(sp_v3_cross(zc, sp_v3_make(0, 1, 0)));
    sp_v3 yc = sp_v3_cross(zc, xc);
    /* roll: rotate the image axes about the optical axis */
    sp_v3 xr = sp_v3_add(sp_v3_scale(xc, cosf(roll)), sp_v3_scale(yc, sinf(roll)));
    sp_v3 yr = sp_v3_sub(sp_v3_scale(yc, cosf(roll)), sp_v3_scale(xc, sinf(roll)));
    float fy = sc_camera_focal(height, o->fov_deg);
    memset(cam, 0, sizeof *cam); /* no lens, no motion (sc_camera_lens adds them) */
    cam->width = width;
    cam->height = height;
    cam->fx = cam->fy = fy;
    cam->cx = 0.5f * (float)width + o->principal[0];
    cam->cy = 0.5f * (float)height + o->principal[1];
    sp_v3 rows[3] = {xr, yr, zc};
    for (int i = 0; i < 3; i++) {
        cam->R[i][0] = rows[i].x;
        cam->R[i][1] = rows[i].y;
        cam->R[i][2] = rows[i].z;
        cam->t[i] = -sp_v3_dot(rows[i], pos);
    }
    if (cam_pos) {
        cam_pos[0] = pos.x;
        cam_pos[1] = pos.y;
        cam_pos[2] = pos.z;
    }
}

void sc_face_frame(const hm_head *h, float centre[3], float *face_height)
{
    sp_v3 c = {0, 0, 0};
    for (int i = 0; i < 468; i++)
        c = sp_v3_add(c, sp_v3_make(h->lm3d[3 * i], h->lm3d[3 * i + 1], h->lm3d[3 * i + 2]));
    c = sp_v3_scale(c, 1.0f / 468.0f);
    sp_v3 top = sp_v3_make(h->lm3d[3 * 10], h->lm3d[3 * 10 + 1], h->lm3d[3 * 10 + 2]);
    sp_v3 chin = sp_v3_make(h->lm3d[3 * 152], h->lm3d[3 * 152 + 1], h->lm3d[3 * 152 + 2]);
    centre[0] = c.x;
    centre[1] = c.y;
    centre[2] = c.z;
    *face_height = sp_v3_len(sp_v3_sub(top, chin));
}

float sc_face_fill_distance(float face_height, float fy, float fill, int height)
{
    return face_height * fy / (fill * (float)height);
}

float sc_face_pixels(const rt_camera *cam, const hm_head *h)
{
    float u0, v0, u1, v1, z;
    rt_camera_project(cam, h->lm3d + 3 * 10, &u0, &v0, &z);
    rt_camera_project(cam, h->lm3d + 3 * 152, &u1, &v1, &z);
    return hypotf(u1 - u0, v1 - v0);
}

float sc_camera_lens_focal_m(const rt_camera *cam)
{
    return SC_SENSOR_HEIGHT_M * cam->fy / (float)cam->height;
}

void sc_camera_lens(rt_camera *cam, const sc_lens *lens)
{
    cam->aperture_radius = 0;
    cam->focus_distance = 0;
    cam->motion_rot[0] = cam->motion_rot[1] = cam->motion_rot[2] = 0;
    if (lens->fstop > 0 && lens->focus_dist > 0) {
        cam->aperture_radius = 0.5f * sc_camera_lens_focal_m(cam) / lens->fstop;
        cam->focus_distance = lens->focus_dist;
    }
    if (lens->motion_px > 0) {
        /* a turn about the camera axis perpendicular to the streak: the image centre moves
         * fx tan(theta) = motion_px pixels along (cos a, sin a) over the shutter */
        float th = atanf(lens->motion_px / cam->fx), a = lens->motion_angle_deg * SP_DEG2RAD;
        cam->motion_rot[0] = -th * sinf(a);
        cam->motion_rot[1] = th * cosf(a);
        cam->motion_rot[2] = 0;
    }
}

float sc_camera_depth(const rt_camera *cam, const float p[3])
{
    float u, v, z;
    rt_camera_project(cam, p, &u, &v, &z);
    return z;
}

/* pipeline_sensor: the lens and the sensor of the sample's camera (see pipeline_stages.h).
 *
 * Lens (before render): the thin lens and the shutter's rotation of gen/scene/sc_camera.h on
 * the framed camera. The lens focuses on the face: at the camera-space depth of the face centre
 * (the mean of the 468 face landmarks, the point the framing looks at) plus
 * camera.focus_offset_m. The exact planes and the landmarks use the pinhole ray (rt.h), so they
 * do not change.
 *
 * Sensor (after render, before the writers' display transform): image/img_sensor.h's steps on
 * the frame's linear RGB in a camera's order: exposure, noise (in linear light, from the
 * sample's noise seed), white balance, response curve, then the JPEG round trip of the
 * display-referred image (through the pipeline's display and its inverse, so the file written
 * in any image.format carries the artefacts). Labels, depth, template coordinates, alpha and the
 * landmarks are never touched. A sample without an RGB pass (outputs.rgb = false, no masks) is
 * left alone. */
#include "pipeline_stages.h"

#include <string.h>

#include "img_sensor.h"
#include "sc_camera.h"

#define PL_MIN_FOCUS_M 0.01f /* a focus offset cannot put the focus plane behind the lens */

void pl_stage_lens(pl_pipeline *p, const smp_sample *s)
{
    const smp_camera *c = &s->camera;
    sc_lens lens;
    memset(&lens, 0, sizeof lens);
    if (c->aperture_fstop > 0) {
        float centre[3], face_h;
        sc_face_frame(p->head, centre, &face_h);
        float z = sc_camera_depth(&p->res.cam, centre) + (float)c->focus_offset_m;
        lens.fstop = (float)c->aperture_fstop;
        lens.focus_dist = z > PL_MIN_FOCUS_M ? z : PL_MIN_FOCUS_M;
    }
    lens.motion_px = (float)c->motion_blur_px;
    lens.motion_angle_deg = (float)c->motion_blur_angle_deg;
    sc_camera_lens(&p->res.cam, &lens);
}

int pl_stage_sensor(pl_pipeline *p, const smp_sample *s, sp_err *err)
{
    const smp_sensor *n = &s->sensor;
    pl_result *res = &p->res;
    if (!res->has_rgb) return 0;
    rt_frame *f = p->frame;
    size_t npix = (size_t)f->width * (size_t)f->height;
    img_sensor_exposure(f->rgb, npix, (float)n->exposure_ev);
    img_sensor_noise(f->rgb, npix, (float)n->noise_shot, (float)n->noise_read, n->noise_seed);
    img_sensor_white_balance(f->rgb, npix, (float)n->white_balance_kelvin, (float)n->white_balance_tint);
    int curve = img_sensor_response_find(n->response);
    if (curve < 0) return sp_err_input(err, "sensor.response: unknown curve '%s'", n->response);
    img_sensor_response(f->rgb, npix, curve);
    if (n->jpeg_quality > 0 &&
        img_sensor_jpeg(p->display, f->rgb, f->width, f->height, n->jpeg_quality, err))
        return sp_err_prefix(err, "sensor.jpeg_quality");
    return 0;
}

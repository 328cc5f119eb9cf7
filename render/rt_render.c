/* rt_render: placeholder until the integrator lands (keeps the public API linkable). */
#include <stdlib.h>
#include <string.h>

#include "rt_internal.h"

rt_settings rt_settings_default(void)
{
    rt_settings s;
    memset(&s, 0, sizeof s);
    s.spp = 16;
    s.max_depth = 6;
    s.rr_depth = 3;
    return s;
}

rt_frame *rt_frame_new(int w, int h)
{
    if (w <= 0 || h <= 0) return NULL;
    rt_frame *f = calloc(1, sizeof *f);
    if (!f) return NULL;
    size_t n = (size_t)w * (size_t)h;
    f->width = w;
    f->height = h;
    f->rgb = calloc(3 * n, sizeof(float));
    f->alpha = calloc(n, sizeof(float));
    f->depth = calloc(n, sizeof(float));
    f->normal = calloc(3 * n, sizeof(float));
    f->tmpl = calloc(3 * n, sizeof(float));
    f->albedo = calloc(3 * n, sizeof(float));
    f->label = calloc(n, sizeof(uint16_t));
    if (!f->rgb || !f->alpha || !f->depth || !f->normal || !f->tmpl || !f->albedo || !f->label) {
        rt_frame_free(f);
        return NULL;
    }
    return f;
}

void rt_frame_free(rt_frame *f)
{
    if (!f) return;
    free(f->rgb); free(f->alpha); free(f->depth); free(f->normal);
    free(f->tmpl); free(f->albedo); free(f->label);
    free(f);
}

int rt_render(rt_scene *scene, const rt_camera *cam, const rt_env *env, const rt_settings *s,
              rt_frame *out, sp_err *err)
{
    (void)scene; (void)cam; (void)env; (void)s; (void)out;
    return sp_err_set(err, "rt_render: not implemented yet");
}

int rt_camera_project(const rt_camera *cam, const float p[3], float *u, float *v, float *z)
{
    float xc[3];
    for (int r = 0; r < 3; r++)
        xc[r] = cam->R[r][0] * p[0] + cam->R[r][1] * p[1] + cam->R[r][2] * p[2] + cam->t[r];
    *z = xc[2];
    if (!(xc[2] > 0.0f)) return 0;
    *u = cam->fx * xc[0] / xc[2] + cam->cx;
    *v = cam->fy * xc[1] / xc[2] + cam->cy;
    return 1;
}

enum rt_vis rt_visibility(rt_scene *scene, const rt_camera *cam, const float p[3], float eps,
                          uint16_t *occluder_label)
{
    (void)scene; (void)cam; (void)p; (void)eps;
    if (occluder_label) *occluder_label = 0;
    return RT_VISIBLE;
}

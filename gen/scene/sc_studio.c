/* sc_studio: the studio lights and backdrop (see sc_studio.h). */
#include "sc_studio.h"

#include <math.h>
#include <string.h>

#include "sp_cct.h"
#include "sp_labels.h"
#include "sp_math.h"

/* Form factor from a point to a square of half edge h facing it at distance d (4 corners of
 * the point-to-parallel-rectangle formula). */
static double square_ff(double h, double d)
{
    double a = sqrt(d * d + h * h);
    return 4.0 * (2.0 * h / a * atan(h / a)) / (2.0 * 3.14159265358979323846);
}

void sc_studio_light(const sc_area *a, const float c[3], const float cam[3], rt_light_desc *out)
{
    memset(out, 0, sizeof *out);
    float az = a->azimuth_deg * SP_DEG2RAD, el = a->elevation_deg * SP_DEG2RAD;
    sp_v3 dir = sp_v3_make(sinf(az) * cosf(el), sinf(el), cosf(az) * cosf(el));
    sp_v3 cc = sp_v3_make(c[0], c[1], c[2]);
    sp_v3 tc = sp_v3_sub(sp_v3_make(cam[0], cam[1], cam[2]), cc);
    float dist = a->distance_m, cd = sp_v3_len(tc);
    if (cd > 0 && sp_v3_dot(dir, tc) > cosf(40.0f * SP_DEG2RAD) * cd && dist < 1.25f * cd + a->size_m)
        dist = 1.25f * cd + a->size_m;
    float r = 0.5f * a->size_m;
    if (a->sphere && dist < 1.5f * r) dist = 1.5f * r;
    sp_v3 p = sp_v3_add(cc, sp_v3_scale(dir, dist));
    out->position[0] = p.x; out->position[1] = p.y; out->position[2] = p.z;
    float rgb[3];
    sp_cct_rgb(a->kelvin, rgb);
    double L;
    if (a->sphere) {
        out->type = RT_LIGHT_SPHERE;
        out->radius = r;
        L = a->intensity * (double)dist * dist / (3.14159265358979323846 * r * r);
    } else {
        out->type = RT_LIGHT_RECT;
        sp_v3 up = sp_v3_make(0, 1, 0);
        sp_v3 uh = sp_v3_norm(sp_v3_cross(up, dir));
        sp_v3 vh = sp_v3_cross(uh, dir); /* u x v = -dir: emits towards the face */
        sp_v3 u = sp_v3_scale(uh, r), v = sp_v3_scale(vh, r);
        out->u[0] = u.x; out->u[1] = u.y; out->u[2] = u.z;
        out->v[0] = v.x; out->v[1] = v.y; out->v[2] = v.z;
        L = a->intensity / (3.14159265358979323846 * square_ff(r, dist));
    }
    for (int k = 0; k < 3; k++) out->radiance[k] = (float)(L * rgb[k]);
}

int sc_studio_add(rt_scene *scene, const sc_studio *st, const float c[3], const float cam[3], sp_err *err)
{
    for (int i = 0; i < st->count && i < SC_STUDIO_MAX; i++) {
        rt_light_desc d;
        sc_studio_light(&st->light[i], c, cam, &d);
        if (rt_scene_add_light(scene, &d, err) < 0) return sp_err_prefix(err, "sc_studio: light %d", i);
    }
    if (st->backdrop_color[0] < 0 && st->backdrop_color[1] < 0 && st->backdrop_color[2] < 0) return 0;
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    memcpy(m.albedo, st->backdrop_color, sizeof m.albedo);
    m.flags |= RT_MATF_AOV_TRANSPARENT;
    int mi = rt_scene_add_material(scene, &m, err);
    if (mi < 0) return -1;
    sp_v3 cc = sp_v3_make(c[0], c[1], c[2]);
    sp_v3 w = sp_v3_sub(sp_v3_make(cam[0], cam[1], cam[2]), cc);
    w = sp_v3_len(w) > 0 ? sp_v3_norm(w) : sp_v3_make(0, 0, 1);
    sp_v3 up = fabsf(w.y) < 0.9f ? sp_v3_make(0, 1, 0) : sp_v3_make(1, 0, 0);
    sp_v3 u = sp_v3_scale(sp_v3_norm(sp_v3_cross(up, w)), 6.0f);
    sp_v3 v = sp_v3_scale(sp_v3_norm(sp_v3_cross(w, sp_v3_norm(u))), 6.0f);
    sp_v3 o = sp_v3_sub(cc, sp_v3_scale(w, 1.2f));
    float pos[12];
    const float sg[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int k = 0; k < 4; k++) {
        sp_v3 q = sp_v3_add(o, sp_v3_add(sp_v3_scale(u, sg[k][0]), sp_v3_scale(v, sg[k][1])));
        pos[3 * k] = q.x; pos[3 * k + 1] = q.y; pos[3 * k + 2] = q.z;
    }
    const uint32_t tri[6] = {0, 1, 2, 0, 2, 3}; /* u x v = w: counter-clockwise seen from the camera */
    rt_mesh_desc md;
    memset(&md, 0, sizeof md);
    md.num_vertices = 4;
    md.num_triangles = 2;
    md.positions = pos;
    md.triangles = tri;
    md.material = mi;
    md.label = SP_LABEL_BACKGROUND;
    return rt_scene_add_mesh(scene, &md, err) < 0 ? -1 : 0;
}

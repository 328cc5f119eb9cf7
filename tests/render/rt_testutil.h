/* rt_testutil: analytic test scenes for the render tests (spheres and planes as triangle
 * meshes, cameras looking at them), kept small so the tests stay fast under sanitizers. */
#ifndef RT_TESTUTIL_H
#define RT_TESTUTIL_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rt.h"
#include "sp_test.h"

#define TU_PI 3.14159265358979323846

typedef struct tu_mesh {
    int nv, nt;
    float *pos, *nrm, *uv;
    uint32_t *tri;
} tu_mesh;

static inline void tu_mesh_free(tu_mesh *m)
{
    free(m->pos); free(m->nrm); free(m->uv); free(m->tri);
    memset(m, 0, sizeof *m);
}

/* The presets the renderer once had as types (GLOSSY, SKIN, TEETH, WET) as generic LAYERED
 * materials with the same parameters: together they switch on every layered option (two lobes,
 * the grazing tint, a sharp lobe). */
enum tu_preset { TU_GLOSSY, TU_SKIN, TU_TEETH, TU_WET };

static inline rt_material tu_layered(enum tu_preset p)
{
    rt_material m = rt_material_default(RT_MAT_LAYERED);
    switch (p) {
    case TU_GLOSSY: break;
    case TU_SKIN:
        m.albedo[0] = 0.70f; m.albedo[1] = 0.48f; m.albedo[2] = 0.38f;
        m.roughness = 0.55f; m.roughness2 = 0.3f; m.lobe_mix = 0.15f;
        m.ior = 1.4f;
        m.grazing_tint[0] = 1.0f; m.grazing_tint[1] = 0.45f; m.grazing_tint[2] = 0.35f;
        m.grazing_strength = 0.6f;
        break;
    case TU_TEETH:
        m.albedo[0] = 0.85f; m.albedo[1] = 0.82f; m.albedo[2] = 0.72f;
        m.roughness = 0.35f; m.ior = 1.54f;
        m.grazing_tint[0] = 0.75f; m.grazing_tint[1] = 0.80f; m.grazing_tint[2] = 0.95f;
        m.grazing_strength = 0.4f;
        break;
    case TU_WET:
        m.albedo[0] = 0.60f; m.albedo[1] = 0.25f; m.albedo[2] = 0.25f;
        m.roughness = 0.2f; m.ior = 1.37f;
        break;
    }
    return m;
}

/* UV sphere of radius r at c, nu x nv quads, outward CCW triangles, analytic normals. */
static inline tu_mesh tu_sphere(const float c[3], float r, int nu, int nv)
{
    tu_mesh m;
    m.nv = (nu + 1) * (nv + 1);
    m.nt = 2 * nu * nv;
    m.pos = malloc(sizeof(float) * 3 * (size_t)m.nv);
    m.nrm = malloc(sizeof(float) * 3 * (size_t)m.nv);
    m.uv = malloc(sizeof(float) * 2 * (size_t)m.nv);
    m.tri = malloc(sizeof(uint32_t) * 3 * (size_t)m.nt);
    REQUIRE(m.pos && m.nrm && m.uv && m.tri, "oom");
    for (int j = 0; j <= nv; j++)
        for (int i = 0; i <= nu; i++) {
            double th = TU_PI * j / nv, ph = 2 * TU_PI * i / nu;
            double n[3] = {sin(th) * cos(ph), cos(th), -sin(th) * sin(ph)};
            int k = j * (nu + 1) + i;
            for (int a = 0; a < 3; a++) {
                m.nrm[3 * k + a] = (float)n[a];
                m.pos[3 * k + a] = (float)(c[a] + r * n[a]);
            }
            m.uv[2 * k] = (float)i / (float)nu;
            m.uv[2 * k + 1] = (float)j / (float)nv;
        }
    int t = 0;
    for (int j = 0; j < nv; j++)
        for (int i = 0; i < nu; i++) {
            uint32_t a = (uint32_t)(j * (nu + 1) + i), b = a + 1, d = a + (uint32_t)(nu + 1), e = d + 1;
            /* theta grows downwards, phi grows towards -z: (a, d, b) is CCW seen from outside */
            m.tri[3 * t] = a; m.tri[3 * t + 1] = d; m.tri[3 * t + 2] = b; t++;
            m.tri[3 * t] = b; m.tri[3 * t + 1] = d; m.tri[3 * t + 2] = e; t++;
        }
    return m;
}

/* Square plane z = z0 over [-h, h]^2 in x, y, facing +z (towards a camera at +z looking -z). */
static inline tu_mesh tu_plane_z(float z0, float h)
{
    tu_mesh m;
    m.nv = 4;
    m.nt = 2;
    m.pos = malloc(sizeof(float) * 12);
    m.nrm = NULL;
    m.uv = malloc(sizeof(float) * 8);
    m.tri = malloc(sizeof(uint32_t) * 6);
    REQUIRE(m.pos && m.uv && m.tri, "oom");
    float p[12] = {-h, -h, z0, h, -h, z0, h, h, z0, -h, h, z0};
    float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    uint32_t tr[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m.pos, p, sizeof p);
    memcpy(m.uv, uv, sizeof uv);
    memcpy(m.tri, tr, sizeof tr);
    return m;
}

static inline int tu_add(rt_scene *s, const tu_mesh *m, int mat, uint16_t label, int normals,
                         const float *attrib)
{
    rt_mesh_desc d;
    memset(&d, 0, sizeof d);
    d.num_vertices = m->nv;
    d.num_triangles = m->nt;
    d.positions = m->pos;
    d.normals = normals ? m->nrm : NULL;
    d.uvs = m->uv;
    d.attrib = attrib;
    d.triangles = m->tri;
    d.material = mat;
    d.label = label;
    sp_err err;
    int id = rt_scene_add_mesh(s, &d, &err);
    REQUIRE(id >= 0, "%s", err.msg);
    return id;
}

/* Camera at (0, 0, dist) looking towards -z (world), y up in the world = up in the image. */
static inline rt_camera tu_camera(int w, int h, float f, float dist)
{
    rt_camera c;
    memset(&c, 0, sizeof c);
    c.width = w;
    c.height = h;
    c.fx = c.fy = f;
    c.cx = 0.5f * (float)w;
    c.cy = 0.5f * (float)h;
    /* camera x = world x, camera y = -world y (image down), camera z = -world z */
    c.R[0][0] = 1; c.R[1][1] = -1; c.R[2][2] = -1;
    c.t[0] = 0; c.t[1] = 0; c.t[2] = dist; /* x_c = R x_w + t: z_c = dist - z_w */
    return c;
}

#endif

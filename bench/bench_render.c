/* bench_render: speed and noise of the path tracer on a head-like scene.
 *
 * Loads the ICT-FaceKit neutral mesh straight from its OBJ (a minimal reader: v and f records,
 * polygons fanned, one material per usemtl part; normals by area-weighted averaging), gives
 * each part its material (skin, wet gums/tongue, teeth, eyeball under a refracting cornea,
 * thin tear line), lights it with a Blender studio HDRI and renders at 256x256 and 512x512 with
 * 16 and 64 spp. Prints, per image: seconds (median of runs), Mrays/s, the ratio to Embree's
 * raw single-ray throughput on the same scene (camera rays only, rtcIntersect1 on the same
 * pool: the practical upper bound), and the RMSE against a high-spp reference of the same view.
 * Also the BVH build choices (build quality, compact flag, refit vs rebuild), the HDRI
 * table build, and the cost of 20k random round/flat hair strands.
 *
 *   bench_render [--threads N] [--quick] [--png DIR]
 * --quick: fewer runs and a cheaper reference (a smoke run); --png: write the renders there. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "img.h"
#include "rt.h"
#include "rt_internal.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_rng.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* ---- minimal OBJ ---- */
typedef struct part {
    char name[64];
    int first_tri, ntri;
} part;

typedef struct objmesh {
    float *pos, *nrm;
    int nv;
    uint32_t *tri;
    int nt, cap;
    part parts[32];
    int nparts;
} objmesh;

static int obj_load(const char *path, objmesh *m, sp_err *err)
{
    char *txt;
    size_t len;
    if (sp_file_read_all(path, &txt, &len, err) != 0) return -1;
    memset(m, 0, sizeof *m);
    int capv = 1 << 15;
    m->pos = malloc(sizeof(float) * 3 * capv);
    m->cap = 1 << 16;
    m->tri = malloc(sizeof(uint32_t) * 3 * m->cap);
    char *line = txt;
    int lineno = 0;
    while (line && *line) {
        char *next = strchr(line, '\n');
        if (next) *next++ = 0;
        lineno++;
        if (line[0] == 'v' && line[1] == ' ') {
            if (m->nv == capv) { capv *= 2; m->pos = realloc(m->pos, sizeof(float) * 3 * capv); }
            float *p = m->pos + 3 * m->nv++;
            if (sscanf(line + 2, "%f %f %f", p, p + 1, p + 2) != 3) {
                free(txt);
                return sp_err_set(err, "%s:%d: expected 'v x y z'", path, lineno);
            }
        } else if (!strncmp(line, "usemtl ", 7)) {
            if (m->nparts < 32) {
                part *pt = &m->parts[m->nparts++];
                snprintf(pt->name, sizeof pt->name, "%s", line + 7);
                char *cr = strchr(pt->name, '\r');
                if (cr) *cr = 0;
                pt->first_tri = m->nt;
            }
        } else if (line[0] == 'f' && line[1] == ' ') {
            int idx[16], n = 0;
            char *s = line + 2;
            while (*s && n < 16) {
                while (*s == ' ') s++;
                if (!*s || *s == '\r') break;
                idx[n++] = atoi(s) - 1;
                while (*s && *s != ' ') s++;
            }
            for (int k = 1; k + 1 < n; k++) {
                if (m->nt == m->cap) { m->cap *= 2; m->tri = realloc(m->tri, sizeof(uint32_t) * 3 * m->cap); }
                m->tri[3 * m->nt] = idx[0];
                m->tri[3 * m->nt + 1] = idx[k];
                m->tri[3 * m->nt + 2] = idx[k + 1];
                m->nt++;
            }
        }
        line = next;
    }
    free(txt);
    for (int i = 0; i < m->nparts; i++)
        m->parts[i].ntri = (i + 1 < m->nparts ? m->parts[i + 1].first_tri : m->nt) - m->parts[i].first_tri;
    m->nrm = calloc((size_t)3 * m->nv, sizeof(float));
    for (int t = 0; t < m->nt; t++) {
        const float *a = m->pos + 3 * m->tri[3 * t], *b = m->pos + 3 * m->tri[3 * t + 1], *c = m->pos + 3 * m->tri[3 * t + 2];
        sp_v3 n = sp_v3_cross(sp_v3_make(b[0] - a[0], b[1] - a[1], b[2] - a[2]), sp_v3_make(c[0] - a[0], c[1] - a[1], c[2] - a[2]));
        for (int k = 0; k < 3; k++) {
            float *q = m->nrm + 3 * m->tri[3 * t + k];
            q[0] += n.x; q[1] += n.y; q[2] += n.z;
        }
    }
    for (int i = 0; i < m->nv; i++) {
        sp_v3 n = sp_v3_norm(sp_v3_make(m->nrm[3 * i], m->nrm[3 * i + 1], m->nrm[3 * i + 2]));
        m->nrm[3 * i] = n.x; m->nrm[3 * i + 1] = n.y; m->nrm[3 * i + 2] = n.z;
    }
    return 0;
}

/* ---- scene ---- */
typedef struct bench_scene {
    rt_scene *s;
    int mesh_id;
    int ntris;
} bench_scene;

static int add_head(rt_scene *s, const objmesh *m, sp_err *err)
{
    int32_t *tmat = malloc(sizeof(int32_t) * m->nt);
    uint16_t *tlab = malloc(sizeof(uint16_t) * m->nt);
    uint32_t *tri = malloc(sizeof(uint32_t) * 3 * m->nt);
    int nt = 0;
    /* skin, wet, teeth: the old SKIN / WET / TEETH presets as generic layered materials */
    rt_material skin = rt_material_default(getenv("BENCH_DIFFUSE") ? RT_MAT_DIFFUSE : RT_MAT_LAYERED);
    skin.albedo[0] = 0.70f; skin.albedo[1] = 0.48f; skin.albedo[2] = 0.38f;
    if (skin.type == RT_MAT_LAYERED) {
        skin.roughness = 0.55f; skin.roughness2 = 0.3f; skin.lobe_mix = 0.15f; skin.ior = 1.4f;
        skin.grazing_tint[0] = 1.0f; skin.grazing_tint[1] = 0.45f; skin.grazing_tint[2] = 0.35f;
        skin.grazing_strength = 0.6f;
    } else {
        skin.albedo[0] = skin.albedo[1] = skin.albedo[2] = 0.8f;
    }
    int mskin = rt_scene_add_material(s, &skin, err);
    rt_material wet = rt_material_default(RT_MAT_LAYERED);
    wet.albedo[0] = 0.60f; wet.albedo[1] = 0.25f; wet.albedo[2] = 0.25f;
    wet.roughness = 0.2f; wet.ior = 1.37f;
    int mwet = rt_scene_add_material(s, &wet, err);
    rt_material teeth = rt_material_default(RT_MAT_LAYERED);
    teeth.albedo[0] = 0.85f; teeth.albedo[1] = 0.82f; teeth.albedo[2] = 0.72f;
    teeth.roughness = 0.35f; teeth.ior = 1.54f;
    teeth.grazing_tint[0] = 0.75f; teeth.grazing_tint[1] = 0.80f; teeth.grazing_tint[2] = 0.95f;
    teeth.grazing_strength = 0.4f;
    int mteeth = rt_scene_add_material(s, &teeth, err);
    rt_material cornea = rt_material_default(RT_MAT_DIELECTRIC);
    int mcornea = rt_scene_add_material(s, &cornea, err);
    rt_material tear = rt_material_default(RT_MAT_DIELECTRIC);
    tear.flags |= RT_MATF_THIN;
    int mtear = rt_scene_add_material(s, &tear, err);
    for (int i = 0; i < m->nparts; i++) {
        const part *p = &m->parts[i];
        int mat = -1;
        uint16_t lab = SP_LABEL_SKIN;
        if (!strcmp(p->name, "M_Face")) mat = mskin;
        else if (!strcmp(p->name, "M_BackHead")) { mat = mskin; lab = SP_LABEL_NECK; }
        else if (!strcmp(p->name, "M_GumsTongue")) { mat = mwet; lab = SP_LABEL_GUMS; }
        else if (!strcmp(p->name, "M_Teeth")) { mat = mteeth; lab = SP_LABEL_TEETH; }
        else if (!strcmp(p->name, "M_ScleraLeft") || !strcmp(p->name, "M_ScleraRight")) { mat = mcornea; lab = 0; }
        else if (!strcmp(p->name, "M_LacrimalFluid")) { mat = mtear; lab = SP_LABEL_TEAR_LINE; }
        else if (!strcmp(p->name, "M_IrisLeft") || !strcmp(p->name, "M_IrisRight")) {
            /* plain sclera (render/ has no procedural iris any more) */
            rt_material eye = rt_material_default(RT_MAT_DIFFUSE);
            eye.albedo[0] = eye.albedo[1] = eye.albedo[2] = 0.75f;
            mat = rt_scene_add_material(s, &eye, err);
            lab = p->name[6] == 'L' ? SP_LABEL_IRIS_LEFT : SP_LABEL_IRIS_RIGHT;
        }
        if (mat < 0) continue; /* EyeBlend, EyeOcclusion, EyeLashes: blend layers / untextured strips */
        for (int t = p->first_tri; t < p->first_tri + p->ntri; t++) {
            memcpy(tri + 3 * nt, m->tri + 3 * t, 3 * sizeof(uint32_t));
            tmat[nt] = mat;
            tlab[nt] = lab;
            nt++;
        }
    }
    rt_mesh_desc d;
    memset(&d, 0, sizeof d);
    d.num_vertices = m->nv;
    d.num_triangles = nt;
    d.positions = m->pos;
    d.normals = m->nrm;
    d.attrib = m->pos;
    d.triangles = tri;
    d.tri_material = tmat;
    d.tri_label = tlab;
    int id = rt_scene_add_mesh(s, &d, err);
    free(tmat); free(tlab); free(tri);
    return id;
}

/* Random strands on the upper back of the head: roots on skull vertices above the ears,
 * growing along the normal and drooping under gravity. */
static int add_hair(rt_scene *s, const objmesh *m, int nstrands, enum rt_curve_shape shape, sp_err *err)
{
    const part *back = NULL;
    for (int i = 0; i < m->nparts; i++)
        if (!strcmp(m->parts[i].name, "M_BackHead")) back = &m->parts[i];
    if (!back) return sp_err_set(err, "no M_BackHead part");
    float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], m->pos[3 * i + k]);
            hi[k] = fmaxf(hi[k], m->pos[3 * i + k]);
        }
    float ycut = lo[1] + 0.70f * (hi[1] - lo[1]);
    int *roots = malloc(sizeof(int) * 3 * back->ntri);
    int nroots = 0;
    for (int t = back->first_tri; t < back->first_tri + back->ntri; t++) {
        int v = m->tri[3 * t];
        if (m->pos[3 * v + 1] > ycut) roots[nroots++] = v;
    }
    if (!nroots) { free(roots); return sp_err_set(err, "no scalp vertices"); }
    enum { NP = 12 };
    float *pts = malloc(sizeof(float) * 4 * NP * nstrands);
    int32_t *cnt = malloc(sizeof(int32_t) * nstrands);
    sp_rng r = sp_rng_make(2024, 1);
    for (int i = 0; i < nstrands; i++) {
        int v = roots[sp_rng_below(&r, (uint32_t)nroots)];
        sp_v3 p = sp_v3_make(m->pos[3 * v], m->pos[3 * v + 1], m->pos[3 * v + 2]);
        sp_v3 n = sp_v3_make(m->nrm[3 * v], m->nrm[3 * v + 1], m->nrm[3 * v + 2]);
        float len = 6.0f + 6.0f * sp_rng_f01(&r);
        sp_v3 dir = n;
        cnt[i] = NP;
        for (int k = 0; k < NP; k++) {
            float *q = pts + 4 * (i * NP + k);
            q[0] = p.x; q[1] = p.y; q[2] = p.z;
            q[3] = 0.004f;
            dir = sp_v3_norm(sp_v3_add(dir, sp_v3_make(0, -0.25f, 0)));
            p = sp_v3_add(p, sp_v3_scale(dir, len / NP));
        }
    }
    rt_material hair = rt_material_default(RT_MAT_HAIR);
    hair.eumelanin = 1.3f;
    int mh = rt_scene_add_material(s, &hair, err);
    rt_curves_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.num_strands = nstrands;
    cd.strand_points = cnt;
    cd.points = pts;
    cd.material = mh;
    cd.label = SP_LABEL_HAIR;
    cd.shape = shape;
    cd.basis = RT_CURVE_BSPLINE;
    int id = rt_scene_add_curves(s, &cd, err);
    free(pts); free(cnt); free(roots);
    return id;
}

static rt_camera head_camera(const objmesh *m, int w)
{
    float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], m->pos[3 * i + k]);
            hi[k] = fmaxf(hi[k], m->pos[3 * i + k]);
        }
    float c[3] = {0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]) + 2.0f, 0.5f * (lo[2] + hi[2])};
    rt_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = w;
    cam.fx = cam.fy = 1.9f * w; /* ~30 degree field of view */
    cam.cx = cam.cy = 0.5f * w;
    /* a camera 75 cm in front (+z), slightly to the side, looking at the head centre */
    sp_m3 R = sp_m3_mul(sp_m3_rot_y(0.35f), sp_m3_rot_x(-0.1f));
    /* base: camera x = world x, y = -world y, z = -world z; then yaw */
    sp_m3 base = {{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}};
    sp_m3 Rwc = sp_m3_mul(base, R);
    sp_v3 C = sp_v3_add(sp_v3_make(c[0], c[1], c[2]), sp_m3_apply(sp_m3_transpose(R), sp_v3_make(0, 0, 75.0f)));
    sp_v3 t = sp_v3_scale(sp_m3_apply(Rwc, C), -1.0f);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) cam.R[i][j] = Rwc.m[i][j];
    cam.t[0] = t.x; cam.t[1] = t.y; cam.t[2] = t.z;
    return cam;
}

/* ---- Embree raw single-ray throughput (camera rays, same scene, same pool) ---- */
typedef struct raw_ctx {
    const rt_scene *s;
    const rt_camera *cam;
    int spp;
    sp_v3 o;
} raw_ctx;

static void raw_job(void *vctx, int item, int thread)
{
    (void)thread;
    const raw_ctx *c = vctx;
    int w = c->cam->width;
    int y = item;
    for (int x = 0; x < w; x++)
        for (int k = 0; k < c->spp; k++) {
            sp_rng r = sp_rng_make(sp_hash3(1, (uint64_t)y * w + x, k), 7);
            float u = x + sp_rng_f01(&r), v = y + sp_rng_f01(&r);
            float xc = (u - c->cam->cx) / c->cam->fx, yc = (v - c->cam->cy) / c->cam->fy;
            const float(*R)[3] = c->cam->R;
            sp_v3 d = sp_v3_norm(sp_v3_make(R[0][0] * xc + R[1][0] * yc + R[2][0], R[0][1] * xc + R[1][1] * yc + R[2][1],
                                            R[0][2] * xc + R[1][2] * yc + R[2][2]));
            struct RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            struct RTCRayHit rh;
            memset(&rh, 0, sizeof rh);
            rh.ray.org_x = c->o.x; rh.ray.org_y = c->o.y; rh.ray.org_z = c->o.z;
            rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
            rh.ray.tfar = INFINITY;
            rh.ray.mask = 0xffffffffu;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(c->s->es, &ctx, &rh);
        }
}

static double raw_mrays(rt_scene *s, const rt_camera *cam, int spp)
{
    raw_ctx c = {s, cam, spp, sp_v3_make(0, 0, 0)};
    const float(*R)[3] = cam->R;
    c.o = sp_v3_make(-(R[0][0] * cam->t[0] + R[1][0] * cam->t[1] + R[2][0] * cam->t[2]),
                     -(R[0][1] * cam->t[0] + R[1][1] * cam->t[1] + R[2][1] * cam->t[2]),
                     -(R[0][2] * cam->t[0] + R[1][2] * cam->t[1] + R[2][2] * cam->t[2]));
    double t0 = now();
    rt_pool_run(&s->dev->pool, cam->height, raw_job, &c);
    double dt = now() - t0;
    return (double)cam->width * cam->height * spp / dt * 1e-6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* RMSE over the pixels fully covered by the head in the reference (the background is the
 * environment itself: its only noise is anti-aliasing), and the head's mean, for scale. */
static double rmse(const rt_frame *a, const rt_frame *ref, double *mean)
{
    size_t n = (size_t)a->width * a->height;
    double e = 0, m = 0;
    size_t cnt = 0;
    for (size_t i = 0; i < n; i++) {
        if (ref->alpha[i] < 1.0f) continue;
        for (int c = 0; c < 3; c++) {
            double d = a->rgb[3 * i + c] - ref->rgb[3 * i + c];
            e += d * d;
            m += ref->rgb[3 * i + c];
        }
        cnt += 3;
    }
    *mean = cnt ? m / cnt : 0;
    return cnt ? sqrt(e / cnt) : 0;
}

static void write_png(const char *dir, const char *name, const rt_frame *f, const col_display *disp)
{
    if (!dir || !disp) return;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    size_t n = (size_t)f->width * f->height;
    uint8_t *px = malloc(n * 3);
    col_display_apply(disp, f->rgb, NULL, (int)n, px);
    sp_err err;
    if (img_write_u8(path, f->width, f->height, 3, px, 0, &err) != 0) fprintf(stderr, "%s\n", err.msg);
    free(px);
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Median wall-clock seconds and Mrays/s; *cpu: median CPU seconds of the process (all threads),
 * which is what the render costs when the machine is shared and wall-clock is noisy. */
static double g_cpu;
static void render_timed(rt_scene *s, const rt_camera *cam, const rt_env *env, rt_settings st, int runs,
                         rt_frame *f, double *sec, double *mrays)
{
    sp_err err;
    double t[16], c[16];
    for (int r = 0; r < runs; r++) {
        double t0 = now(), c0 = cpu_now();
        if (rt_render(s, cam, env, &st, f, &err) != 0) { fprintf(stderr, "%s\n", err.msg); exit(1); }
        t[r] = now() - t0;
        c[r] = cpu_now() - c0;
    }
    qsort(t, (size_t)runs, sizeof t[0], cmp_d);
    qsort(c, (size_t)runs, sizeof c[0], cmp_d);
    *sec = t[runs / 2];
    g_cpu = c[runs / 2];
    *mrays = (double)f->rays / *sec * 1e-6;
}

int main(int argc, char **argv)
{
    int threads = 2, quick = 0, profile = 0;
    const char *pngdir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--png") && i + 1 < argc) pngdir = argv[++i];
        else if (!strcmp(argv[i], "--profile")) profile = 1;
    }
    sp_err err;
    const char *obj = "/work/shared/ict-facekit/FaceXModel/generic_neutral_mesh.obj.gz";
    const char *hdri = "/usr/share/blender/datafiles/studiolights/world/studio.exr";
    objmesh m;
    double t0 = now();
    if (obj_load(obj, &m, &err) != 0) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("mesh: %d vertices, %d triangles, %d parts (OBJ read %.3f s)\n", m.nv, m.nt, m.nparts, now() - t0);
    int w, h, ch;
    float *data;
    t0 = now();
    if (img_read_float(hdri, &w, &h, &ch, &data, &err) != 0) { fprintf(stderr, "%s\n", err.msg); return 1; }
    double t_read = now() - t0;
    float *rgb = malloc(sizeof(float) * 3 * w * h);
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++) rgb[3 * i + c] = data[ch * i + (ch >= 3 ? c : 0)];
    free(data);
    t0 = now();
    rt_env *env = rt_env_new_image(rgb, w, h, &err);
    double t_env = now() - t0;
    free(rgb);
    if (!env) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("hdri: %s %dx%d, read %.3f s, importance tables %.4f s\n", hdri, w, h, t_read, t_env);
    t0 = now();
    rt_device *dev = rt_device_new(threads, &err);
    if (!dev) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("device: %d threads, start %.3f s\n", rt_device_threads(dev), now() - t0);

    col_display *disp = pngdir ? col_display_new("aces", &err) : NULL;
    if (pngdir) sp_mkdirs(pngdir, &err);
    if (profile) { /* just the 256x256 16 spp render, for perf */
        rt_scene *s = rt_scene_new(dev, NULL, &err);
        add_head(s, &m, &err);
        rt_scene_commit(s, &err);
        rt_settings st = rt_settings_default();
        st.max_depth = 4;
        st.env_rotation_deg = 200.0f;
        st.spp = 16;
        if (getenv("BENCH_DEPTH")) st.max_depth = atoi(getenv("BENCH_DEPTH"));
        if (getenv("BENCH_STRATEGY")) st.strategy = (enum rt_strategy)atoi(getenv("BENCH_STRATEGY"));
        rt_camera cam = head_camera(&m, 256);
        rt_frame *f = rt_frame_new(256, 256, &err);
        double sec, mr;
        render_timed(s, &cam, env, st, 5, f, &sec, &mr);
        printf("256x256 16 spp: %.3f s (cpu %.3f s), %.2f Mrays/s, %llu rays\n", sec, g_cpu, mr, (unsigned long long)f->rays);
        if (getenv("BENCH_NOISE")) {
            rt_frame *ref = rt_frame_new(256, 256, &err);
            rt_settings rs = st;
            rs.spp = 512;
            rs.seed = 77;
            rt_render(s, &cam, env, &rs, ref, &err);
            double hm, e = rmse(f, ref, &hm);
            printf("head RMSE 16 spp vs 512 spp: %.4f (head mean %.4f, relative %.3f)\n", e, hm, e / hm);
            write_png(pngdir, "profile_16", f, disp);
            write_png(pngdir, "profile_ref", ref, disp);
            rt_frame_free(ref);
        }
        rt_frame_free(f);
        rt_scene_free(s);
        rt_device_free(dev);
        rt_env_free(env);
        col_display_free(disp);
        free(m.pos); free(m.nrm); free(m.tri);
        return 0;
    }
    /* BVH build choices */
    const char *qn[4] = {"low", "medium", "high", "dynamic"};
    for (int q = 0; q < 4; q++)
        for (int compact = 0; compact < 2; compact++) {
            rt_scene_opts o = {(enum rt_build)(q == 3 ? RT_BUILD_MEDIUM : q), compact, q == 3};
            rt_scene *s = rt_scene_new(dev, &o, &err);
            double ta = now();
            add_head(s, &m, &err);
            double tb = now();
            rt_scene_commit(s, &err);
            double tc = now();
            rt_camera cam = head_camera(&m, 256);
            double raw = raw_mrays(s, &cam, quick ? 4 : 16);
            printf("build %-6s compact %d: add %.4f s, commit %.4f s, raw camera rays %.2f Mrays/s\n", qn[q], compact,
                   tb - ta, tc - tb, raw);
            rt_scene_free(s);
        }
    /* refit vs rebuild for the next sample of the same topology */
    {
        rt_scene_opts o = {RT_BUILD_MEDIUM, 0, 1};
        rt_scene *s = rt_scene_new(dev, &o, &err);
        int id = add_head(s, &m, &err);
        rt_scene_commit(s, &err);
        float *p2 = malloc(sizeof(float) * 3 * m.nv);
        for (int i = 0; i < 3 * m.nv; i++) p2[i] = m.pos[i] * 1.01f;
        double ta = now();
        int reps = 10;
        for (int r = 0; r < reps; r++) {
            rt_scene_update_mesh(s, id, r % 2 ? m.pos : p2, NULL, &err);
            rt_scene_commit(s, &err);
        }
        double trefit = (now() - ta) / reps;
        rt_scene_free(s);
        o.dynamic = 0;
        ta = now();
        for (int r = 0; r < reps; r++) {
            rt_scene *s2 = rt_scene_new(dev, &o, &err);
            add_head(s2, &m, &err);
            rt_scene_commit(s2, &err);
            rt_scene_free(s2);
        }
        double trebuild = (now() - ta) / reps;
        printf("next sample: update+refit (dynamic scene) %.4f s, new scene+add+build %.4f s\n", trefit, trebuild);
        free(p2);
    }

    /* the renders */
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    add_head(s, &m, &err);
    rt_scene_commit(s, &err);
    rt_settings st = rt_settings_default();
    st.max_depth = 4;
    st.rr_depth = 3;
    st.env_rotation_deg = 200.0f;
    st.seed = 1;
    int sizes[2] = {256, 512}, spps[2] = {16, 64};
    int runs = quick ? 1 : 3;
    printf("\nrenders (max_depth %d, median of %d runs, %d threads):\n", st.max_depth, runs, rt_device_threads(dev));
    for (int si = 0; si < 2; si++) {
        int W = sizes[si];
        rt_camera cam = head_camera(&m, W);
        rt_frame *ref = rt_frame_new(W, W, &err), *f = rt_frame_new(W, W, &err);
        rt_settings rs = st;
        rs.spp = quick ? 128 : (W == 256 ? 1024 : 256);
        rs.seed = 999;
        double tr0 = now();
        rt_render(s, &cam, env, &rs, ref, &err);
        double tref = now() - tr0;
        double raw = raw_mrays(s, &cam, quick ? 4 : 16);
        char name[64];
        snprintf(name, sizeof name, "head_%d_ref", W);
        write_png(pngdir, name, ref, disp);
        for (int pi = 0; pi < 2; pi++) {
            rt_settings ss = st;
            ss.spp = spps[pi];
            double sec, mr, hm;
            render_timed(s, &cam, env, ss, runs, f, &sec, &mr);
            double e = rmse(f, ref, &hm);
            printf("  %dx%d %3d spp: %.3f s (cpu %.3f s), %.2f Mrays/s (%.0f%% shadow), raw camera rays %.2f Mrays/s, "
                   "ratio %.2f, head RMSE %.4f (head mean %.3f) vs %d spp ref (%.1f s)\n",
                   W, W, ss.spp, sec, g_cpu, mr, 100.0 * f->shadow_rays / f->rays, raw, mr / raw, e, hm,
                   rs.spp, tref);
            snprintf(name, sizeof name, "head_%d_%dspp", W, ss.spp);
            write_png(pngdir, name, f, disp);
        }
        rt_frame_free(ref);
        rt_frame_free(f);
    }
    rt_scene_free(s);

    /* hair cost */
    for (int shape = 0; shape < 2; shape++) {
        rt_scene_opts o = {RT_BUILD_MEDIUM, 1, 0};
        rt_scene *sh = rt_scene_new(dev, &o, &err);
        add_head(sh, &m, &err);
        double ta = now();
        if (add_hair(sh, &m, 20000, shape ? RT_CURVE_FLAT : RT_CURVE_ROUND, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double tb = now();
        rt_scene_commit(sh, &err);
        double tc = now();
        rt_camera cam = head_camera(&m, 256);
        rt_frame *f = rt_frame_new(256, 256, &err);
        double raw = raw_mrays(sh, &cam, quick ? 4 : 16);
        rt_settings ss = st;
        ss.spp = 64;
        double sec, mr;
        render_timed(sh, &cam, env, ss, quick ? 1 : 3, f, &sec, &mr);
        printf("hair 20k %s strands (compact): add %.3f s, build %.3f s; 256x256 64 spp %.3f s (cpu %.3f s), %.2f "
               "Mrays/s, raw %.2f Mrays/s\n", shape ? "flat" : "round", tb - ta, tc - tb, sec, g_cpu, mr, raw);
        write_png(pngdir, shape ? "head_hair_flat" : "head_hair_round", f, disp);
        rt_frame_free(f);
        rt_scene_free(sh);
    }
    col_display_free(disp);
    rt_device_free(dev);
    rt_env_free(env);
    free(m.pos); free(m.nrm); free(m.tri);
    return 0;
}

/* cmd_hair: `sphear-gen hair ...` - look at, import and export hairstyles.
 *
 *   hair styles                                  list named styles, facial hair, code dimensions
 *   hair render [--style NAME] [--facial F] [--identity SEED] [--sd S] [--yaw DEG]
 *               [--size N] [--spp N] [--strands N] [--melanin EU,PH] [--grey G]
 *               [--hdri NAME|PATH] [--style-file S.sph] [--flat] [--model M] -o out.png
 *   hair gallery [--size N] [--spp N] [--model M] -o DIR   a fixed set of styles x identities
 *   hair import FILE.hair [--scale M_PER_UNIT] [--z-up] [--offset X,Y,Z] [--res N] [--model M]
 *               -o style.sph
 *   hair export [--style NAME | --style-file S.sph] [--model M] -o out.sph|out.hair
 *
 * The render is a small scene of its own (head mesh, hair curves, a studio HDRI) so a person
 * can look at a style without a recipe; the dataset pipeline adds hair the same way: one
 * material per melanin bin, Catmull-Rom curves through the control points, labels per strand. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "pipeline.h"
#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_io.h"
#include "img.h"
#include "rt.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_rng.h"

typedef struct hair_opts {
    const char *style, *facial, *out, *model, *hdri, *style_file;
    uint64_t identity;
    float sd, yaw, eu, ph, grey;
    int size, spp, strands, flat;
} hair_opts;

static void model_path(const char *given, char *buf, size_t n)
{
    if (given) { snprintf(buf, n, "%s", given); return; }
    const char *env = getenv("SPHEAR_MODEL");
    if (env && *env) snprintf(buf, n, "%s", env);
    else snprintf(buf, n, "%s/assets/sphear-head.safetensors", SPHEAR_SOURCE_DIR);
}

static int hdri_path(const char *name, char *buf, size_t n)
{
    if (!name) name = "studio";
    if (strchr(name, '/') || strstr(name, ".exr") || strstr(name, ".hdr")) snprintf(buf, n, "%s", name);
    else snprintf(buf, n, "/usr/share/blender/datafiles/studiolights/world/%s.exr", name);
    return sp_path_exists(buf) ? 0 : -1;
}

/* ---- the scene ------------------------------------------------------------------------- */

enum { M_SKIN, M_SOCKET, M_MOUTH, M_TEETH, M_CORNEA, M_EYE_R, M_EYE_L, M_COUNT };

static int add_head(rt_scene *sc, const hm_head *h, sp_err *err)
{
    rt_material m[M_COUNT];
    /* the old SKIN / WET / TEETH presets as generic layered materials */
    m[M_SKIN] = rt_material_default(RT_MAT_LAYERED);
    m[M_SKIN].roughness = 0.55f; m[M_SKIN].roughness2 = 0.3f; m[M_SKIN].lobe_mix = 0.15f;
    m[M_SKIN].ior = 1.4f;
    m[M_SKIN].grazing_tint[0] = 1.0f; m[M_SKIN].grazing_tint[1] = 0.45f; m[M_SKIN].grazing_tint[2] = 0.35f;
    m[M_SKIN].grazing_strength = 0.6f;
    m[M_SKIN].albedo[0] = 0.56f; m[M_SKIN].albedo[1] = 0.38f; m[M_SKIN].albedo[2] = 0.30f;
    m[M_SOCKET] = m[M_SKIN];
    for (int k = 0; k < 3; k++) m[M_SOCKET].albedo[k] = m[M_SKIN].albedo[k] * 0.35f;
    m[M_MOUTH] = rt_material_default(RT_MAT_LAYERED);
    m[M_MOUTH].roughness = 0.2f; m[M_MOUTH].ior = 1.37f;
    m[M_MOUTH].albedo[0] = 0.1f; m[M_MOUTH].albedo[1] = 0.015f; m[M_MOUTH].albedo[2] = 0.015f;
    m[M_TEETH] = rt_material_default(RT_MAT_LAYERED);
    m[M_TEETH].albedo[0] = 0.85f; m[M_TEETH].albedo[1] = 0.82f; m[M_TEETH].albedo[2] = 0.72f;
    m[M_TEETH].roughness = 0.35f; m[M_TEETH].ior = 1.54f;
    m[M_TEETH].grazing_tint[0] = 0.75f; m[M_TEETH].grazing_tint[1] = 0.80f; m[M_TEETH].grazing_tint[2] = 0.95f;
    m[M_TEETH].grazing_strength = 0.4f;
    m[M_CORNEA] = rt_material_default(RT_MAT_DIELECTRIC);
    m[M_CORNEA].flags |= RT_MATF_AOV_TRANSPARENT;
    for (int e = 0; e < 2; e++) {
        rt_material *em = &m[e == HM_EYE_RIGHT ? M_EYE_R : M_EYE_L];
        /* plain sclera: render/ has no procedural iris any more (the dataset's eyes come from
         * the appearance maps' eye tile) */
        *em = rt_material_default(RT_MAT_DIFFUSE);
        em->albedo[0] = 0.8f; em->albedo[1] = 0.75f; em->albedo[2] = 0.7f;
    }
    int ids[M_COUNT];
    for (int i = 0; i < M_COUNT; i++)
        if ((ids[i] = rt_scene_add_material(sc, &m[i], err)) < 0) return -1;
    uint32_t *tris = malloc(sizeof(uint32_t) * 3 * (size_t)h->ntris);
    int32_t *mat = malloc(sizeof(int32_t) * (size_t)h->ntris);
    uint16_t *lab = malloc(sizeof(uint16_t) * (size_t)h->ntris);
    if (!tris || !mat || !lab) {
        free(tris); free(mat); free(lab);
        return sp_err_set(err, "hair render: out of memory");
    }
    int nk = 0;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t], id = -1;
        if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) id = ids[M_TEETH];
        else if (part == HM_PART_FACE || part == HM_PART_HEAD_NECK) id = ids[M_SKIN];
        else if (part == HM_PART_EYE_SOCKET_LEFT || part == HM_PART_EYE_SOCKET_RIGHT) id = ids[M_SOCKET];
        else if (part == HM_PART_MOUTH_SOCKET || part == HM_PART_GUMS_TONGUE) id = ids[M_MOUTH];
        else if (part == HM_PART_CORNEA_LEFT || part == HM_PART_CORNEA_RIGHT) id = ids[M_CORNEA];
        else if (part == HM_PART_EYEBALL_RIGHT) id = ids[M_EYE_R];
        else if (part == HM_PART_EYEBALL_LEFT) id = ids[M_EYE_L];
        if (id < 0) continue; /* lacrimal, ICT's eyelash strips: lashes are strands */
        memcpy(tris + 3 * nk, h->tris + 3 * t, 3 * sizeof(uint32_t));
        mat[nk] = id;
        lab[nk] = h->tri_label ? h->tri_label[t] : SP_LABEL_SKIN;
        nk++;
    }
    rt_mesh_desc md = {0};
    md.num_vertices = h->nverts;
    md.num_triangles = nk;
    md.positions = h->pos;
    md.normals = h->nrm;
    md.uvs = h->uv;
    md.attrib = h->tmpl;
    md.triangles = tris;
    md.tri_material = mat;
    md.tri_label = lab;
    int rc = rt_scene_add_mesh(sc, &md, err) < 0 ? -1 : 0;
    free(tris); free(mat); free(lab);
    return rc;
}

/* Hair strands as one curve set; one HAIR material per melanin bin (log-spaced eumelanin,
 * linear pheomelanin), so per-strand colour variation and grey strands survive. */
static void look_at(rt_camera *cam, int size, const float target[3], float yaw_deg, float pitch_deg, float dist,
                    float fov_deg)
{
    float yaw = yaw_deg * 3.14159265f / 180.f, pitch = pitch_deg * 3.14159265f / 180.f;
    float dir[3] = {sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch)};
    float pos[3] = {target[0] + dist * dir[0], target[1] + dist * dir[1], target[2] + dist * dir[2]};
    float zc[3] = {-dir[0], -dir[1], -dir[2]};
    float xc[3] = {zc[1] * 0 - zc[2] * 1, zc[2] * 0 - zc[0] * 0, zc[0] * 1 - zc[1] * 0}; /* zc x up */
    float l = sqrtf(xc[0] * xc[0] + xc[1] * xc[1] + xc[2] * xc[2]);
    for (int k = 0; k < 3; k++) xc[k] /= l;
    float yc[3] = {zc[1] * xc[2] - zc[2] * xc[1], zc[2] * xc[0] - zc[0] * xc[2], zc[0] * xc[1] - zc[1] * xc[0]};
    cam->width = cam->height = size;
    cam->fx = cam->fy = 0.5f * size / tanf(0.5f * fov_deg * 3.14159265f / 180.f);
    cam->cx = cam->cy = 0.5f * size;
    const float *rows[3] = {xc, yc, zc};
    for (int i = 0; i < 3; i++) {
        for (int k = 0; k < 3; k++) cam->R[i][k] = rows[i][k];
        cam->t[i] = -(rows[i][0] * pos[0] + rows[i][1] * pos[1] + rows[i][2] * pos[2]);
    }
}

static int render_one(const hair_opts *o, sp_err *err)
{
    char mp[4096], hp[4096];
    model_path(o->model, mp, sizeof mp);
    if (hdri_path(o->hdri, hp, sizeof hp)) return sp_err_set(err, "hair render: HDRI %s not found", hp);
    int style = hr_style_find(o->style ? o->style : "short");
    if (style < 0) return sp_err_set(err, "hair render: unknown style '%s' (see `sphear-gen hair styles`)", o->style);
    int facial = hr_facial_find(o->facial ? o->facial : "none");
    if (facial < 0) return sp_err_set(err, "hair render: unknown facial hair '%s'", o->facial);
    hm_model *model = NULL;
    hm_head *head = NULL;
    hr_head_view v = {0};
    hr_scalp *scalp = NULL;
    hr_face *face = NULL;
    hr_strands s = {0};
    hr_style st = {0};
    rt_device *dev = NULL;
    rt_scene *sc = NULL;
    rt_env *env = NULL;
    rt_frame *fr = NULL;
    col_display *disp = NULL;
    float *hdr = NULL;
    uint8_t *px = NULL;
    int rc = -1;
    if (hm_model_load(mp, &model, err)) goto done;
    if (!(head = hm_head_new(model))) { sp_err_set(err, "hair render: out of memory"); goto done; }
    hm_params hp_;
    hm_params_neutral(&hp_);
    if (o->identity) {
        sp_rng r = sp_rng_make(o->identity, sp_hash_str("hair-render-identity"));
        for (int i = 0; i < HM_N_IDENTITY; i++) hp_.identity[i] = (float)(o->sd * sp_rng_normal(&r));
    }
    if (hm_eval(model, &hp_, head, err)) goto done;
    if (hr_head_view_make(model, head, &v, err) || hr_scalp_build(&v.mesh, &scalp, err) ||
        hr_face_build(&v.mesh, &v.marks, &face, err))
        goto done;
    hr_params p;
    hr_params_default(&p, style);
    p.facial = facial;
    p.seed = o->identity + 1;
    if (o->strands > 0) p.strand_count = o->strands;
    if (o->eu >= 0.f) p.eumelanin = o->eu;
    if (o->ph >= 0.f) p.pheomelanin = o->ph;
    p.grey = o->grey;
    if (o->style_file) {
        hr_posed *posed = NULL;
        if (hr_style_load(o->style_file, &st, err) || hr_posed_build(scalp, &v.mesh, &posed, err)) goto done;
        memset(&s, 0, sizeof s);
        rc = hr_style_evaluate(&st, &p, scalp, posed, &s, err);
        if (!rc) rc = hr_face_evaluate(face, &p, posed, &s, err);
        hr_posed_free(posed);
        if (rc) goto done;
        rc = -1;
    } else if (hr_generate(&p, scalp, face, &v.mesh, &s, err)) {
        goto done;
    }
    {
        /* fewer, wider strands with the coverage of a full head (~100k strands at the root
         * radius): the LOD rule, so a 30k-strand style does not look thin */
        long nh = 0;
        for (int i = 0; i < s.nstrands; i++) nh += s.label[i] == SP_LABEL_HAIR;
        float widen = nh > 0 && nh < 100000 ? 100000.f / (float)nh : 1.f;
        if (widen > 4.f) widen = 4.f;
        for (int i = 0; i < s.nstrands; i++)
            if (s.label[i] == SP_LABEL_HAIR)
                for (int q = 0; q < s.count[i]; q++) s.radius[s.first[i] + q] *= widen;
    }
    if (!(dev = rt_device_new(0, err))) goto done;
    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    if (!(sc = rt_scene_new(dev, &so, err))) goto done;
    if (add_head(sc, head, err) || pl_add_strands(sc, &s, o->flat, RT_CURVE_CATMULL_ROM, err) || rt_scene_commit(sc, err)) goto done;
    int w, h, ch;
    if (img_read_float(hp, &w, &h, &ch, &hdr, err)) goto done;
    if (ch != 3) {
        float *rgb = malloc(sizeof(float) * 3 * (size_t)w * h);
        if (!rgb) { sp_err_set(err, "out of memory"); goto done; }
        for (long i = 0; i < (long)w * h; i++)
            for (int k = 0; k < 3; k++) rgb[i * 3 + k] = hdr[i * ch + (k < ch ? k : 0)];
        free(hdr);
        hdr = rgb;
    }
    if (!(env = rt_env_new_image(hdr, w, h, err))) goto done;
    rt_camera cam;
    float target[3] = {0.f, 0.005f, 0.01f};
    look_at(&cam, o->size, target, o->yaw, 8.f, 0.95f, 30.f);
    rt_settings set = rt_settings_default();
    set.spp = o->spp;
    set.max_depth = 8;
    set.clamp_indirect = 8.f;
    set.background = RT_BG_COLOR;
    set.bg_color[0] = set.bg_color[1] = set.bg_color[2] = 0.18f;
    set.key_irradiance[0] = set.key_irradiance[1] = set.key_irradiance[2] = 2.5f;
    set.key_dir[0] = 0.6f; set.key_dir[1] = 0.8f; set.key_dir[2] = 0.7f;
    if (!(fr = rt_frame_new(o->size, o->size, err))) goto done;
    if (rt_render(sc, &cam, env, &set, fr, err)) goto done;
    if (!(disp = col_display_new("srgb", err))) goto done;
    if (!(px = malloc(3 * (size_t)o->size * o->size))) { sp_err_set(err, "out of memory"); goto done; }
    col_display_apply(disp, fr->rgb, NULL, o->size * o->size, px);
    if (img_write_u8(o->out, o->size, o->size, 3, px, 0, err)) goto done;
    long nh = 0;
    for (int i = 0; i < s.nstrands; i++) nh += s.label[i] == SP_LABEL_HAIR;
    printf("%s: %s + %s, identity %llu (%.1f sd): %ld scalp strands, %d strands in all, %ld control points\n", o->out,
           hr_style_name(style), hr_facial_name(facial), (unsigned long long)o->identity, o->sd, nh, s.nstrands, s.npoints);
    fflush(stdout);
    rc = 0;
done:
    free(px);
    col_display_free(disp);
    rt_frame_free(fr);
    rt_env_free(env);
    free(hdr);
    rt_scene_free(sc);
    rt_device_free(dev);
    hr_style_free(&st);
    hr_strands_free(&s);
    hr_face_free(face);
    hr_scalp_free(scalp);
    hr_head_view_free(&v);
    if (head) hm_head_free(head);
    if (model) hm_model_free(model);
    return rc;
}

/* ---- import / export ------------------------------------------------------------------- */

static int with_template(const char *given, hm_model **model, hm_head **head, hr_head_view *v, hr_scalp **scalp,
                         sp_err *err)
{
    char mp[4096];
    model_path(given, mp, sizeof mp);
    *model = NULL;
    *head = NULL;
    *scalp = NULL;
    memset(v, 0, sizeof *v);
    if (hm_model_load(mp, model, err)) return -1;
    if (!(*head = hm_head_new(*model))) return sp_err_set(err, "out of memory");
    hm_params p;
    hm_params_neutral(&p);
    if (hm_eval(*model, &p, *head, err) || hr_head_view_make(*model, *head, v, err) ||
        hr_scalp_build(&v->mesh, scalp, err))
        return -1;
    return 0;
}

static void free_template(hm_model *model, hm_head *head, hr_head_view *v, hr_scalp *scalp)
{
    hr_scalp_free(scalp);
    hr_head_view_free(v);
    if (head) hm_head_free(head);
    if (model) hm_model_free(model);
}

static int ends_with(const char *s, const char *e)
{
    size_t a = strlen(s), b = strlen(e);
    return a >= b && !strcmp(s + a - b, e);
}

/* ---- command line ---------------------------------------------------------------------- */

static int usage(void)
{
    fprintf(stderr,
            "usage: sphear-gen hair styles\n"
            "       sphear-gen hair render [--style NAME] [--facial F] [--identity SEED] [--sd S] [--yaw DEG]\n"
            "              [--size N] [--spp N] [--strands N] [--melanin EU,PH] [--grey G] [--hdri NAME|PATH]\n"
            "              [--style-file S.sph] [--flat] [--model M] -o out.png\n"
            "       sphear-gen hair gallery [--size N] [--spp N] [--model M] -o DIR\n"
            "       sphear-gen hair import FILE.hair [--scale M_PER_UNIT] [--z-up] [--offset X,Y,Z] [--res N]\n"
            "              [--model M] -o style.sph\n"
            "       sphear-gen hair export [--style NAME | --style-file S.sph] [--model M] -o out.sph|out.hair\n");
    return CMD_EXIT_USAGE;
}

int cmd_hair(int argc, char **argv)
{
    if (argc < 2) return usage();
    const char *sub = argv[1];
    hair_opts o = {0};
    o.sd = 1.f;
    o.yaw = 35.f;
    o.eu = o.ph = -1.f;
    o.size = 512;
    o.spp = 32;
    const char *input = NULL;
    float scale = 0.01f, offset[3] = {0, 0, 0};
    int z_up = 0, res = 256;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
#define NEEDV() do { if (!val) { fprintf(stderr, "sphear-gen hair: %s needs a value\n", a); return CMD_EXIT_USAGE; } i++; } while (0)
        if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEEDV(); o.out = val; }
        else if (!strcmp(a, "--style")) { NEEDV(); o.style = val; }
        else if (!strcmp(a, "--style-file")) { NEEDV(); o.style_file = val; }
        else if (!strcmp(a, "--facial")) { NEEDV(); o.facial = val; }
        else if (!strcmp(a, "--identity")) { NEEDV(); o.identity = strtoull(val, NULL, 10); }
        else if (!strcmp(a, "--sd")) { NEEDV(); o.sd = strtof(val, NULL); }
        else if (!strcmp(a, "--yaw")) { NEEDV(); o.yaw = strtof(val, NULL); }
        else if (!strcmp(a, "--size")) { NEEDV(); o.size = atoi(val); }
        else if (!strcmp(a, "--spp")) { NEEDV(); o.spp = atoi(val); }
        else if (!strcmp(a, "--strands")) { NEEDV(); o.strands = atoi(val); }
        else if (!strcmp(a, "--grey")) { NEEDV(); o.grey = strtof(val, NULL); }
        else if (!strcmp(a, "--hdri")) { NEEDV(); o.hdri = val; }
        else if (!strcmp(a, "--model")) { NEEDV(); o.model = val; }
        else if (!strcmp(a, "--flat")) o.flat = 1;
        else if (!strcmp(a, "--melanin")) {
            NEEDV();
            if (sscanf(val, "%f,%f", &o.eu, &o.ph) != 2) { fprintf(stderr, "sphear-gen hair: --melanin EU,PH\n"); return CMD_EXIT_USAGE; }
        }
        else if (!strcmp(a, "--scale")) { NEEDV(); scale = strtof(val, NULL); }
        else if (!strcmp(a, "--z-up")) z_up = 1;
        else if (!strcmp(a, "--res")) { NEEDV(); res = atoi(val); }
        else if (!strcmp(a, "--offset")) {
            NEEDV();
            if (sscanf(val, "%f,%f,%f", &offset[0], &offset[1], &offset[2]) != 3) { fprintf(stderr, "sphear-gen hair: --offset X,Y,Z\n"); return CMD_EXIT_USAGE; }
        }
        else if (a[0] != '-' && !input) input = a;
        else { fprintf(stderr, "sphear-gen hair: unknown argument '%s'\n", a); return usage(); }
#undef NEEDV
    }
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (!strcmp(sub, "styles")) {
        printf("styles:");
        for (int i = 0; i < HR_STYLE_COUNT; i++) printf(" %s", hr_style_name(i));
        printf("\nfacial:");
        for (int i = 0; i < HR_FACIAL_COUNT; i++) printf(" %s", hr_facial_name(i));
        printf("\ncode (beta_h, %d dims):", HR_CODE_DIM);
        for (int i = 0; i < HR_CODE_DIM; i++) printf(" %d:%s", i, hr_code_name(i));
        printf("\n");
        return CMD_EXIT_OK;
    }
    if (!strcmp(sub, "render")) {
        if (!o.out) return usage();
        if (o.size < 16 || o.size > 8192 || o.spp < 1) { fprintf(stderr, "sphear-gen hair: bad --size/--spp\n"); return CMD_EXIT_USAGE; }
        if (render_one(&o, &err)) { fprintf(stderr, "sphear-gen hair render: %s\n", err.msg); return CMD_EXIT_FAIL; }
        return CMD_EXIT_OK;
    }
    if (!strcmp(sub, "gallery")) {
        if (!o.out) return usage();
        static const struct { const char *style, *facial; uint64_t id; float eu, ph, grey; } g[] = {
            {"short", "stubble", 1, 4.0f, 0.3f, 0.f}, {"bob", "none", 2, 0.4f, 0.6f, 0.f},
            {"long_wavy", "none", 3, 1.3f, 0.3f, 0.f}, {"curly", "none", 4, 2.5f, 1.5f, 0.f},
            {"afro", "none", 5, 8.0f, 0.2f, 0.f}, {"ponytail", "none", 6, 0.25f, 0.1f, 0.f},
            {"receding", "beard", 7, 1.0f, 0.2f, 0.6f}, {"bun", "none", 8, 0.6f, 2.5f, 0.f},
            {"side_part", "moustache", 9, 2.0f, 0.2f, 0.2f}, {"crew", "goatee", 10, 6.f, 0.3f, 0.f}};
        if (sp_mkdirs(o.out, &err)) { fprintf(stderr, "sphear-gen hair gallery: %s\n", err.msg); return CMD_EXIT_FAIL; }
        for (unsigned i = 0; i < sizeof g / sizeof *g; i++) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%02u_%s_%s.png", o.out, i, g[i].style, g[i].facial);
            hair_opts q = o;
            q.style = g[i].style;
            q.facial = g[i].facial;
            q.identity = g[i].id;
            q.eu = g[i].eu;
            q.ph = g[i].ph;
            q.grey = g[i].grey;
            q.out = path;
            if (render_one(&q, &err)) { fprintf(stderr, "sphear-gen hair gallery: %s\n", err.msg); return CMD_EXIT_FAIL; }
        }
        return CMD_EXIT_OK;
    }
    if (!strcmp(sub, "import")) {
        if (!input || !o.out) return usage();
        hm_model *model;
        hm_head *head;
        hr_head_view v;
        hr_scalp *scalp;
        hr_style st = {0};
        int used = 0, rc = CMD_EXIT_OK;
        hr_import_opts io;
        hr_import_opts_default(&io);
        io.scale = scale;
        io.z_up = z_up;
        io.res = res;
        memcpy(io.offset, offset, sizeof offset);
        if (with_template(o.model, &model, &head, &v, &scalp, &err) ||
            hr_hair_import(input, scalp, &v.mesh, &io, &st, &used, &err) || hr_style_save(o.out, &st, input, &err)) {
            fprintf(stderr, "sphear-gen hair import: %s\n", err.msg);
            rc = CMD_EXIT_INPUT;
        } else {
            printf("%s: %d strands fitted into a %dx%d texture (%ld texels grow hair)\n", o.out, used, st.res, st.res,
                   hr_style_count(&st, 0.5f));
        }
        hr_style_free(&st);
        free_template(model, head, &v, scalp);
        return rc;
    }
    if (!strcmp(sub, "export")) {
        if (!o.out) return usage();
        hm_model *model;
        hm_head *head;
        hr_head_view v;
        hr_scalp *scalp;
        hr_style st = {0};
        hr_strands s = {0};
        hr_posed *posed = NULL;
        int rc = CMD_EXIT_OK;
        hr_params p;
        int style = hr_style_find(o.style ? o.style : "short");
        if (style < 0) { fprintf(stderr, "sphear-gen hair export: unknown style '%s'\n", o.style); return CMD_EXIT_USAGE; }
        hr_params_default(&p, style);
        if (o.strands > 0) p.strand_count = o.strands;
        if (with_template(o.model, &model, &head, &v, &scalp, &err) ||
            (o.style_file ? hr_style_load(o.style_file, &st, &err) : hr_style_generate(&p, scalp, &v.mesh, 256, &st, &err))) {
            fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
            rc = CMD_EXIT_FAIL;
        } else if (ends_with(o.out, ".hair")) {
            p.points = 32;
            if (hr_posed_build(scalp, &v.mesh, &posed, &err) || hr_style_evaluate(&st, &p, scalp, posed, &s, &err)) {
                fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
                rc = CMD_EXIT_FAIL;
            } else {
                hr_polys pl = {s.nstrands, s.npoints, s.count, s.first, s.xyz, NULL};
                for (long q = 0; q < s.npoints * 3; q++) s.xyz[q] *= 100.f; /* .hair in centimetres */
                if (hr_hair_write(o.out, &pl, "sphear-gen hair export (cm, y up)", &err)) {
                    fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
                    rc = CMD_EXIT_FAIL;
                } else {
                    printf("%s: %d strands, %ld points (centimetres, y up)\n", o.out, s.nstrands, s.npoints);
                }
            }
        } else if (hr_style_save(o.out, &st, o.style_file ? o.style_file : hr_style_name(style), &err)) {
            fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
            rc = CMD_EXIT_FAIL;
        } else {
            printf("%s: %dx%d style texture\n", o.out, st.res, st.res);
        }
        hr_posed_free(posed);
        hr_strands_free(&s);
        hr_style_free(&st);
        free_template(model, head, &v, scalp);
        return rc;
    }
    return usage();
}

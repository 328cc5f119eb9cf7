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
 * The render is a scene of its own (the head with the plain material preset, the hair, a studio
 * HDRI and a key light) so a person can look at a style without a recipe. Head, strands,
 * widening and camera go through gen/scene as in the dataset (one HAIR material per melanin bin,
 * labels per strand); unlike the dataset (linear segments, SC_HAIR_BASIS, and a level of detail
 * for small faces) this close-up draws every strand as a Catmull-Rom curve through its control
 * points. The subcommands are one function each; cmd_hair parses the options and dispatches. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_io.h"
#include "img.h"
#include "rt.h"
#include "sc_camera.h"
#include "sc_env.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_paths.h"
#include "sp_rng.h"

typedef struct hair_opts {
    const char *style, *facial, *out, *model, *hdri, *style_file;
    uint64_t identity;
    float sd, yaw, eu, ph, grey;
    int size, spp, strands, flat;
} hair_opts;

/* The exit code of a failed subcommand: bad input (a model file, an HDRI, a style file) is 3. */

/* ---- render: head, strands, scene, image ----------------------------------------------- */

typedef struct hair_head {
    hm_model *model;
    hm_head *head;
    hr_head_view v;
    hr_scalp *scalp;
    hr_face *face;
} hair_head;

static void hair_head_free(hair_head *hh)
{
    hr_face_free(hh->face);
    hr_scalp_free(hh->scalp);
    hr_head_view_free(&hh->v);
    if (hh->head) hm_head_free(hh->head);
    if (hh->model) hm_model_free(hh->model);
    memset(hh, 0, sizeof *hh);
}

/* The head of --identity/--sd (neutral for identity 0) with its scalp and face roots. */
static int hair_head_make(const hair_opts *o, hair_head *hh, sp_err *err)
{
    char mp[4096];
    memset(hh, 0, sizeof *hh);
    if (sp_model_path(o->model, mp, sizeof mp, NULL, err) || hm_model_load(mp, &hh->model, err)) return -1;
    if (!(hh->head = hm_head_new(hh->model))) return sp_err_set(err, "hair render: out of memory");
    hm_params hp;
    hm_params_neutral(&hp);
    if (o->identity) {
        sp_rng r = sp_rng_make(o->identity, sp_hash_str("hair-render-identity"));
        for (int i = 0; i < HM_N_IDENTITY; i++) hp.identity[i] = (float)(o->sd * sp_rng_normal(&r));
    }
    if (hm_eval(hh->model, &hp, hh->head, err)) return -1;
    return hr_head_view_make(hh->model, hh->head, &hh->v, err) || hr_scalp_build(&hh->v.mesh, &hh->scalp, err) ||
                   hr_face_build(&hh->v.mesh, &hh->v.marks, &hh->face, err)
               ? -1
               : 0;
}

/* The strands of a named style (or a style file) with the command's overrides, widened to the
 * coverage of a full head (sc_hair_widen). No level of detail: the render is a close-up. */
static int hair_strands(const hair_opts *o, const hair_head *hh, int style, int facial, hr_strands *s, sp_err *err)
{
    hr_params p;
    hr_params_default(&p, style);
    p.facial = facial;
    p.seed = o->identity + 1;
    if (o->strands > 0) p.strand_count = o->strands;
    if (o->eu >= 0.f) p.eumelanin = o->eu;
    if (o->ph >= 0.f) p.pheomelanin = o->ph;
    p.grey = o->grey;
    memset(s, 0, sizeof *s);
    if (o->style_file) {
        hr_style st = {0};
        hr_posed *posed = NULL;
        int rc = hr_style_load(o->style_file, &st, err) || hr_posed_build(hh->scalp, &hh->v.mesh, &posed, err) ||
                         hr_style_evaluate(&st, &p, hh->scalp, posed, s, err) ||
                         hr_face_evaluate(hh->face, &p, posed, s, err)
                     ? -1
                     : 0;
        hr_posed_free(posed);
        hr_style_free(&st);
        if (rc) return -1;
    } else if (hr_generate(&p, hh->scalp, hh->face, &hh->v.mesh, s, err)) {
        return -1;
    }
    sc_hair_widen(s);
    return 0;
}

/* Renders the head (plain preset) with the strands as Catmull-Rom curves (through every
 * control point: this is a close-up; the dataset uses SC_HAIR_BASIS) under the HDRI and a key
 * light, and writes the sRGB PNG. */
static int hair_image(const hair_opts *o, const hm_head *head, const hr_strands *s, const char *hdri, sp_err *err)
{
    rt_device *dev = NULL;
    rt_scene *sc = NULL;
    sc_env *env = NULL;
    rt_frame *fr = NULL;
    col_display *disp = NULL;
    uint8_t *px = NULL;
    int rc = -1;
    if (!(dev = rt_device_new(0, err))) goto done;
    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    if (!(sc = rt_scene_new(dev, &so, err))) goto done;
    sc_head_desc hd = {head, NULL, NULL, s, o->flat, RT_CURVE_CATMULL_ROM};
    if (sc_add_head(sc, &hd, err) || rt_scene_commit(sc, err)) goto done;
    if (!(env = sc_env_load(hdri, 0, err))) goto done;
    rt_camera cam;
    sc_orbit view = {{0.f, 0.005f, 0.01f}, o->yaw, 8.f, 0.f, 0.95f, 30.f, {0.f, 0.f}};
    sc_camera_orbit(&cam, o->size, o->size, &view, NULL);
    rt_settings set = rt_settings_default();
    set.spp = o->spp;
    set.max_depth = 8;
    set.clamp_indirect = 8.f;
    set.background = RT_BG_COLOR;
    set.bg_color[0] = set.bg_color[1] = set.bg_color[2] = 0.18f;
    set.key_irradiance[0] = set.key_irradiance[1] = set.key_irradiance[2] = 2.5f;
    set.key_dir[0] = 0.6f;
    set.key_dir[1] = 0.8f;
    set.key_dir[2] = 0.7f;
    if (!(fr = rt_frame_new(o->size, o->size, err))) goto done;
    if (rt_render(sc, &cam, sc_env_rt(env), &set, fr, err)) goto done;
    if (!(disp = col_display_new("srgb", err))) goto done;
    if (!(px = malloc(3 * (size_t)o->size * (size_t)o->size))) { sp_err_set(err, "out of memory"); goto done; }
    col_display_apply(disp, fr->rgb, NULL, o->size * o->size, px);
    if (img_write_u8(o->out, o->size, o->size, 3, px, 0, err)) goto done;
    rc = 0;
done:
    free(px);
    col_display_free(disp);
    rt_frame_free(fr);
    sc_env_free(env);
    rt_scene_free(sc);
    rt_device_free(dev);
    return rc;
}

static int render_one(const hair_opts *o, sp_err *err)
{
    char hp[4096];
    if (sc_hdri_path(o->hdri ? o->hdri : "studio", NULL, 0, hp, sizeof hp, err)) return sp_err_prefix(err, "hair render");
    if (!sp_path_exists(hp)) return sp_err_input(err, "hair render: HDRI %s not found", hp);
    int style = hr_style_find(o->style ? o->style : "short");
    if (style < 0) return sp_err_set(err, "hair render: unknown style '%s' (see `sphear-gen hair styles`)", o->style);
    int facial = hr_facial_find(o->facial ? o->facial : "none");
    if (facial < 0) return sp_err_set(err, "hair render: unknown facial hair '%s'", o->facial);
    hair_head hh;
    hr_strands s = {0};
    int rc = -1;
    if (hair_head_make(o, &hh, err) || hair_strands(o, &hh, style, facial, &s, err) ||
        hair_image(o, hh.head, &s, hp, err))
        goto done;
    long nh = 0;
    for (int i = 0; i < s.nstrands; i++) nh += s.label[i] == SP_LABEL_HAIR;
    printf("%s: %s + %s, identity %llu (%.1f sd): %ld scalp strands, %d strands in all, %ld control points\n", o->out,
           hr_style_name(style), hr_facial_name(facial), (unsigned long long)o->identity, (double)o->sd, nh, s.nstrands,
           s.npoints);
    fflush(stdout);
    rc = 0;
done:
    hr_strands_free(&s);
    hair_head_free(&hh);
    return rc;
}

/* ---- import / export ------------------------------------------------------------------- */

static int with_template(const char *given, hm_model **model, hm_head **head, hr_head_view *v, hr_scalp **scalp,
                         sp_err *err)
{
    char mp[4096];
    *model = NULL;
    *head = NULL;
    *scalp = NULL;
    memset(v, 0, sizeof *v);
    if (sp_model_path(given, mp, sizeof mp, NULL, err) || hm_model_load(mp, model, err)) return -1;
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

/* Options of every subcommand (each reads the ones it documents). */
typedef struct hair_args {
    const char *sub, *input;
    hair_opts o;
    float scale, offset[3];
    int z_up, res;
} hair_args;

/* Returns -1 when the command line is bad (after saying why). */
static int parse_args(int argc, char **argv, hair_args *h)
{
    memset(h, 0, sizeof *h);
    h->sub = argv[1];
    hair_opts *o = &h->o;
    o->sd = 1.f;
    o->yaw = 35.f;
    o->eu = o->ph = -1.f;
    o->size = 512;
    o->spp = 32;
    h->scale = 0.01f;
    h->res = 256;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
#define NEEDV() do { if (!val) { fprintf(stderr, "sphear-gen hair: %s needs a value\n", a); return -1; } i++; } while (0)
        if (!strcmp(a, "-o") || !strcmp(a, "--out")) { NEEDV(); o->out = val; }
        else if (!strcmp(a, "--style")) { NEEDV(); o->style = val; }
        else if (!strcmp(a, "--style-file")) { NEEDV(); o->style_file = val; }
        else if (!strcmp(a, "--facial")) { NEEDV(); o->facial = val; }
        else if (!strcmp(a, "--identity")) { NEEDV(); o->identity = strtoull(val, NULL, 10); }
        else if (!strcmp(a, "--sd")) { NEEDV(); o->sd = strtof(val, NULL); }
        else if (!strcmp(a, "--yaw")) { NEEDV(); o->yaw = strtof(val, NULL); }
        else if (!strcmp(a, "--size")) { NEEDV(); o->size = atoi(val); }
        else if (!strcmp(a, "--spp")) { NEEDV(); o->spp = atoi(val); }
        else if (!strcmp(a, "--strands")) { NEEDV(); o->strands = atoi(val); }
        else if (!strcmp(a, "--grey")) { NEEDV(); o->grey = strtof(val, NULL); }
        else if (!strcmp(a, "--hdri")) { NEEDV(); o->hdri = val; }
        else if (!strcmp(a, "--model")) { NEEDV(); o->model = val; }
        else if (!strcmp(a, "--flat")) o->flat = 1;
        else if (!strcmp(a, "--melanin")) {
            NEEDV();
            if (sscanf(val, "%f,%f", &o->eu, &o->ph) != 2) { fprintf(stderr, "sphear-gen hair: --melanin EU,PH\n"); return -1; }
        }
        else if (!strcmp(a, "--scale")) { NEEDV(); h->scale = strtof(val, NULL); }
        else if (!strcmp(a, "--z-up")) h->z_up = 1;
        else if (!strcmp(a, "--res")) { NEEDV(); h->res = atoi(val); }
        else if (!strcmp(a, "--offset")) {
            NEEDV();
            if (sscanf(val, "%f,%f,%f", &h->offset[0], &h->offset[1], &h->offset[2]) != 3) { fprintf(stderr, "sphear-gen hair: --offset X,Y,Z\n"); return -1; }
        }
        else if (a[0] != '-' && !h->input) h->input = a;
        else { fprintf(stderr, "sphear-gen hair: unknown argument '%s'\n", a); usage(); return -1; }
#undef NEEDV
    }
    return 0;
}

static int hair_styles(void)
{
    printf("styles:");
    for (int i = 0; i < HR_STYLE_COUNT; i++) printf(" %s", hr_style_name(i));
    printf("\nfacial:");
    for (int i = 0; i < HR_FACIAL_COUNT; i++) printf(" %s", hr_facial_name(i));
    printf("\ncode (beta_h, %d dims):", HR_CODE_DIM);
    for (int i = 0; i < HR_CODE_DIM; i++) printf(" %d:%s", i, hr_code_name(i));
    printf("\n");
    return CMD_EXIT_OK;
}

static int hair_render(const hair_opts *o)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (!o->out) return usage();
    if (o->size < 16 || o->size > 8192 || o->spp < 1) { fprintf(stderr, "sphear-gen hair: bad --size/--spp\n"); return CMD_EXIT_USAGE; }
    if (render_one(o, &err)) { fprintf(stderr, "sphear-gen hair render: %s\n", err.msg); return cmd_exit_code(&err); }
    return CMD_EXIT_OK;
}

static int hair_gallery(const hair_opts *o)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (!o->out) return usage();
    static const struct { const char *style, *facial; uint64_t id; float eu, ph, grey; } g[] = {
        {"short", "stubble", 1, 4.0f, 0.3f, 0.f}, {"bob", "none", 2, 0.4f, 0.6f, 0.f},
        {"long_wavy", "none", 3, 1.3f, 0.3f, 0.f}, {"curly", "none", 4, 2.5f, 1.5f, 0.f},
        {"afro", "none", 5, 8.0f, 0.2f, 0.f}, {"ponytail", "none", 6, 0.25f, 0.1f, 0.f},
        {"receding", "beard", 7, 1.0f, 0.2f, 0.6f}, {"bun", "none", 8, 0.6f, 2.5f, 0.f},
        {"side_part", "moustache", 9, 2.0f, 0.2f, 0.2f}, {"crew", "goatee", 10, 6.f, 0.3f, 0.f}};
    if (sp_mkdirs(o->out, &err)) { fprintf(stderr, "sphear-gen hair gallery: %s\n", err.msg); return CMD_EXIT_FAIL; }
    for (unsigned i = 0; i < sizeof g / sizeof *g; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%02u_%s_%s.png", o->out, i, g[i].style, g[i].facial);
        hair_opts q = *o;
        q.style = g[i].style;
        q.facial = g[i].facial;
        q.identity = g[i].id;
        q.eu = g[i].eu;
        q.ph = g[i].ph;
        q.grey = g[i].grey;
        q.out = path;
        if (render_one(&q, &err)) { fprintf(stderr, "sphear-gen hair gallery: %s\n", err.msg); return cmd_exit_code(&err); }
    }
    return CMD_EXIT_OK;
}

static int hair_import(const hair_args *h)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (!h->input || !h->o.out) return usage();
    hm_model *model;
    hm_head *head;
    hr_head_view v;
    hr_scalp *scalp;
    hr_style st = {0};
    int used = 0, rc = CMD_EXIT_OK;
    hr_import_opts io;
    hr_import_opts_default(&io);
    io.scale = h->scale;
    io.z_up = h->z_up;
    io.res = h->res;
    memcpy(io.offset, h->offset, sizeof h->offset);
    if (with_template(h->o.model, &model, &head, &v, &scalp, &err) ||
        hr_hair_import(h->input, scalp, &v.mesh, &io, &st, &used, &err) || hr_style_save(h->o.out, &st, h->input, &err)) {
        fprintf(stderr, "sphear-gen hair import: %s\n", err.msg);
        rc = CMD_EXIT_INPUT;
    } else {
        printf("%s: %d strands fitted into a %dx%d texture (%ld texels grow hair)\n", h->o.out, used, st.res, st.res,
               hr_style_count(&st, 0.5f));
    }
    hr_style_free(&st);
    free_template(model, head, &v, scalp);
    return rc;
}

static int hair_export(const hair_opts *o)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (!o->out) return usage();
    hm_model *model;
    hm_head *head;
    hr_head_view v;
    hr_scalp *scalp;
    hr_style st = {0};
    hr_strands s = {0};
    hr_posed *posed = NULL;
    int rc = CMD_EXIT_OK;
    hr_params p;
    int style = hr_style_find(o->style ? o->style : "short");
    if (style < 0) { fprintf(stderr, "sphear-gen hair export: unknown style '%s'\n", o->style); return CMD_EXIT_USAGE; }
    hr_params_default(&p, style);
    if (o->strands > 0) p.strand_count = o->strands;
    if (with_template(o->model, &model, &head, &v, &scalp, &err) ||
        (o->style_file ? hr_style_load(o->style_file, &st, &err) : hr_style_generate(&p, scalp, &v.mesh, 256, &st, &err))) {
        fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
        rc = cmd_exit_code(&err);
    } else if (ends_with(o->out, ".hair")) {
        p.points = 32;
        if (hr_posed_build(scalp, &v.mesh, &posed, &err) || hr_style_evaluate(&st, &p, scalp, posed, &s, &err)) {
            fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
            rc = cmd_exit_code(&err);
        } else {
            hr_polys pl = {s.nstrands, s.npoints, s.count, s.first, s.xyz, NULL};
            for (long q = 0; q < s.npoints * 3; q++) s.xyz[q] *= 100.f; /* .hair in centimetres */
            if (hr_hair_write(o->out, &pl, "sphear-gen hair export (cm, y up)", &err)) {
                fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
                rc = cmd_exit_code(&err);
            } else {
                printf("%s: %d strands, %ld points (centimetres, y up)\n", o->out, s.nstrands, s.npoints);
            }
        }
    } else if (hr_style_save(o->out, &st, o->style_file ? o->style_file : hr_style_name(style), &err)) {
        fprintf(stderr, "sphear-gen hair export: %s\n", err.msg);
        rc = cmd_exit_code(&err);
    } else {
        printf("%s: %dx%d style texture\n", o->out, st.res, st.res);
    }
    hr_posed_free(posed);
    hr_strands_free(&s);
    hr_style_free(&st);
    free_template(model, head, &v, scalp);
    return rc;
}

int cmd_hair(int argc, char **argv)
{
    if (argc < 2) return usage();
    hair_args h;
    if (parse_args(argc, argv, &h)) return CMD_EXIT_USAGE;
    if (!strcmp(h.sub, "styles")) return hair_styles();
    if (!strcmp(h.sub, "render")) return hair_render(&h.o);
    if (!strcmp(h.sub, "gallery")) return hair_gallery(&h.o);
    if (!strcmp(h.sub, "import")) return hair_import(&h);
    if (!strcmp(h.sub, "export")) return hair_export(&h.o);
    return usage();
}

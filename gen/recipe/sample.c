/* sample: per-sample parameter draws into typed structs, and their exact JSON; see sample.h.
 *
 * The arithmetic that turns draws into engine parameters (appearance overrides, hair
 * multipliers, the principal point, the key light's direction) is the pipeline's former code,
 * moved here unchanged operation for operation, so datasets stay byte-identical.
 *
 * JSON: every section is a table of fields (name, type, offset), written and read by the same
 * loop, so writing and reading cannot drift apart. Numbers are printed in the shortest form that
 * reads back to the same double (or float). */
#include "sample.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sp_math.h"
#include "sp_paths.h"

#define SMP_SKIN_RES 512 /* appearance map resolution (see the pipeline's raster) */

/* ---- keys ------------------------------------------------------------------------------ */

/* Row of a key path; an unknown key is a programming error, fatal in every build. */
static int row_of(const char *key)
{
    const rcp_key *k = rcp_schema_find(key);
    if (!k) {
        fprintf(stderr, "sphear-gen: internal error: sample key '%s' is not in the recipe schema\n", key);
        abort();
    }
    return (int)(k - rcp_schema);
}

static const smp_draw_row *drawn_row(const smp_sample *s, const char *key)
{
    int i = row_of(key);
    if (!s->draws[i].drawn) {
        fprintf(stderr, "sphear-gen: internal error: sample key '%s' was not drawn\n", key);
        abort();
    }
    return &s->draws[i];
}

static double f_of(const smp_sample *s, const char *key) { return drawn_row(s, key)->value; }
static int flag_of(const smp_sample *s, const char *key) { return drawn_row(s, key)->value != 0.0; }
static const char *choice_of(const smp_sample *s, const char *key) { return drawn_row(s, key)->name; }

static sp_rng stream(const smp_sample *s, const char *purpose)
{
    return sp_rng_make(s->seed, sp_hash_str(purpose));
}

static float clamp01(double v) { return (float)(v < 0 ? 0 : v > 1 ? 1 : v); }

/* Copies src into dst[size], cut to fit (names here are far shorter than their buffers). */
static void copy_str(char *dst, size_t size, const char *src)
{
    size_t n = strlen(src);
    if (n >= size) n = size - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

/* ---- settings, init -------------------------------------------------------------------- */

void smp_settings(const rcp_recipe *r, smp_image *im, smp_outputs *o)
{
    memset(im, 0, sizeof *im);
    memset(o, 0, sizeof *o);
    im->width = (int)rcp_int(r, "image.width");
    im->height = (int)rcp_int(r, "image.height");
    im->spp = (int)rcp_int(r, "image.spp");
    im->max_depth = (int)rcp_int(r, "image.max_depth");
    copy_str(im->format, sizeof im->format, rcp_string(r, "image.format"));
    im->jpeg_quality = (int)rcp_int(r, "image.jpeg_quality");
    copy_str(im->view, sizeof im->view, rcp_string(r, "image.view"));
    im->denoise = rcp_bool(r, "image.denoise");
    im->noise_threshold = rcp_float(r, "image.noise_threshold");
    o->rgb = rcp_bool(r, "outputs.rgb");
    o->landmarks = rcp_bool(r, "outputs.landmarks");
    o->masks = rcp_bool(r, "outputs.masks");
    o->mask_behind_hair = rcp_bool(r, "outputs.mask_behind_hair");
    o->depth = rcp_bool(r, "outputs.depth");
    o->normals = rcp_bool(r, "outputs.normals");
    o->albedo = rcp_bool(r, "outputs.albedo");
    o->label_png = rcp_bool(r, "outputs.label_png");
    o->coco = rcp_bool(r, "outputs.coco");
    o->landmarks_68 = rcp_bool(r, "outputs.landmarks_68");
    copy_str(o->jaw_68, sizeof o->jaw_68, rcp_string(r, "outputs.jaw_68"));
}

int smp_init(smp_sample *s, const rcp_recipe *r, sp_err *err)
{
    memset(s, 0, sizeof *s);
    s->recipe = r;
    s->draws = calloc((size_t)rcp_schema_len, sizeof *s->draws);
    if (!s->draws) return sp_err_set(err, "out of memory");
    return 0;
}

void smp_free(smp_sample *s)
{
    free(s->draws);
    s->draws = NULL;
}

/* ---- drawing --------------------------------------------------------------------------- */

static int draw_head(smp_sample *s, uint64_t recipe_seed, sp_err *err)
{
    hm_params *p = &s->head;
    hm_params_neutral(p);
    int modes = (int)rcp_int(s->recipe, "head.identity_modes");
    double scale = f_of(s, "head.identity_scale");
    sp_rng id = stream(s, "head.identity");
    int64_t pool = rcp_int(s->recipe, "head.identity_pool");
    if (pool > 0) { /* the identity's own draws, shared by every sample showing it */
        uint64_t is = smp_identity_seed(recipe_seed, s->index % (uint64_t)pool);
        sp_rng sr = sp_rng_make(is, sp_hash_str("head.identity_scale"));
        scale = rcp_dist_sample(rcp_dist_get(s->recipe, "head.identity_scale"), &sr);
        s->draws[row_of("head.identity_scale")].value = scale; /* the params record it */
        id = sp_rng_make(is, sp_hash_str("head.identity"));
    }
    for (int k = 0; k < HM_N_IDENTITY; k++) {
        double z = sp_rng_normal(&id); /* always drawn, so modes does not shift the stream */
        p->identity[k] = k < modes ? (float)(z * scale) : 0.0f;
    }
    const char *expr = choice_of(s, "head.expression");
    copy_str(s->expression, sizeof s->expression, expr);
    float intensity = (float)f_of(s, "head.expression_intensity");
    if (!strcmp(expr, "random")) {
        sp_rng mix = stream(s, "head.expression.mix");
        double sparsity = f_of(s, "head.random_expression_sparsity");
        int max_active = 1 + (int)lrint((1.0 - sparsity) * 12.0);
        hm_expression_random(&mix, max_active, intensity, p->expression);
    } else if (hm_expression_preset(expr, intensity, p->expression, err)) {
        return sp_err_prefix(err, "head.expression");
    }
    p->head_yaw_deg = (float)f_of(s, "head.yaw_deg");
    p->head_pitch_deg = (float)f_of(s, "head.pitch_deg");
    p->head_roll_deg = (float)f_of(s, "head.roll_deg");
    p->gaze_yaw_deg = (float)f_of(s, "head.gaze_yaw_deg");
    p->gaze_pitch_deg = (float)f_of(s, "head.gaze_pitch_deg");
    p->blink = (float)f_of(s, "head.blink");
    p->pupil = (float)f_of(s, "head.pupil");
    return 0;
}

static void draw_camera(smp_sample *s)
{
    smp_camera *c = &s->camera;
    c->framing = strcmp(rcp_string(s->recipe, "camera.framing"), "face_fill") ? SMP_FRAMING_DISTANCE
                                                                               : SMP_FRAMING_FACE_FILL;
    c->face_fill = f_of(s, "camera.face_fill");
    c->distance_m = f_of(s, "camera.distance_m");
    c->yaw_deg = f_of(s, "camera.yaw_deg");
    c->pitch_deg = f_of(s, "camera.pitch_deg");
    c->roll_deg = f_of(s, "camera.roll_deg");
    c->fov_deg = f_of(s, "camera.fov_deg");
    sp_rng jr = stream(s, "camera.principal_point");
    float jit = (float)f_of(s, "camera.principal_jitter_px");
    float jx = jit * (2.0f * sp_rng_f01(&jr) - 1.0f), jy = jit * (2.0f * sp_rng_f01(&jr) - 1.0f);
    c->principal_offset_px[0] = jx;
    c->principal_offset_px[1] = jy;
    c->aperture_fstop = f_of(s, "camera.aperture_fstop");
    c->focus_offset_m = f_of(s, "camera.focus_offset_m");
    c->motion_blur_px = f_of(s, "camera.motion_blur_px");
    c->motion_blur_angle_deg = f_of(s, "camera.motion_blur_angle_deg");
}

static void draw_sensor(smp_sample *s)
{
    smp_sensor *n = &s->sensor;
    memset(n, 0, sizeof *n);
    n->exposure_ev = f_of(s, "sensor.exposure_ev");
    n->noise_shot = f_of(s, "sensor.noise_shot");
    n->noise_read = f_of(s, "sensor.noise_read");
    n->noise_seed = sp_hash2(s->seed, sp_hash_str("sensor.noise"));
    n->white_balance_kelvin = f_of(s, "sensor.white_balance_kelvin");
    n->white_balance_tint = f_of(s, "sensor.white_balance_tint");
    copy_str(n->response, sizeof n->response, choice_of(s, "sensor.response"));
    n->jpeg_quality = (int)lrint(f_of(s, "sensor.jpeg_quality"));
}

/* The appearance parameters T(beta_t) of a sample: chromophores drawn inside the sampled
 * Fitzpatrick type's band, then every parameter the recipe names set from the sample, then
 * the missing teeth, drawn once here (the maps and the geometry both use this draw). */
static int draw_appearance(smp_sample *s, sp_err *err)
{
    static const char *const types[] = {"I", "II", "III", "IV", "V", "VI"};
    smp_appearance *a = &s->appearance;
    ap_params *ap = &a->ap;
    const char *t = choice_of(s, "appearance.fitzpatrick");
    a->fitzpatrick = 3;
    for (int i = 0; i < 6; i++)
        if (!strcmp(t, types[i])) a->fitzpatrick = i + 1;
    memset(ap, 0, sizeof *ap);
    sp_rng rng = stream(s, "appearance.prior");
    if (ap_params_sample(a->fitzpatrick, &rng, ap, err)) return -1;
    ap->resolution = SMP_SKIN_RES;
    ap->age = (float)f_of(s, "appearance.age");
    ap->freckles = clamp01(f_of(s, "appearance.freckles"));
    ap->moles = clamp01(f_of(s, "appearance.moles"));
    ap->redness = clamp01(f_of(s, "appearance.redness"));
    ap->pores = clamp01(f_of(s, "appearance.pores"));
    ap->wrinkles = clamp01(f_of(s, "appearance.wrinkles"));
    if (flag_of(s, "appearance.makeup")) ap->lip_redness = fmaxf(ap->lip_redness, 0.85f);
    int iris = ap_iris_index(choice_of(s, "eyes.iris_color"));
    if (iris >= 0) ap->iris = iris;
    ap->sclera_redness = clamp01(f_of(s, "eyes.sclera_redness"));
    ap->teeth_yellowing = clamp01(f_of(s, "teeth.discoloration"));
    ap->teeth_staining = clamp01(0.5 * f_of(s, "teeth.discoloration"));
    ap->teeth_erosion = clamp01(f_of(s, "teeth.erosion"));
    ap->teeth_cavities = clamp01(f_of(s, "teeth.cavity_prob"));
    ap->teeth_missing = clamp01(f_of(s, "teeth.missing_prob"));
    ap_teeth_missing(ap->teeth_missing, sp_hash2(s->seed, sp_hash_str("teeth.missing")),
                     ap->teeth_missing_which);
    ap->teeth_missing_given = 1;
    a->maps_seed = sp_hash2(s->seed, sp_hash_str("appearance.maps"));
    return ap_params_check(ap, err);
}

/* Chiang concentrations from the recipe's 0..1 pigment scales: eumelanin 0.2 is blonde
 * (~0.3), 0.5 brown (~2), 0.9 near black (~6.5); pheomelanin 1 is strongly red (~3). */
static float eumelanin_conc(double x) { return (float)(8.0 * x * x); }
static float pheomelanin_conc(double x) { return (float)(3.0 * x); }

static int draw_hair(smp_sample *s, sp_err *err)
{
    const char *sname = choice_of(s, "hair.style"), *fname = choice_of(s, "hair.facial_hair");
    int style = hr_style_find(sname);
    int facial = hr_facial_find(!strcmp(fname, "full_beard") ? "beard" : fname);
    if (style < 0 || facial < 0)
        return sp_err_set(err, "hair: style '%s' or facial hair '%s' unknown to the hair generator",
                          sname, fname);
    hr_params *hp = &s->hair.p;
    hr_params_default(hp, style);
    hp->facial = facial;
    hp->seed = sp_hash2(s->seed, sp_hash_str("hair"));
    sp_rng code = stream(s, "hair.code");
    for (int k = 0; k < HR_CODE_DIM; k++) hp->code[k] = (float)sp_rng_normal(&code);
    hp->length *= (float)f_of(s, "hair.length_scale");
    hp->density = clamp01(hp->density * f_of(s, "hair.density"));
    hp->curl += (float)(0.008 * f_of(s, "hair.curl"));
    if (f_of(s, "hair.curl") > 0 && hp->curl_turns_per_m < 30) hp->curl_turns_per_m = 30;
    /* frizz and clumping: the recipe's defaults (0.1, 0.3) mean "as the style was designed" */
    hp->frizz = clamp01(hp->frizz + f_of(s, "hair.frizz") - 0.1);
    hp->clumping = clamp01(hp->clumping + f_of(s, "hair.clumping") - 0.3);
    hp->volume *= (float)f_of(s, "hair.volume");
    hp->gravity *= (float)f_of(s, "hair.gravity");
    hp->eumelanin = eumelanin_conc(f_of(s, "hair.eumelanin"));
    hp->pheomelanin = pheomelanin_conc(f_of(s, "hair.pheomelanin"));
    hp->grey = (float)f_of(s, "hair.grey");
    hp->brow_density = clamp01(f_of(s, "hair.eyebrow_density") * 0.5);
    return 0;
}

static const char *const source_names[] = {"hdri", "sky", "studio", NULL};

/* lighting.source and its sky_* / area_* keys; light k of the studio takes the k-th draw of each
 * area key's own stream (the first is the row's recorded draw). */
static void draw_lighting_sources(smp_sample *s)
{
    smp_lighting *l = &s->lighting;
    const char *src = choice_of(s, "lighting.source");
    l->source = !strcmp(src, "sky") ? SMP_LIGHT_SKY : !strcmp(src, "studio") ? SMP_LIGHT_STUDIO : SMP_LIGHT_HDRI;
    l->sky_sun_elevation_deg = (float)f_of(s, "lighting.sky_sun_elevation_deg");
    l->sky_sun_azimuth_deg = (float)f_of(s, "lighting.sky_sun_azimuth_deg");
    l->sky_turbidity = (float)f_of(s, "lighting.sky_turbidity");
    l->sky_ground_albedo = (float)f_of(s, "lighting.sky_ground_albedo");
    int n = (int)floor(f_of(s, "lighting.area_count") + 0.5);
    l->area_count = n < 1 ? 1 : (n > SMP_MAX_AREA ? SMP_MAX_AREA : n);
    static const char *const keys[6] = {"lighting.area_size_m", "lighting.area_distance_m",
                                        "lighting.area_elevation_deg", "lighting.area_azimuth_deg",
                                        "lighting.area_kelvin", "lighting.area_intensity"};
    float *dst[6] = {l->area_size_m, l->area_distance_m, l->area_elevation_deg, l->area_azimuth_deg,
                     l->area_kelvin, l->area_intensity};
    for (int i = 0; i < 6; i++) {
        const rcp_dist *d = rcp_dist_get(s->recipe, keys[i]);
        sp_rng r = stream(s, keys[i]);
        for (int k = 0; k < SMP_MAX_AREA; k++) dst[i][k] = k < l->area_count ? (float)rcp_dist_sample(d, &r) : 0.0f;
    }
    const rcp_dist *sd = rcp_dist_get(s->recipe, "lighting.area_shape");
    sp_rng sr = stream(s, "lighting.area_shape");
    for (int k = 0; k < SMP_MAX_AREA; k++) {
        const char *nm = k < l->area_count ? rcp_dist_choice_name(sd, rcp_dist_sample_choice(sd, &sr)) : "rect";
        l->area_sphere[k] = !strcmp(nm, "sphere") ? 1.0f : 0.0f;
    }
    double bc[3];
    rcp_floats(s->recipe, "lighting.area_backdrop_color", bc, 3);
    for (int k = 0; k < 3; k++) l->area_backdrop_color[k] = (float)bc[k];
}

static void draw_lighting(smp_sample *s)
{
    smp_lighting *l = &s->lighting;
    memset(l, 0, sizeof *l);
    copy_str(l->hdri, sizeof l->hdri, choice_of(s, "lighting.hdri"));
    sp_err e; /* a name that resolves to no file leaves hdri_path "" (the pipeline reports it;
                 a run checks every file up front, pl_check_inputs) */
    if (sp_path_is_pattern(l->hdri)) {
        /* a folder or glob: one file uniformly from the sorted matches, by the key's own
         * second stream (a named stream, so no other draw moves) */
        static const char *const exts[] = {".exr", ".hdr", NULL};
        char **list;
        int n;
        if (!sp_glob_files(l->hdri, exts, &list, &n, &e) && n > 0) {
            sp_rng fr = stream(s, "lighting.hdri.file");
            copy_str(l->hdri_path, sizeof l->hdri_path, list[sp_rng_below(&fr, (uint32_t)n)]);
        }
        sp_glob_free(list, n);
    } else if (rcp_hdri_resolve(s->recipe, l->hdri, l->hdri_path, sizeof l->hdri_path, &e)) {
        l->hdri_path[0] = '\0';
    }
    l->rotation_deg = f_of(s, "lighting.rotation_deg");
    l->exposure_ev = f_of(s, "lighting.exposure_ev");
    l->key_light = flag_of(s, "lighting.key_light");
    if (l->key_light) {
        sp_rng kr = stream(s, "lighting.key_dir");
        float az = (sp_rng_f01(&kr) * 2.0f - 1.0f) * 1.2f, el = 0.2f + 0.8f * sp_rng_f01(&kr);
        /* towards the light, around the camera's side of the head (cz: from the face centre
         * towards the camera, as the pipeline frames it) */
        float yaw = (float)s->camera.yaw_deg * SP_DEG2RAD, pitch = (float)s->camera.pitch_deg * SP_DEG2RAD;
        sp_v3 cz = sp_v3_make(sinf(yaw) * cosf(pitch), sinf(pitch), cosf(yaw) * cosf(pitch));
        sp_v3 up = sp_v3_make(0, 1, 0), side = sp_v3_norm(sp_v3_cross(up, cz));
        sp_v3 dir = sp_v3_add(sp_v3_add(sp_v3_scale(cz, cosf(az) * cosf(el)),
                                        sp_v3_scale(side, sinf(az) * cosf(el))),
                              sp_v3_scale(up, sinf(el)));
        l->key_dir[0] = dir.x;
        l->key_dir[1] = dir.y;
        l->key_dir[2] = dir.z;
        l->key_irradiance = (float)f_of(s, "lighting.key_intensity") * 3.0f;
    }
    l->cache_mb = (double)rcp_int(s->recipe, "lighting.cache_mb");
    draw_lighting_sources(s);
}

static const char *const bg_names[] = {"hdri", "color", "hdri_blur", "image", "texture", NULL};
static const char *const tex_names[] = {"noise", "stripes", "checks", "gradient", NULL};

static int name_index(const char *const *names, const char *s)
{
    for (int i = 0; names[i]; i++)
        if (!strcmp(names[i], s)) return i;
    return 0;
}

int smp_background_images(const rcp_recipe *r, char ***list, int *count, sp_err *err)
{
    static const char *const exts[] = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", NULL};
    *list = NULL;
    *count = 0;
    int n = rcp_strings_count(r, "background.images");
    for (int i = 0; i < n; i++) {
        char **m;
        int c;
        if (sp_glob_files(rcp_strings_item(r, "background.images", i), exts, &m, &c, err)) {
            sp_glob_free(*list, *count);
            *list = NULL;
            *count = 0;
            return -1;
        }
        char **all = realloc(*list, sizeof *all * (size_t)(*count + c + 1));
        if (!all) {
            sp_glob_free(m, c);
            sp_glob_free(*list, *count);
            *list = NULL;
            *count = 0;
            return sp_err_set(err, "out of memory");
        }
        memcpy(all + *count, m, sizeof *m * (size_t)c);
        free(m);
        *list = all;
        *count += c;
    }
    return 0;
}

static void draw_color(sp_rng *r, const double lo[3], const double hi[3], double out[3])
{
    for (int k = 0; k < 3; k++) out[k] = lo[k] + (hi[k] - lo[k]) * sp_rng_d01(r);
}

static void draw_background(smp_sample *s)
{
    smp_background *b = &s->background;
    memset(b, 0, sizeof *b);
    b->mode = name_index(bg_names, choice_of(s, "background.mode"));
    rcp_floats(s->recipe, "background.color", b->color, 3);
    double lo[3], hi[3];
    rcp_floats(s->recipe, "background.color_min", lo, 3);
    rcp_floats(s->recipe, "background.color_max", hi, 3);
    if (b->mode == SMP_BG_COLOR && flag_of(s, "background.color_random")) {
        sp_rng r = stream(s, "background.color_draw");
        draw_color(&r, lo, hi, b->color);
    } else if (b->mode == SMP_BG_TEXTURE) {
        sp_rng r = stream(s, "background.texture_draw");
        draw_color(&r, lo, hi, b->color);
        draw_color(&r, lo, hi, b->color2);
        b->angle_deg = 180.0 * sp_rng_d01(&r);
        b->texture_seed = ((uint64_t)sp_rng_u32(&r) << 32) | sp_rng_u32(&r);
        b->texture = name_index(tex_names, choice_of(s, "background.texture"));
        b->scale = f_of(s, "background.texture_scale");
    } else if (b->mode == SMP_BG_IMAGE) {
        char **list;
        int n;
        sp_err e; /* no file: image "" (pl_check_inputs refuses such a recipe up front) */
        if (!smp_background_images(s->recipe, &list, &n, &e) && n > 0) {
            sp_rng r = stream(s, "background.images.file");
            copy_str(b->image, sizeof b->image, list[sp_rng_below(&r, (uint32_t)n)]);
        }
        sp_glob_free(list, n);
        b->zoom = f_of(s, "background.image_zoom");
        sp_rng r = stream(s, "background.crop");
        b->crop_pos[0] = sp_rng_d01(&r);
        b->crop_pos[1] = sp_rng_d01(&r);
    }
}

int smp_draw(smp_sample *s, uint64_t recipe_seed, uint64_t index, sp_err *err)
{
    if (!s->recipe) return sp_err_set(err, "smp_draw: the sample has no recipe");
    s->index = index;
    s->seed = sp_hash2(recipe_seed, index);
    smp_settings(s->recipe, &s->image, &s->outputs);
    for (int i = 0; i < rcp_schema_len; i++) {
        const rcp_key *k = &rcp_schema[i];
        smp_draw_row *d = &s->draws[i];
        memset(d, 0, sizeof *d);
        if (k->kind != RCP_DIST && k->kind != RCP_CHOICE && k->kind != RCP_FLAG) continue;
        const rcp_dist *dist = rcp_dist_get(s->recipe, k->path);
        sp_rng rng = stream(s, k->path);
        if (k->kind == RCP_CHOICE) {
            int c = rcp_dist_sample_choice(dist, &rng);
            d->value = c;
            copy_str(d->name, sizeof d->name, rcp_dist_choice_name(dist, c));
        } else if (k->kind == RCP_FLAG) {
            d->value = rcp_dist_sample_flag(dist, &rng);
        } else {
            d->value = rcp_dist_sample(dist, &rng);
        }
        d->drawn = 1;
    }
    if (draw_head(s, recipe_seed, err)) return -1;
    draw_camera(s);
    if (draw_appearance(s, err) || draw_hair(s, err)) return -1;
    draw_lighting(s);
    draw_background(s);
    draw_sensor(s);
    return 0;
}

/* ---- JSON: field tables ---------------------------------------------------------------- */

typedef enum ftype { T_INT, T_U64, T_BOOL, T_DBL, T_FLT, T_STR, T_ENUM, T_HEX } ftype;

typedef struct field {
    const char *name;
    ftype t;
    size_t off;   /* in smp_sample */
    int n;        /* array length (1: a scalar) or string buffer size */
    const char *const *names; /* T_ENUM: NULL-terminated */
} field;

#define SM(m) offsetof(smp_sample, m)
#define SN(m) ((int)sizeof(((smp_sample *)0)->m))
#define F_INT(m, nm) {nm, T_INT, SM(m), 1, NULL}
#define F_BOOL(m, nm) {nm, T_BOOL, SM(m), 1, NULL}
#define F_DBL(m, nm, k) {nm, T_DBL, SM(m), k, NULL}
#define F_FLT(m, nm, k) {nm, T_FLT, SM(m), k, NULL}
#define F_STR(m, nm) {nm, T_STR, SM(m), SN(m), NULL}
#define F_ENUM(m, nm, names) {nm, T_ENUM, SM(m), 1, names}
#define F_HEX(m, nm) {nm, T_HEX, SM(m), 1, NULL}
#define F_END {NULL, T_INT, 0, 0, NULL}

static const char *const framing_names[] = {"face_fill", "distance", NULL};

static const field f_sample[] = {{"index", T_U64, SM(index), 1, NULL}, F_HEX(seed, "seed"), F_END};
static const field f_image[] = {
    F_INT(image.width, "width"), F_INT(image.height, "height"), F_INT(image.spp, "spp"),
    F_INT(image.max_depth, "max_depth"), F_STR(image.format, "format"),
    F_INT(image.jpeg_quality, "jpeg_quality"), F_STR(image.view, "view"),
    F_BOOL(image.denoise, "denoise"), F_DBL(image.noise_threshold, "noise_threshold", 1), F_END};
static const field f_camera[] = {
    F_ENUM(camera.framing, "framing", framing_names), F_DBL(camera.face_fill, "face_fill", 1),
    F_DBL(camera.distance_m, "distance_m", 1), F_DBL(camera.yaw_deg, "yaw_deg", 1),
    F_DBL(camera.pitch_deg, "pitch_deg", 1), F_DBL(camera.roll_deg, "roll_deg", 1),
    F_DBL(camera.fov_deg, "fov_deg", 1), F_FLT(camera.principal_offset_px, "principal_offset_px", 2),
    F_END};
/* camera members newer than f_camera: written in "camera" after it, optional on reading */
static const field f_camera_lens[] = {
    F_DBL(camera.aperture_fstop, "aperture_fstop", 1), F_DBL(camera.focus_offset_m, "focus_offset_m", 1),
    F_DBL(camera.motion_blur_px, "motion_blur_px", 1),
    F_DBL(camera.motion_blur_angle_deg, "motion_blur_angle_deg", 1), F_END};
static const field f_sensor[] = {
    F_DBL(sensor.exposure_ev, "exposure_ev", 1), F_DBL(sensor.noise_shot, "noise_shot", 1),
    F_DBL(sensor.noise_read, "noise_read", 1), F_HEX(sensor.noise_seed, "noise_seed"),
    F_DBL(sensor.white_balance_kelvin, "white_balance_kelvin", 1),
    F_DBL(sensor.white_balance_tint, "white_balance_tint", 1), F_STR(sensor.response, "response"),
    F_INT(sensor.jpeg_quality, "jpeg_quality"), F_END};
static const field f_head[] = {
    F_STR(expression, "expression"), F_FLT(head.head_yaw_deg, "yaw_deg", 1),
    F_FLT(head.head_pitch_deg, "pitch_deg", 1), F_FLT(head.head_roll_deg, "roll_deg", 1),
    F_FLT(head.gaze_yaw_deg, "gaze_yaw_deg", 1), F_FLT(head.gaze_pitch_deg, "gaze_pitch_deg", 1),
    F_FLT(head.blink, "blink", 1), F_FLT(head.pupil, "pupil", 1), F_END};
static const field f_appearance[] = {
    F_INT(appearance.fitzpatrick, "fitzpatrick"), F_HEX(appearance.maps_seed, "maps_seed"), F_END};
static const field f_hair[] = {
    F_FLT(hair.p.code, "code", HR_CODE_DIM), F_FLT(hair.p.length, "length", 1),
    F_FLT(hair.p.density, "density", 1), F_INT(hair.p.strand_count, "strand_count"),
    F_INT(hair.p.points, "points"), F_FLT(hair.p.curl, "curl", 1),
    F_FLT(hair.p.curl_turns_per_m, "curl_turns_per_m", 1), F_FLT(hair.p.clumping, "clumping", 1),
    F_FLT(hair.p.frizz, "frizz", 1), F_FLT(hair.p.part, "part", 1), F_FLT(hair.p.hairline, "hairline", 1),
    F_FLT(hair.p.volume, "volume", 1), F_FLT(hair.p.gravity, "gravity", 1),
    F_FLT(hair.p.eumelanin, "eumelanin", 1), F_FLT(hair.p.pheomelanin, "pheomelanin", 1),
    F_FLT(hair.p.grey, "grey", 1), F_FLT(hair.p.radius_m, "radius_m", 1),
    F_FLT(hair.p.facial_length, "facial_length", 1), F_FLT(hair.p.facial_density, "facial_density", 1),
    F_FLT(hair.p.brow_density, "brow_density", 1), F_FLT(hair.p.brow_length, "brow_length", 1),
    F_FLT(hair.p.lash_length, "lash_length", 1), F_HEX(hair.p.seed, "seed"), F_END};
static const field f_lighting[] = {
    F_STR(lighting.hdri, "hdri"), F_STR(lighting.hdri_path, "hdri_path"),
    F_DBL(lighting.rotation_deg, "rotation_deg", 1), F_DBL(lighting.exposure_ev, "exposure_ev", 1),
    F_BOOL(lighting.key_light, "key_light"), F_FLT(lighting.key_dir, "key_dir", 3),
    F_FLT(lighting.key_irradiance, "key_irradiance", 1),
    F_ENUM(lighting.source, "source", source_names),
    F_FLT(lighting.sky_sun_elevation_deg, "sky_sun_elevation_deg", 1),
    F_FLT(lighting.sky_sun_azimuth_deg, "sky_sun_azimuth_deg", 1),
    F_FLT(lighting.sky_turbidity, "sky_turbidity", 1), F_FLT(lighting.sky_ground_albedo, "sky_ground_albedo", 1),
    F_INT(lighting.area_count, "area_count"), F_FLT(lighting.area_sphere, "area_sphere", SMP_MAX_AREA),
    F_FLT(lighting.area_size_m, "area_size_m", SMP_MAX_AREA),
    F_FLT(lighting.area_distance_m, "area_distance_m", SMP_MAX_AREA),
    F_FLT(lighting.area_elevation_deg, "area_elevation_deg", SMP_MAX_AREA),
    F_FLT(lighting.area_azimuth_deg, "area_azimuth_deg", SMP_MAX_AREA),
    F_FLT(lighting.area_kelvin, "area_kelvin", SMP_MAX_AREA),
    F_FLT(lighting.area_intensity, "area_intensity", SMP_MAX_AREA),
    F_FLT(lighting.area_backdrop_color, "area_backdrop_color", 3), F_END};
static const field f_background[] = {
    F_ENUM(background.mode, "mode", bg_names), F_DBL(background.color, "color", 3), F_END};
static const field f_bg_image[] = {
    F_STR(background.image, "image"), F_DBL(background.zoom, "zoom", 1),
    F_DBL(background.crop_pos, "crop_pos", 2), F_END};
static const field f_bg_texture[] = {
    F_ENUM(background.texture, "texture", tex_names), F_DBL(background.color2, "color2", 3),
    F_DBL(background.scale, "scale", 1), F_DBL(background.angle_deg, "angle_deg", 1),
    F_HEX(background.texture_seed, "texture_seed"), F_END};
static const char *const bg_extra[] = {"image", "zoom", "crop_pos", "texture", "color2", "scale",
                                       "angle_deg", "texture_seed", NULL};

/* ---- JSON: writing --------------------------------------------------------------------- */

/* The shortest %.Ng that reads back to v. */
static void num_exact(jw *w, double v)
{
    if (!isfinite(v)) { jw_null(w); return; }
    char b[40];
    for (int p = 15; p <= 17; p++) {
        snprintf(b, sizeof b, "%.*g", p, v);
        if (strtod(b, NULL) == v) break;
    }
    jw_raw(w, b);
}

static void flt_exact(jw *w, float v)
{
    if (!isfinite(v)) { jw_null(w); return; }
    char b[40];
    for (int p = 6; p <= 9; p++) {
        snprintf(b, sizeof b, "%.*g", p, (double)v);
        if ((float)strtod(b, NULL) == v) break;
    }
    jw_raw(w, b);
}

static void hex_u64(jw *w, uint64_t v)
{
    char b[24];
    snprintf(b, sizeof b, "0x%016llx", (unsigned long long)v);
    jw_str(w, b);
}

static void write_field(jw *w, const char *base, const field *f)
{
    const char *p = base + f->off;
    int iv;
    jw_key(w, f->name);
    switch (f->t) {
    case T_INT: memcpy(&iv, p, sizeof iv); jw_int(w, iv); break;
    case T_U64: { uint64_t u; memcpy(&u, p, sizeof u); jw_int(w, (int64_t)u); break; }
    case T_BOOL: memcpy(&iv, p, sizeof iv); jw_bool(w, iv != 0); break;
    case T_ENUM: memcpy(&iv, p, sizeof iv); jw_str(w, f->names[iv]); break;
    case T_STR: jw_str(w, p); break;
    case T_HEX: { uint64_t u; memcpy(&u, p, sizeof u); hex_u64(w, u); break; }
    case T_DBL:
    case T_FLT:
        if (f->n > 1) jw_arr_begin(w);
        for (int k = 0; k < f->n; k++) {
            if (f->t == T_DBL) { double d; memcpy(&d, p + (size_t)k * sizeof d, sizeof d); num_exact(w, d); }
            else { float x; memcpy(&x, p + (size_t)k * sizeof x, sizeof x); flt_exact(w, x); }
        }
        if (f->n > 1) jw_arr_end(w);
        break;
    }
}

static void write_section(jw *w, const smp_sample *s, const char *name, const field *fs)
{
    jw_key(w, name);
    jw_obj_begin(w);
    for (const field *f = fs; f->name; f++) write_field(w, (const char *)s, f);
}

void smp_write_json(const smp_sample *s, jw *w)
{
    jw_obj_begin(w);
    for (int i = 0; i < rcp_schema_len; i++) {
        const smp_draw_row *d = &s->draws[i];
        if (!d->drawn) continue;
        const rcp_key *k = &rcp_schema[i];
        jw_key(w, k->path);
        if (k->kind == RCP_CHOICE) jw_str(w, d->name);
        else if (k->kind == RCP_FLAG) jw_bool(w, d->value != 0.0);
        else num_exact(w, d->value);
    }
    jw_key(w, "head.identity");
    jw_arr_begin(w);
    for (int k = 0; k < HM_N_IDENTITY; k++) flt_exact(w, s->head.identity[k]);
    jw_arr_end(w);
    jw_key(w, "head.expression_weights");
    jw_obj_begin(w);
    for (int k = 0; k < HM_N_EXPRESSION; k++) {
        if (s->head.expression[k] == 0.0f) continue;
        jw_key(w, hm_expression_name(k));
        flt_exact(w, s->head.expression[k]);
    }
    jw_obj_end(w);

    write_section(w, s, "sample", f_sample);
    jw_obj_end(w);
    write_section(w, s, "image", f_image);
    jw_obj_end(w);
    write_section(w, s, "camera", f_camera);
    for (const field *f = f_camera_lens; f->name; f++) write_field(w, (const char *)s, f);
    jw_obj_end(w);
    write_section(w, s, "head", f_head);
    jw_obj_end(w);

    const ap_params *ap = &s->appearance.ap;
    write_section(w, s, "appearance", f_appearance);
    for (const ap_param_info *f = ap_param_table(); f->name; f++) {
        const char *p = (const char *)ap + f->offset;
        jw_key(w, f->name);
        if (f->is_int) { int v; memcpy(&v, p, sizeof v); jw_int(w, v); }
        else { float v; memcpy(&v, p, sizeof v); flt_exact(w, v); }
    }
    jw_key(w, "missing_teeth");
    jw_arr_begin(w);
    for (int k = 0; k < AP_N_TEETH; k++)
        if (ap->teeth_missing_which[k]) jw_int(w, k);
    jw_arr_end(w);
    jw_obj_end(w);

    jw_key(w, "hair");
    jw_obj_begin(w);
    jw_key(w, "style");
    jw_str(w, hr_style_name(s->hair.p.style));
    jw_key(w, "facial");
    jw_str(w, hr_facial_name(s->hair.p.facial));
    for (const field *f = f_hair; f->name; f++) write_field(w, (const char *)s, f);
    jw_obj_end(w);

    write_section(w, s, "lighting", f_lighting);
    jw_obj_end(w);
    write_section(w, s, "background", f_background);
    /* the modes' own fields only where they apply: the other modes' annotations stay as before */
    const field *extra = s->background.mode == SMP_BG_IMAGE     ? f_bg_image
                         : s->background.mode == SMP_BG_TEXTURE ? f_bg_texture
                                                                : NULL;
    for (const field *f = extra; f && f->name; f++) write_field(w, (const char *)s, f);
    jw_obj_end(w);
    write_section(w, s, "sensor", f_sensor);
    jw_obj_end(w);
    jw_obj_end(w);
}

uint64_t smp_identity_seed(uint64_t recipe_seed, uint64_t id)
{
    return sp_hash2(recipe_seed ^ 0x6964656e74697479ull, id); /* "identity" */
}

/* ---- JSON: reading --------------------------------------------------------------------- */

static int read_field(const cJSON *obj, const char *sec, char *base, const field *f, sp_err *err)
{
    const cJSON *j = cJSON_GetObjectItemCaseSensitive(obj, f->name);
    char *p = base + f->off;
    if (!j) return sp_err_input(err, "params.%s.%s: missing", sec, f->name);
    int iv;
    switch (f->t) {
    case T_INT:
        if (!cJSON_IsNumber(j) || j->valuedouble != floor(j->valuedouble) || fabs(j->valuedouble) > 2e9)
            return sp_err_input(err, "params.%s.%s: expected an integer", sec, f->name);
        iv = (int)j->valuedouble;
        memcpy(p, &iv, sizeof iv);
        return 0;
    case T_U64: {
        if (!cJSON_IsNumber(j) || j->valuedouble != floor(j->valuedouble) || j->valuedouble < 0 ||
            j->valuedouble > 9007199254740992.0)
            return sp_err_input(err, "params.%s.%s: expected an integer >= 0", sec, f->name);
        uint64_t u = (uint64_t)j->valuedouble;
        memcpy(p, &u, sizeof u);
        return 0;
    }
    case T_BOOL:
        if (!cJSON_IsBool(j)) return sp_err_input(err, "params.%s.%s: expected true or false", sec, f->name);
        iv = cJSON_IsTrue(j);
        memcpy(p, &iv, sizeof iv);
        return 0;
    case T_ENUM:
        if (cJSON_IsString(j))
            for (iv = 0; f->names[iv]; iv++)
                if (!strcmp(f->names[iv], j->valuestring)) { memcpy(p, &iv, sizeof iv); return 0; }
        return sp_err_input(err, "params.%s.%s: expected one of the names (\"%s\", ...)", sec, f->name, f->names[0]);
    case T_STR:
        if (!cJSON_IsString(j) || strlen(j->valuestring) >= (size_t)f->n)
            return sp_err_input(err, "params.%s.%s: expected a string (shorter than %d bytes)", sec, f->name, f->n);
        memcpy(p, j->valuestring, strlen(j->valuestring) + 1);
        return 0;
    case T_HEX: {
        char *end = NULL;
        uint64_t u = cJSON_IsString(j) ? strtoull(j->valuestring, &end, 16) : 0;
        if (!end || end == j->valuestring || *end || strncmp(j->valuestring, "0x", 2))
            return sp_err_input(err, "params.%s.%s: expected a hex string \"0x...\"", sec, f->name);
        memcpy(p, &u, sizeof u);
        return 0;
    }
    case T_DBL:
    case T_FLT: {
        if (f->n > 1 && (!cJSON_IsArray(j) || cJSON_GetArraySize(j) != f->n))
            return sp_err_input(err, "params.%s.%s: expected an array of %d numbers", sec, f->name, f->n);
        for (int k = 0; k < f->n; k++) {
            const cJSON *e = f->n > 1 ? cJSON_GetArrayItem(j, k) : j;
            if (!cJSON_IsNumber(e)) return sp_err_input(err, "params.%s.%s: expected numbers", sec, f->name);
            if (f->t == T_DBL) memcpy(p + (size_t)k * sizeof(double), &e->valuedouble, sizeof(double));
            else { float x = (float)e->valuedouble; memcpy(p + (size_t)k * sizeof x, &x, sizeof x); }
        }
        return 0;
    }
    }
    return 0;
}

/* Every member of obj must be a field of fs (or one of extra). */
static int only_known(const cJSON *obj, const char *sec, const field *fs, const char *const *extra, sp_err *err)
{
    const cJSON *it;
    cJSON_ArrayForEach(it, obj) {
        int ok = 0;
        for (const field *f = fs; f->name && !ok; f++) ok = !strcmp(f->name, it->string);
        for (int k = 0; extra && extra[k] && !ok; k++) ok = !strcmp(extra[k], it->string);
        if (!ok) return sp_err_input(err, "params.%s.%s: unknown member", sec, it->string);
    }
    return 0;
}

static int read_section(const cJSON *root, smp_sample *s, const char *name, const field *fs,
                        const char *const *extra, const cJSON **out, sp_err *err)
{
    const cJSON *obj = cJSON_GetObjectItemCaseSensitive(root, name);
    if (!cJSON_IsObject(obj)) return sp_err_input(err, "params.%s: missing (an object)", name);
    for (const field *f = fs; f->name; f++)
        if (read_field(obj, name, (char *)s, f, err)) return -1;
    if (out) *out = obj;
    return only_known(obj, name, fs, extra, err);
}

static int read_appearance(const cJSON *obj, ap_params *ap, sp_err *err)
{
    for (const ap_param_info *f = ap_param_table(); f->name; f++) {
        const cJSON *j = cJSON_GetObjectItemCaseSensitive(obj, f->name);
        if (!cJSON_IsNumber(j)) return sp_err_input(err, "params.appearance.%s: missing (a number)", f->name);
        char *p = (char *)ap + f->offset;
        if (f->is_int) { int v = (int)j->valuedouble; memcpy(p, &v, sizeof v); }
        else { float v = (float)j->valuedouble; memcpy(p, &v, sizeof v); }
    }
    const cJSON *mt = cJSON_GetObjectItemCaseSensitive(obj, "missing_teeth"), *it;
    if (!cJSON_IsArray(mt)) return sp_err_input(err, "params.appearance.missing_teeth: missing (an array)");
    memset(ap->teeth_missing_which, 0, sizeof ap->teeth_missing_which);
    ap->teeth_missing_given = 1;
    cJSON_ArrayForEach(it, mt) {
        if (!cJSON_IsNumber(it) || it->valuedouble < 0 || it->valuedouble >= AP_N_TEETH ||
            it->valuedouble != floor(it->valuedouble))
            return sp_err_input(err, "params.appearance.missing_teeth: expected tooth numbers 0..%d", AP_N_TEETH - 1);
        ap->teeth_missing_which[(int)it->valuedouble] = 1;
    }
    if (ap_params_check(ap, err)) {
        sp_err_mark_input(err);
        return sp_err_prefix(err, "params");
    }
    return 0;
}

static int read_background(const cJSON *root, smp_sample *s, sp_err *err)
{
    const cJSON *obj = NULL;
    memset(&s->background, 0, sizeof s->background);
    if (read_section(root, s, "background", f_background, bg_extra, &obj, err)) return -1;
    const field *extra = s->background.mode == SMP_BG_IMAGE     ? f_bg_image
                         : s->background.mode == SMP_BG_TEXTURE ? f_bg_texture
                                                                : NULL;
    for (const field *f = extra; f && f->name; f++)
        if (read_field(obj, "background", (char *)s, f, err)) return -1;
    return 0;
}

static int read_hair(const cJSON *root, smp_sample *s, sp_err *err)
{
    static const char *const extra[] = {"style", "facial", NULL};
    const cJSON *obj = NULL;
    if (read_section(root, s, "hair", f_hair, extra, &obj, err)) return -1;
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(obj, "style");
    const cJSON *fa = cJSON_GetObjectItemCaseSensitive(obj, "facial");
    s->hair.p.style = cJSON_IsString(st) ? hr_style_find(st->valuestring) : -1;
    s->hair.p.facial = cJSON_IsString(fa) ? hr_facial_find(fa->valuestring) : -1;
    if (s->hair.p.style < 0) return sp_err_input(err, "params.hair.style: missing or not a style name");
    if (s->hair.p.facial < 0) return sp_err_input(err, "params.hair.facial: missing or not a facial hair name");
    return 0;
}

static int read_head(const cJSON *root, smp_sample *s, sp_err *err)
{
    hm_params_neutral(&s->head);
    if (read_section(root, s, "head", f_head, NULL, NULL, err)) return -1;
    const cJSON *id = cJSON_GetObjectItemCaseSensitive(root, "head.identity");
    if (!cJSON_IsArray(id) || cJSON_GetArraySize(id) != HM_N_IDENTITY)
        return sp_err_input(err, "params.head.identity: missing (an array of %d numbers)", HM_N_IDENTITY);
    for (int k = 0; k < HM_N_IDENTITY; k++) {
        const cJSON *e = cJSON_GetArrayItem(id, k);
        if (!cJSON_IsNumber(e)) return sp_err_input(err, "params.head.identity: expected numbers");
        s->head.identity[k] = (float)e->valuedouble;
    }
    const cJSON *ew = cJSON_GetObjectItemCaseSensitive(root, "head.expression_weights"), *it;
    if (!cJSON_IsObject(ew)) return sp_err_input(err, "params.head.expression_weights: missing (an object)");
    cJSON_ArrayForEach(it, ew) {
        int k = 0;
        while (k < HM_N_EXPRESSION && strcmp(hm_expression_name(k), it->string)) k++;
        if (k == HM_N_EXPRESSION || !cJSON_IsNumber(it))
            return sp_err_input(err, "params.head.expression_weights.%s: not an expression shape with a number", it->string);
        s->head.expression[k] = (float)it->valuedouble;
    }
    return 0;
}

/* The lens members of "camera" and the "sensor" section, both optional (absent: none). */
static int read_optional(const cJSON *obj, const char *sec, smp_sample *s, const field *fs, sp_err *err)
{
    for (const field *f = fs; f->name; f++)
        if (cJSON_GetObjectItemCaseSensitive(obj, f->name) && read_field(obj, sec, (char *)s, f, err)) return -1;
    return 0;
}

static int read_camera_sensor(const cJSON *root, smp_sample *s, sp_err *err)
{
    static const char *const lens_names[] = {"aperture_fstop", "focus_offset_m", "motion_blur_px",
                                             "motion_blur_angle_deg", NULL}; /* f_camera_lens */
    const cJSON *cam = NULL;
    s->camera.aperture_fstop = s->camera.focus_offset_m = 0;
    s->camera.motion_blur_px = s->camera.motion_blur_angle_deg = 0;
    if (read_section(root, s, "camera", f_camera, lens_names, &cam, err) ||
        read_optional(cam, "camera", s, f_camera_lens, err))
        return -1;
    memset(&s->sensor, 0, sizeof s->sensor);
    copy_str(s->sensor.response, sizeof s->sensor.response, "linear");
    const cJSON *sn = cJSON_GetObjectItemCaseSensitive(root, "sensor");
    if (!sn) return 0;
    if (!cJSON_IsObject(sn)) return sp_err_input(err, "params.sensor: expected an object");
    if (read_optional(sn, "sensor", s, f_sensor, err) || only_known(sn, "sensor", f_sensor, NULL, err)) return -1;
    static const char *const resp[] = {"linear", "contrast", "flat", "filmic", NULL};
    int ok = 0;
    for (int k = 0; resp[k]; k++) ok |= !strcmp(resp[k], s->sensor.response);
    if (!ok) return sp_err_input(err, "params.sensor.response: \"%s\", expected \"linear\", \"contrast\", \"flat\" or \"filmic\"", s->sensor.response);
    if (s->sensor.jpeg_quality < 0 || s->sensor.jpeg_quality > 100)
        return sp_err_input(err, "params.sensor.jpeg_quality: %d, expected 0..100", s->sensor.jpeg_quality);
    return 0;
}

static int check_settings(const smp_sample *s, sp_err *err)
{
    const smp_image *im = &s->image;
    if (rcp_check_int("image.width", im->width, err) || rcp_check_int("image.height", im->height, err) ||
        rcp_check_int("image.spp", im->spp, err) || rcp_check_int("image.max_depth", im->max_depth, err) ||
        rcp_check_int("image.jpeg_quality", im->jpeg_quality, err))
        return sp_err_prefix(err, "params.image");
    if (!(im->noise_threshold >= 0 && im->noise_threshold <= 1))
        return sp_err_input(err, "params.image.noise_threshold: %g, expected a number in [0, 1]", im->noise_threshold);
    if (strcmp(im->view, "srgb") && strcmp(im->view, "aces"))
        return sp_err_input(err, "params.image.view: \"%s\", expected \"srgb\" or \"aces\"", im->view);
    if (strcmp(im->format, "png") && strcmp(im->format, "jpeg") && strcmp(im->format, "exr"))
        return sp_err_input(err, "params.image.format: \"%s\", expected \"png\", \"jpeg\" or \"exr\"", im->format);
    return 0;
}

int smp_from_json(smp_sample *s, const char *text, size_t len, sp_err *err)
{
    cJSON *doc = cJSON_ParseWithLength(text, len);
    if (!doc) {
        const char *at = cJSON_GetErrorPtr();
        return sp_err_input(err, "params: not valid JSON (near byte %ld)",
                            at && at >= text && at <= text + len ? (long)(at - text) : -1L);
    }
    const cJSON *root = cJSON_GetObjectItemCaseSensitive(doc, "params");
    if (!root) root = doc;
    int rc = 0;
    /* which files a dataset writes is not part of a sample: the image and the landmarks */
    memset(&s->outputs, 0, sizeof s->outputs);
    s->outputs.rgb = s->outputs.landmarks = 1;
    copy_str(s->outputs.jaw_68, sizeof s->outputs.jaw_68, "facemesh");
    if (!cJSON_IsObject(root)) rc = sp_err_input(err, "params: expected an object");
    for (int i = 0; i < rcp_schema_len && !rc; i++) {
        const rcp_key *k = &rcp_schema[i];
        smp_draw_row *d = &s->draws[i];
        memset(d, 0, sizeof *d);
        const cJSON *j = cJSON_GetObjectItemCaseSensitive(root, k->path);
        if (!j) continue;
        if (k->kind == RCP_CHOICE && cJSON_IsString(j) && strlen(j->valuestring) < sizeof d->name) {
            copy_str(d->name, sizeof d->name, j->valuestring);
            d->value = -1;
        } else if (k->kind == RCP_FLAG && cJSON_IsBool(j)) {
            d->value = cJSON_IsTrue(j) ? 1.0 : 0.0;
        } else if (k->kind == RCP_DIST && cJSON_IsNumber(j)) {
            d->value = j->valuedouble;
        } else {
            rc = sp_err_input(err, "params.%s: not a drawn value of this key's kind", k->path);
            break;
        }
        d->drawn = 1;
    }
    static const char *const sections[] = {"head.identity", "head.expression_weights", "sample", "image",
                                           "camera", "head", "appearance", "hair",
                                           "lighting", "background", "sensor", NULL};
    const cJSON *it;
    if (!rc)
        cJSON_ArrayForEach(it, root) {
            int ok = rcp_schema_find(it->string) != NULL;
            for (int k = 0; sections[k] && !ok; k++) ok = !strcmp(sections[k], it->string);
            if (!ok) { rc = sp_err_input(err, "params.%s: unknown member", it->string); break; }
        }
    static const char *const ap_extra_base[] = {"missing_teeth", NULL};
    const char *ap_extra[64];
    int na = 0;
    for (const ap_param_info *f = ap_param_table(); f->name && na < 62; f++) ap_extra[na++] = f->name;
    ap_extra[na++] = ap_extra_base[0];
    ap_extra[na] = NULL;
    const cJSON *apo = NULL;
    if (!rc)
        rc = read_section(root, s, "sample", f_sample, NULL, NULL, err) ||
             read_section(root, s, "image", f_image, NULL, NULL, err) ||
             read_camera_sensor(root, s, err) || read_head(root, s, err) ||
             read_section(root, s, "appearance", f_appearance, ap_extra, &apo, err) ||
             read_appearance(apo, &s->appearance.ap, err) || read_hair(root, s, err) ||
             read_section(root, s, "lighting", f_lighting, NULL, NULL, err) ||
             read_background(root, s, err) || check_settings(s, err)
                 ? -1
                 : 0;
    cJSON_Delete(doc);
    return rc;
}

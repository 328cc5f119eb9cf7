/* sample: the parameters of sample i, from (recipe, recipe seed, i) alone, as typed structs.
 *
 * Every distribution key of the recipe schema is drawn from its own stream,
 * sp_rng_make(sample_seed, hash(key path)), where sample_seed = hash(recipe seed, i). So a
 * sample can be rebuilt alone (--only i), shards never interact, and adding a key to the
 * schema does not change the values drawn for the others. The identity vector, a random
 * expression mixture, the appearance prior, the hair code, the missing teeth, the principal
 * point and the key light's direction have their own named streams the same way.
 *
 * smp_draw is the only code that turns recipe keys into engine parameters: it fills plain
 * structs (settings, camera, head, appearance incl. the missing teeth, hair incl. the derived
 * code, lighting incl. the resolved HDRI and the key light's direction, background) that the
 * pipeline reads field by field. The raw draw of every schema row is kept as well (`draws`),
 * for the annotation. smp_write_json writes all of it with exact numbers and smp_from_json reads
 * it back, so a sample can be re-rendered from its annotation alone (`sphear-gen render
 * --params`). Key paths are resolved once here; an unknown key is a programming error and
 * aborts with its name in every build type (never a silent out-of-bounds read). */
#ifndef SAMPLE_H
#define SAMPLE_H

#include <stddef.h>
#include <stdint.h>

#include "ap.h"
#include "hm.h"
#include "hr_gen.h"
#include "jw.h"
#include "recipe.h"

/* What every sample of a recipe shares (not sampled): image and output settings. */
typedef struct smp_image {
    int width, height, spp, max_depth;
    char format[8];        /* "png", "jpeg", "exr" */
    int jpeg_quality;
    char view[8];          /* display transform: "srgb", "aces" */
    int denoise;           /* image.denoise */
    double noise_threshold; /* image.noise_threshold (0: fixed spp) */
} smp_image;

typedef struct smp_outputs {
    int rgb, landmarks, masks, mask_behind_hair, depth, normals, albedo, label_png, coco;
    int landmarks_68;
    char jaw_68[16];       /* "facemesh", "300w" */
} smp_outputs;

enum smp_framing { SMP_FRAMING_FACE_FILL, SMP_FRAMING_DISTANCE };

typedef struct smp_camera {
    int framing;                  /* enum smp_framing */
    double face_fill;             /* fraction of the image height brow to chin (face_fill) */
    double distance_m;            /* from the face centre (distance) */
    double yaw_deg, pitch_deg, roll_deg, fov_deg;
    float principal_offset_px[2]; /* principal point minus the image centre, drawn once */
    /* lens and shutter (0: the pinhole, still; see gen/scene/sc_camera.h) */
    double aperture_fstop;        /* f-number on the nominal full-frame sensor; 0 = pinhole */
    double focus_offset_m;        /* focus distance minus the face centre's depth */
    double motion_blur_px;        /* shake streak length at the image centre, pixels */
    double motion_blur_angle_deg; /* its direction in the image */
} smp_camera;

typedef struct smp_appearance {
    int fitzpatrick;              /* 1..6 */
    ap_params ap;                 /* what the appearance model is given, incl. the missing
                                     teeth (ap.teeth_missing_given = 1) */
    uint64_t maps_seed;           /* ap_generate's seed */
} smp_appearance;

typedef struct smp_hair {
    hr_params p;                  /* what the hair generator is given (style, facial hair,
                                     code, colour, frizz...; p.seed its seed) */
} smp_hair;

enum smp_light_source { SMP_LIGHT_HDRI = 0, SMP_LIGHT_SKY = 1, SMP_LIGHT_STUDIO = 2 };
#define SMP_MAX_AREA 4

typedef struct smp_lighting {
    char hdri[256];               /* the choice item: a studio-world name or a path */
    char hdri_path[1024];         /* the file it resolved to ("": none) */
    double rotation_deg, exposure_ev;
    int key_light;                /* 1: the key light is on */
    float key_dir[3];             /* world, towards the light (not normalised; 0 when off) */
    float key_irradiance;         /* per channel */
    double cache_mb;              /* lighting.cache_mb, a run setting (not in the JSON; 0 read
                                     back: the pipeline's default) */
    /* procedural sources (lighting.source, sky_*, area_*); drawn whatever the source */
    int source;                   /* enum smp_light_source */
    float sky_sun_elevation_deg, sky_sun_azimuth_deg, sky_turbidity, sky_ground_albedo;
    int area_count;               /* 1..SMP_MAX_AREA */
    /* per area light k < area_count (the k-th draw of each key's stream) */
    float area_sphere[SMP_MAX_AREA]; /* 1: sphere, 0: rectangle */
    float area_size_m[SMP_MAX_AREA], area_distance_m[SMP_MAX_AREA], area_elevation_deg[SMP_MAX_AREA],
        area_azimuth_deg[SMP_MAX_AREA], area_kelvin[SMP_MAX_AREA], area_intensity[SMP_MAX_AREA];
    float area_backdrop_color[3]; /* linear albedo */
} smp_lighting;

enum smp_bg_mode { SMP_BG_HDRI, SMP_BG_COLOR, SMP_BG_HDRI_BLUR, SMP_BG_IMAGE, SMP_BG_TEXTURE };
enum smp_bg_texture { SMP_TEX_NOISE, SMP_TEX_STRIPES, SMP_TEX_CHECKS, SMP_TEX_GRADIENT };

typedef struct smp_background {
    int mode;                     /* enum smp_bg_mode */
    double color[3];              /* linear RGB (mode color; mode texture: the first colour) */
    /* mode image (JSON "image", "zoom", "crop_pos"; written only in this mode). The crop:
     * the largest rectangle of the output's aspect inside the image, shrunk by 1/zoom, its
     * free range spanned by crop_pos (0: left/top, 1: right/bottom); sc_bg_crop */
    char image[1024];             /* the file drawn from background.images */
    double zoom;                  /* >= 1 */
    double crop_pos[2];           /* in [0, 1] */
    /* mode texture (JSON "texture", "color2", "scale", "angle_deg", "texture_seed") */
    int texture;                  /* enum smp_bg_texture */
    double color2[3];             /* the second colour, linear RGB */
    double scale;                 /* periods across the image height */
    double angle_deg;             /* orientation of stripes, checks, gradient */
    uint64_t texture_seed;        /* noise lattice */
} smp_background;

/* The camera's processing after the lens (image/img_sensor.h, in this order; all 0 /
 * "linear": none, today's images). */
typedef struct smp_sensor {
    double exposure_ev;
    double noise_shot, noise_read;  /* variance noise_shot x + noise_read^2 (linear) */
    uint64_t noise_seed;            /* the noise's hash seed (from the sample seed) */
    double white_balance_kelvin;    /* 0 = off */
    double white_balance_tint;
    char response[16];              /* "linear", "contrast", "flat", "filmic" */
    int jpeg_quality;               /* 0 = off, else 1..100 */
} smp_sensor;

/* One row's raw draw: a number (distributions, flags 0/1) or a name (choices). */
typedef struct smp_draw_row {
    int drawn;
    double value;
    char name[256];
} smp_draw_row;

typedef struct smp_sample {
    uint64_t index;
    uint64_t seed;                /* the sample's own seed (render seed; stream root) */
    smp_image image;
    smp_outputs outputs;
    smp_camera camera;
    hm_params head;               /* identity, expression weights, pose, gaze, blink, pupil */
    char expression[32];          /* the preset name ("random" for a mixture) */
    smp_appearance appearance;
    smp_hair hair;
    smp_lighting lighting;
    smp_background background;
    const rcp_recipe *recipe;     /* the recipe drawn from (NULL for a sample read from JSON) */
    smp_draw_row *draws;          /* [rcp_schema_len] */
    smp_sensor sensor;
} smp_sample;

/* The settings every sample of r shares. */
void smp_settings(const rcp_recipe *r, smp_image *image, smp_outputs *outputs);

/* Allocates the per-row arrays; r (which must outlive s) may be NULL for smp_from_json.
 * Caller frees with smp_free. */
int smp_init(smp_sample *s, const rcp_recipe *r, sp_err *err);
void smp_free(smp_sample *s);

/* Draws sample index of a run with the given recipe seed. Deterministic. Reads no file: an
 * HDRI name found in no folder of lighting.search_path leaves lighting.hdri_path "". */
int smp_draw(smp_sample *s, uint64_t recipe_seed, uint64_t index, sp_err *err);

/* Every file background.images matches (each item a file, folder or glob, sp_glob_files; in
 * item order, each item's matches sorted): what mode image draws from. *list malloc'd, caller
 * frees with sp_glob_free. -1 with err if a folder cannot be read. */
int smp_background_images(const rcp_recipe *r, char ***list, int *count, sp_err *err);

/* The seed of identity id of a run (head.identity_pool > 0): what the head's identity is drawn
 * from, and what the dataset's splits are drawn from, so an identity is in one split. */
uint64_t smp_identity_seed(uint64_t recipe_seed, uint64_t id);

/* Writes the sample as one object: "key.path": raw draw for every drawn schema row (as the
 * annotation always had them), "head.identity" (100 numbers), "head.expression_weights" (by ICT
 * name), and the typed parameters actually used: "sample", "image", "camera",
 * "head", "appearance" (every ap_params field and "teeth_missing", the dropped teeth), "hair"
 * (every hr_params field, "style"/"facial" by name, "code"), "lighting" (incl. "key_dir"),
 * "background", "sensor". Numbers are exact (they read back to the same bits). */
void smp_write_json(const smp_sample *s, jw *w);

/* Reads what smp_write_json wrote (text of that object, or of an annotation holding it as
 * "params") into s (smp_init'ed, any recipe). Unknown, missing or ill-typed members are
 * input errors naming the member (the camera's lens members and "sensor", newer than the
 * rest, may be absent: then no lens and no sensor effects, as such annotations were made). The output settings are not part of a sample's parameters
 * (two datasets of the same samples may write different files): s->outputs is set to the image
 * and the landmarks only. */
int smp_from_json(smp_sample *s, const char *text, size_t len, sp_err *err);

#endif

/* ap: procedural appearance T(beta_t) - skin, eyes, teeth, gums and tongue.
 *
 * No public, permissively licensed skin-texture set exists, so appearance is made here from
 * a small set of named parameters (or a 32-d code beta_t mapped onto them), deterministically
 * per seed. See docs/appearance.md for the model and its sources.
 *
 * Skin albedo comes from a two-layer chromophore model evaluated spectrally (380-780 nm, 10 nm steps):
 * an epidermis holding melanin (volume fraction, eumelanin/pheomelanin blend) over a dermis
 * holding blood (volume fraction, oxygenation); the reflectance spectrum is integrated against
 * the CIE 1931 observer under D65 and converted to linear Rec.709. Fitzpatrick types I-VI are
 * bands of that parameter space whose albedo falls in the ITA (individual typology angle)
 * classes of Chardon et al. 1991; ap_skin_type_range documents each band.
 *
 * Textures live in ICT-FaceKit's UV space, which is a row of UDIM-like unit tiles along u:
 * tile 0 face (and, separately, the eyeballs), 1 back of head and neck, 2 gums and tongue,
 * 3 teeth. Each map covers exactly one unit tile, so a renderer texture in REPEAT mode lines
 * up with the mesh UVs as they are. Map texels are computed from the template (neutral)
 * position rasterised into UV space once per model (ap_surface_raster), so spatial features
 * (redness on the cheeks, freckles over the nose, wrinkles at the eye corners) sit at
 * anatomical places and are continuous across UV seams: the noise is a function of 3D
 * template position, not of UV.
 *
 * Frame: the model's (metres; +y up, +z forward out of the face, +x the subject's left).
 * Images: row-major, row y covers v in [tile_v + y/h, tile_v + (y+1)/h) (row 0 at v = 0, as
 * rt_texture_new takes it with flip_v = 0). Albedo is linear Rec.709. Normal maps are tangent
 * space, OpenGL convention (+y = +v), encoded n*0.5+0.5; tangent = +u, bitangent = +v.
 *
 * Ownership: ap_surface_raster gives a raster the caller frees with ap_raster_free (one per
 * model, read-only after creation, shareable by threads); ap_generate fills an ap_maps the
 * caller frees with ap_maps_free. */
#ifndef AP_H
#define AP_H

#include <stddef.h>
#include <stdint.h>

#include "sp_err.h"
#include "sp_rng.h"

#define AP_CODE_DIM 32 /* beta_t, the paper's size */
#define AP_N_TEETH 32

/* ---- parameters ------------------------------------------------------------------------ */

enum ap_iris_color {
    AP_IRIS_BROWN = 0,
    AP_IRIS_DARK_BROWN,
    AP_IRIS_HAZEL,
    AP_IRIS_AMBER,
    AP_IRIS_GREEN,
    AP_IRIS_BLUE,
    AP_IRIS_GREY,
    AP_IRIS_COUNT
};
/* "brown", "dark_brown", "hazel", "amber", "green", "blue", "grey"; NULL past the end. */
const char *ap_iris_name(int c);
/* Index of a name, or -1. */
int ap_iris_index(const char *name);

/* Named appearance parameters. Every field has a documented range (ap_param_table); values
 * outside it are errors (ap_params_check, ap_generate). */
typedef struct ap_params {
    /* skin chromophores */
    float melanin;        /* epidermal melanin volume fraction [0.005, 0.50] */
    float eumelanin;      /* eumelanin share of melanin [0, 1] (rest pheomelanin) */
    float blood;          /* dermal blood volume fraction [0.002, 0.10] */
    float oxygenation;    /* blood oxygen saturation [0.5, 1] */
    /* spatial variation, all strengths in [0, 1] unless stated */
    float age;            /* years [10, 90]: wrinkles deepen, age spots, sallower skin */
    float redness;        /* cheeks, nose, ears flush */
    float lip_redness;    /* lips' colour strength */
    float eye_darkening;  /* darker (periorbital) eye surrounds */
    float freckles;       /* density of ephelides over cheeks, nose, forehead */
    float moles;          /* number of naevi = round(moles * 12) */
    float blotches;       /* low-frequency melanin/blood unevenness */
    float stubble;        /* shaved-beard shadow over the beard region */
    float pores;          /* pore depth in the normal map */
    float wrinkles;       /* extra wrinkle depth on top of what age gives */
    float oiliness;       /* shinier T-zone (lower roughness) */
    float roughness;      /* base skin roughness (GGX alpha = roughness^2) [0.25, 0.8] */
    /* eyes */
    int iris;             /* enum ap_iris_color */
    float sclera_redness; /* visible vessels */
    /* teeth */
    float teeth_shade;     /* base shade from bright (0) to dark (1), VITA-like spread */
    float teeth_yellowing; /* overall yellowing */
    float teeth_staining;  /* brown stains near the gums and between teeth */
    float teeth_erosion;   /* worn, translucent incisal edges */
    float teeth_cavities;  /* per-tooth probability of a carious lesion */
    float teeth_missing;   /* mean per-tooth probability of a missing tooth (see ap_teeth_missing) */
    /* which teeth are missing: teeth_missing_given = 0 draws them from teeth_missing and the
     * seed (ap_teeth_missing); 1 takes the caller's draw, teeth_missing_which[k] = 1 dropping
     * tooth k (a dataset sample draws them once, gen/recipe/sample.h). ap_generate copies
     * the result into ap_maps.teeth[k].missing. */
    int teeth_missing_given;
    uint8_t teeth_missing_which[AP_N_TEETH];
    /* output */
    int resolution;       /* skin map size (texels per side of the face tile) [64, 4096]; every
                             other tile gets min(res / 2, 512) */
} ap_params;

/* Median adult, Fitzpatrick III, brown eyes, no teeth problems, resolution 512. */
void ap_params_default(ap_params *p);

/* Parameter table for recipes and annotations. */
typedef struct ap_param_info {
    const char *name;
    size_t offset; /* of the float (or int, is_int) field in ap_params */
    float min, max;
    int is_int;
    const char *doc;
} ap_param_info;
/* NULL-name-terminated table, in struct order. */
const ap_param_info *ap_param_table(void);
/* Sets a named parameter; unknown names and out-of-range values are errors. */
int ap_param_set(ap_params *p, const char *name, double value, sp_err *err);
/* Reads a named parameter; -1 for an unknown name. */
int ap_param_get(const ap_params *p, const char *name, double *value);
/* All parameters within range? Errors name the parameter, its value and the range. */
int ap_params_check(const ap_params *p, sp_err *err);

/* Fitzpatrick type bands in chromophore space: melanin in [melanin_min, melanin_max],
 * eumelanin share in [eu_min, eu_max]; blood is free in [0.01, 0.05]. The resulting albedo's
 * ITA lies in [ita_min, ita_max] (degrees; Chardon et al. 1991 classes), checked by tests. */
typedef struct ap_skin_type {
    int type; /* 1..6 */
    float melanin_min, melanin_max, eu_min, eu_max;
    float ita_min, ita_max;
    const char *ita_class; /* "very light", "light", "intermediate", "tan", "brown", "dark" */
} ap_skin_type;
/* Band of type 1..6, or NULL. */
const ap_skin_type *ap_skin_type_range(int type);

/* Samples the skin chromophores of a Fitzpatrick type (1..6) within its band, and every other
 * parameter from a plausible adult prior (age 18-80, eye colours weighted by type), from rng.
 * Returns -1 for a type outside 1..6. */
int ap_params_sample(int fitzpatrick, sp_rng *rng, ap_params *p, sp_err *err);

/* beta_t: each of the 32 components is ~N(0,1); component k sets one parameter through the
 * normal CDF onto its range (table in docs/appearance.md; components 0-2 melanin (log scale),
 * eumelanin, blood). Fills every parameter but iris (set from component 20's quantile over the
 * colour set) and resolution (kept). Out-of-range codes are clamped to +-4. */
void ap_params_from_code(const float beta[AP_CODE_DIM], ap_params *p);

/* ---- skin colour ----------------------------------------------------------------------- */

/* Diffuse albedo (linear Rec.709, D65) of skin with these chromophores: the two-layer model
 * evaluated at 10 nm and integrated with the CIE 1931 2-degree observer. */
void ap_skin_albedo(float melanin, float eumelanin, float blood, float oxygenation, float rgb[3]);
/* Spectral diffuse reflectance at wavelength nm (380..780) of the same model. */
double ap_skin_reflectance(double nm, double melanin, double eumelanin, double blood, double oxygenation);
/* CIELAB (D65) of linear Rec.709 rgb, and the ITA in degrees: atan2(L* - 50, b*). */
void ap_rgb_to_lab(const float rgb[3], float lab[3]);
float ap_ita_deg(const float rgb[3]);

/* ---- surface and its raster in UV space ------------------------------------------------ */

/* Anatomical anchors in template coordinates (metres). */
typedef struct ap_anchors {
    float eye[2][3];        /* eyeball rotation centres, [0] subject's right, [1] left */
    float iris_angle;       /* angular radius of the iris seen from the eyeball centre (rad) */
    float eye_outer[2][3];  /* outer eye corners (crow's feet) */
    float eye_inner[2][3];
    float nose_tip[3];
    float mouth_corner[2][3];
    float lip_centre[3];
    float cheek[2][3];
    float chin[3];
    float forehead[3];      /* centre of the forehead */
} ap_anchors;

/* Anchors from the 478 MediaPipe landmarks of the neutral head in template coordinates,
 * and the eyeball centres (e.g. a neutral head's landmarks and eye centres). */
void ap_anchors_from_landmarks(const float lm[3 * 478], const float eye_centre[2][3], ap_anchors *a);

/* What a triangle is, as far as appearance is concerned (ap_surface.tri_kind). Teeth are kinds
 * AP_KIND_TOOTH0 + k, k in ap_teeth_missing's tooth order. The kinds appearance textures, each
 * from one tile: FACE (AP_TILE_FACE), HEAD_NECK (HEAD), GUMS_TONGUE (MOUTH), the teeth (TEETH) and
 * EYEBALL_RIGHT (EYE; the left eyeball shares its UV layout, and so its texture, but is not
 * rasterised). Every other kind (and any value past AP_KIND_COUNT) is ignored. The numbering is
 * the head model's part numbering (gen/scene/sc_surface.c checks it at compile time), so a head's
 * per-triangle part array serves as the kind array as it is. */
enum ap_kind {
    AP_KIND_FACE = 0,
    AP_KIND_HEAD_NECK,
    AP_KIND_MOUTH_SOCKET,
    AP_KIND_EYE_SOCKET_LEFT,
    AP_KIND_EYE_SOCKET_RIGHT,
    AP_KIND_GUMS_TONGUE,
    AP_KIND_TOOTH0,                                    /* 32 kinds, one per tooth */
    AP_KIND_CORNEA_LEFT = AP_KIND_TOOTH0 + AP_N_TEETH, /* outer clear shell */
    AP_KIND_EYEBALL_LEFT,                              /* inner opaque shell (iris + sclera) */
    AP_KIND_CORNEA_RIGHT,
    AP_KIND_EYEBALL_RIGHT,
    AP_KIND_LACRIMAL_LEFT,
    AP_KIND_LACRIMAL_RIGHT,
    AP_KIND_EYELASHES_LEFT,
    AP_KIND_EYELASHES_RIGHT,
    AP_KIND_COUNT
};

/* Per-triangle region bits (ap_surface.tri_region) appearance reads; other bits are ignored. Bit
 * values are the head model's region bits (checked like the kinds). */
enum ap_region {
    AP_REGION_BEARD = 1u << 3 /* cheeks, jaw, chin, upper lip, upper neck: where stubble grows */
};

/* A triangle surface with per-vertex UVs and template positions and per-triangle kind, label
 * and region bits (arrays are borrowed, not copied). gen/scene's sc_ap_surface makes one from an
 * evaluated head. */
typedef struct ap_surface {
    int nverts;
    const float *uv;   /* [2*nverts] */
    const float *tmpl; /* [3*nverts] */
    int ntris;
    const uint32_t *tris;      /* [3*ntris] */
    const uint8_t *tri_kind;   /* [ntris] enum ap_kind */
    const uint8_t *tri_label;  /* [ntris] enum sp_label */
    const uint8_t *tri_region; /* [ntris] enum ap_region bits, or NULL */
    ap_anchors anchors;
} ap_surface;

/* Anchors from the surface's geometry alone, for heads whose landmarks are not registered: the
 * eye centres given, the nose tip as the frontmost FACE point near the midline, and average
 * facial proportions in units of the interocular distance, snapped to the FACE triangles.
 * Reads nverts, tmpl, ntris, tris and tri_kind of s. */
void ap_anchors_from_geometry(const ap_surface *s, const float eye_centre[2][3], ap_anchors *a);

/* A synthetic stand-in with ICT's tile layout (a face sheet, a head band, a right eyeball,
 * gums, tongue and 32 teeth quads) and anchors, for tools and tests that run before a model
 * is built. *storage is freed with ap_surface_synthetic_free after the surface's last use. */
int ap_surface_synthetic(ap_surface *out, void **storage, sp_err *err);
void ap_surface_synthetic_free(void *storage);

typedef struct ap_raster ap_raster; /* opaque: per-texel template position, kind, label */

/* Rasterises the surface into the UV tiles the maps use, at the resolutions of `resolution`
 * (see ap_params.resolution). Texels no triangle covers are filled from their nearest covered
 * neighbour (a few texels of dilation), so bilinear lookups at island borders see no black.
 * Caller frees with ap_raster_free. */
int ap_surface_raster(const ap_surface *s, int resolution, ap_raster **out, sp_err *err);
void ap_raster_free(ap_raster *r);
int ap_raster_resolution(const ap_raster *r);

/* ---- generated maps -------------------------------------------------------------------- */

typedef struct ap_image {
    int w, h, channels;
    float *data; /* w*h*channels, row-major (see the top of this file) */
} ap_image;

enum ap_tile_id {
    AP_TILE_FACE = 0,   /* UV tile u in [0,1): face skin */
    AP_TILE_HEAD = 1,   /* [1,2): back of head and neck */
    AP_TILE_MOUTH = 2,  /* [2,3): gums and tongue */
    AP_TILE_TEETH = 3,  /* [3,4): all 32 teeth */
    AP_TILE_EYE = 4,    /* eyeball (inner shell) UVs, u in [0,1) */
    AP_N_TILES
};

/* Per-tooth material parameters (for RT_MAT_TEETH). */
typedef struct ap_tooth {
    float albedo[3];   /* mean enamel colour, linear */
    float edge_tint[3];/* colour of the translucent incisal edge */
    float translucency;/* [0,1], from erosion */
    float roughness;
    int cavity;        /* 1 if a lesion was painted on this tooth */
    int missing;       /* 1: drop this tooth's geometry */
} ap_tooth;

typedef struct ap_maps {
    /* per tile: albedo (3 ch), normal (3 ch, tangent space, encoded), roughness (1 ch,
     * ABSOLUTE roughness: a renderer that multiplies sets the material's roughness to 1).
     * Tiles FACE and HEAD are skin; MOUTH and TEETH have albedo and roughness (normal flat);
     * EYE has albedo only (iris, pupil, sclera on the inner eyeball). */
    ap_image albedo[AP_N_TILES], normal[AP_N_TILES], roughness[AP_N_TILES];
    int tile_u[AP_N_TILES];   /* UDIM u offset each tile covers (EYE: 0) */
    /* material constants the maps multiply or go with */
    float skin_mean_albedo[3]; /* chromophore albedo without spatial variation (linear) */
    float skin_ita_deg;
    float skin_roughness, skin_specular;
    float iris_color[3], sclera_color[3]; /* means, for a procedural EYE fallback */
    float pupil_angle, iris_angle;        /* radians */
    ap_tooth teeth[AP_N_TEETH];
    float gum_color[3], tongue_color[3];
    double seconds; /* time ap_generate took */
} ap_maps;

/* Generates all maps for one sample on `threads` threads (<= 1: the caller's thread only;
 * the bytes do not depend on it). The raster must come from ap_surface_raster with the same
 * p->resolution. Deterministic in (p, seed). Out-of-range parameters are errors.
 * *out must be zeroed before its first use; passing a previous result reuses its buffers.
 * Caller frees with ap_maps_free (also after a failure). */
int ap_generate(const ap_params *p, uint64_t seed, const ap_raster *raster, int threads, ap_maps *out,
                sp_err *err);
void ap_maps_free(ap_maps *m);

/* Iris texture alone, as a square polar-free image (w x w, pupil at the centre, limbus at the
 * inscribed circle, outside: sclera) - for contact sheets and tests. */
int ap_iris_image(const ap_params *p, uint64_t seed, int w, ap_image *out, sp_err *err);

/* ---- teeth ----------------------------------------------------------------------------- */

/* Which of the 32 teeth to drop: each tooth k independently with probability
 * min(1, prob * w_k), where w_k (mean 1 over the 32) makes third molars most often absent,
 * then first molars, premolars, incisors, canines least (docs/appearance.md). Tooth order is
 * ICT's: 0..15 the upper arch from the 3rd molar on the subject's left to the one on the right,
 * 16..31 the lower arch likewise. Deterministic per seed. Returns the number dropped.
 * prob outside [0,1] drops nothing and returns -1. */
int ap_teeth_missing(float prob, uint64_t seed, uint8_t missing[AP_N_TEETH]);
/* w_k of tooth k (0..31). */
float ap_tooth_missing_weight(int k);

#endif

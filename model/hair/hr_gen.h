/* hr_gen: the hair generator H(beta_h) and the strands handed to the renderer.
 *
 * Flow: hr_params (a named style + a 16-d code beta_h + recipe knobs) --hr_style_generate-->
 * hr_style (the scalp texture, hr_repr.h) --hr_style_evaluate--> hr_strands on a posed head.
 * Eyebrows, eyelashes and facial hair are grown directly as strands on regions of the head
 * found once on the template (hr_face_build) and followed on every posed head, since roots
 * are (triangle, barycentric) and directions are stored in triangle edge coordinates.
 *
 * beta_h (HR_CODE_DIM = 16, each ~N(0,1), 0 = the named style as designed; see hr_code_names):
 *   0 length (log), 1 volume, 2 gravity, 3 part position, 4 hairline recession,
 *   5 fringe length, 6 side length, 7 back length, 8 wave amplitude (in the series),
 *   9 wave frequency, 10 curl, 11 clumping, 12 frizz, 13 comb swirl, 14 lift at the roots,
 *   15 density.
 * The recipe knobs in hr_params (length, density, curl, ...) multiply or add to what the code
 * gives, so a recipe can sample either. Curl is added after evaluation (a degree-5 series
 * holds about one wave), as in the paper.
 *
 * Threads: hr_scalp and hr_face are read-only after their build and may be shared; hr_posed,
 * hr_style and hr_strands belong to one thread at a time. Everything is deterministic in
 * (params, seed): no global state beyond constant tables built once.
 *
 * Guarantees (tested with the real head): after evaluation no control point lies inside the
 * head surface (every point is pushed out of the posed head's obstacle, hr_scalp.h), and every
 * strand starts on the posed surface. */
#ifndef HR_GEN_H
#define HR_GEN_H

#include <stdint.h>

#include "hr_repr.h"
#include "hr_scalp.h"
#include "sp_err.h"

enum hr_style_id {
    HR_STYLE_BALD, HR_STYLE_BUZZ, HR_STYLE_SHORT, HR_STYLE_CREW, HR_STYLE_SIDE_PART, HR_STYLE_BOB,
    HR_STYLE_SHOULDER, HR_STYLE_LONG_STRAIGHT, HR_STYLE_LONG_WAVY, HR_STYLE_CURLY, HR_STYLE_AFRO,
    HR_STYLE_PONYTAIL, HR_STYLE_BUN, HR_STYLE_RECEDING, HR_STYLE_COUNT
};

enum hr_facial_id { HR_FACIAL_NONE, HR_FACIAL_STUBBLE, HR_FACIAL_MOUSTACHE, HR_FACIAL_GOATEE, HR_FACIAL_BEARD,
                    HR_FACIAL_COUNT };

#define HR_CODE_DIM 16

/* Stable lower-case names ("side_part", ...); NULL past the end. */
const char *hr_style_name(int id);
const char *hr_facial_name(int id);
const char *hr_code_name(int dim);
/* Index of a name, or -1. */
int hr_style_find(const char *name);
int hr_facial_find(const char *name);

typedef struct hr_params {
    int style;                  /* enum hr_style_id */
    float code[HR_CODE_DIM];    /* beta_h */
    float length;               /* multiplies the style's lengths (1) */
    float density;              /* fraction of the scalp texels that grow a strand (1) */
    int strand_count;           /* target scalp strands; 0 = one per texel at 256^2 x density */
    int points;                 /* control points per strand (12); raised for curl */
    float curl;                 /* curl radius in metres added after evaluation (0) */
    float curl_turns_per_m;     /* curl frequency (25 = a turn every 4 cm) */
    float clumping;             /* 0..1 pull towards clump guides at the tips (0.2) */
    float frizz;                /* 0..1 random displacement towards the tips (0.1) */
    float part;                 /* -1..1 part position, subject's right..left (-0.35) */
    float hairline;             /* -1..1 hairline shift, + recedes (0) */
    float volume;               /* 0..1.5 lift and distance from the scalp (0.3) */
    float gravity;              /* 0..1.5 (1) */
    float eumelanin, pheomelanin; /* Chiang concentrations (1.3, 0.2: brown) */
    float grey;                 /* 0..1 fraction of strands without pigment */
    float radius_m;             /* root radius of scalp hair (40e-6); tips taper to 30 % */
    int facial;                 /* enum hr_facial_id */
    float facial_length;        /* metres (style default if 0) */
    float facial_density;       /* 0..1 (1) */
    float brow_density;         /* 0..1 (1); 0 = no eyebrows */
    float brow_length;          /* metres (0.009) */
    float lash_length;          /* upper lash length in metres (0.009); lower are 45 % */
    uint64_t seed;
} hr_params;

/* Defaults as above, for a named style. */
void hr_params_default(hr_params *p, int style);

/* Strands for the renderer: plain struct of arrays, all metres in the head frame of the posed
 * mesh. Free with hr_strands_free. */
typedef struct hr_strands {
    int nstrands;
    long npoints;
    int *count;            /* nstrands: control points of strand i */
    long *first;           /* nstrands: index of its first point (the root) */
    float *xyz;            /* npoints*3 */
    float *radius;         /* npoints */
    unsigned char *label;  /* nstrands: SP_LABEL_HAIR, EYEBROW_HAIR_LEFT/RIGHT, EYELASHES, FACIAL_HAIR */
    float *melanin;        /* nstrands*2: eumelanin, pheomelanin (grey strands ~0) */
    long cap_strands, cap_points; /* allocation (internal) */
} hr_strands;

void hr_strands_free(hr_strands *s);

/* Builds the scalp texture for p on the template head (m->tmpl; the scalp from the same
 * mesh). Guides are grown at 64^2 and resampled to res (256). out allocated here. */
int hr_style_generate(const hr_params *p, const hr_scalp *s, const hr_mesh *m, int res, hr_style *out, sp_err *err);

/* Grows scalp strands from a style on a posed head and appends them to out (zeroed or
 * previously filled). p gives count, points, curl, clumping, frizz, colour, radius, seed. */
int hr_style_evaluate(const hr_style *st, const hr_params *p, const hr_scalp *s, const hr_posed *posed,
                      hr_strands *out, sp_err *err);

/* Landmark polylines on the neutral template (same units as the mesh), subject's right and
 * left: brows from inner to outer end, lid margins from the inner to the outer eye corner.
 * Any polyline may have n = 0 (that part is then not grown). */
typedef struct hr_face_marks {
    int nbrow[2], nupper[2], nlower[2];   /* [0] right, [1] left */
    const float *brow[2], *upper[2], *lower[2];
} hr_face_marks;

typedef struct hr_face hr_face; /* opaque: brow, lash and beard roots on the template */

/* Finds brow, lash and facial-hair regions on the template (m->tmpl). Caller frees with
 * hr_face_free. */
int hr_face_build(const hr_mesh *m, const hr_face_marks *marks, hr_face **out, sp_err *err);
void hr_face_free(hr_face *f);

/* Appends eyebrows, eyelashes and facial hair (per p) on the posed head (same topology as
 * the template the face was built on). */
int hr_face_evaluate(const hr_face *f, const hr_params *p, const hr_posed *posed, hr_strands *out, sp_err *err);

/* All of it: style generated for p, evaluated on the posed head, plus face hair (face may be
 * NULL). out is zeroed here; free with hr_strands_free. Fails (bad input) rather than return
 * a non-finite point or radius. */
int hr_generate(const hr_params *p, const hr_scalp *s, const hr_face *face, const hr_mesh *m, hr_strands *out,
                sp_err *err);

/* Level of detail: keeps about `budget` scalp-hair strands (label SP_LABEL_HAIR) of src by a
 * deterministic stochastic selection and widens each kept strand by n/budget, so the
 * projected coverage (strands x width x length) is kept; other labels are copied as they are.
 * dst allocated here (hr_strands_free). budget >= n copies. */
int hr_strands_lod(const hr_strands *src, long budget, uint64_t seed, hr_strands *dst, sp_err *err);

#endif

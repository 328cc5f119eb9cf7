/* ap_internal: what the appearance files share and nobody else sees. */
#ifndef AP_INTERNAL_H
#define AP_INTERNAL_H

#include "ap.h"

/* One texel of a tile: template position (EYE tile: relative to the right eye's centre),
 * kind (enum ap_kind), label, region bits, and coverage (0 empty, 2 covered, 3+ filled by dilation). */
typedef struct ap_texel {
    float p[3];
    uint8_t kind, label, region, cov;
} ap_texel;

/* Sample-independent anatomy of a skin texel (see ap_geom_texel). */
typedef struct ap_geom {
    float cheek, nose, chin, eyering, fore, beard; /* masks */
    float wfore, wcrow, wnaso;                     /* wrinkle depth patterns */
    uint8_t lips, ear;
} ap_geom;

typedef struct ap_rtile {
    int w, h, tile_u, present;
    float texel_m; /* mean texel footprint in template metres */
    ap_texel *tex;
    ap_geom *geom; /* skin tiles only */
} ap_rtile;

struct ap_raster {
    int resolution;
    ap_anchors anchors;
    ap_rtile tile[AP_N_TILES];
    float tooth_min[AP_N_TEETH][3], tooth_max[AP_N_TEETH][3]; /* template bounding boxes */
    int has_lip_labels, has_beard_region; /* else lips and beard come from the anchors */
};

void ap_geom_texel(const ap_anchors *A, const ap_texel *tx, int has_lips, int has_beard, ap_geom *g);

/* Texels per side of a tile for a skin resolution. */
int ap_tile_res(int tile, int resolution);

#endif

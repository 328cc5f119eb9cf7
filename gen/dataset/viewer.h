/* viewer: looking at a dataset that was already written, without re-rendering anything.
 *
 * Two products, both read only what a run left on disk (records/, labels.json, the images,
 * annotations and masks, or the webdataset shards), in either layout (docs/dataset.md):
 *   - a contact sheet PNG (`sphear-gen view DIR -o sheet.png`): per sample three tiles, the
 *     image with the landmarks coloured by visibility, the segmentation tint, the template
 *     coordinates as RGB; a legend with the colours and label names below;
 *   - a static HTML viewer in DIR/view/ (index.html, data.js, overlay PNGs), written at the end
 *     of every run, opened from disk by a browser with no server.
 * Nothing here writes outside DIR/view/ (or the sheet path the user names). */
#ifndef VIEWER_H
#define VIEWER_H

#include <stddef.h>
#include <stdint.h>

#include "sp_err.h"

/* ---- colours (shared by the sheet and the HTML viewer) --------------------------------- */

/* Visibility code v (0 visible, 1 self-occluded, 2 hair, 3 outside) as RGB: green, red, blue,
 * grey. Outside landmarks are never drawn; the grey is for the legend only. */
void vw_vis_colour(int v, uint8_t c[3]);

/* A stable, distinct colour for segmentation label l (background is black). */
void vw_label_colour(int l, uint8_t c[3]);

/* Template coordinate (m, head-model frame) -> RGB in [0,255], over a fixed box enclosing the
 * mean head, so one surface point has one colour in every sample. */
void vw_tmpl_colour(const float xyz[3], uint8_t c[3]);

/* ---- datasets -------------------------------------------------------------------------- */

typedef struct vw_dataset vw_dataset;

/* Opens the dataset in dir: its records (sorted by index) and labels.json. A missing folder,
 * records/ folder, labels.json, or an unreadable record is an input error naming the file.
 * Caller frees with vw_close. */
int vw_open(const char *dir, vw_dataset **out, sp_err *err);
void vw_close(vw_dataset *d);

size_t vw_count(const vw_dataset *d);                /* number of records */
int64_t vw_index(const vw_dataset *d, size_t k);     /* sample index of record k */
/* Position of sample index i among the records, or -1 when there is no record of it. */
ptrdiff_t vw_find(const vw_dataset *d, int64_t index);

/* One sample as read back from disk. Arrays are malloc'd, owned by the struct, freed by
 * vw_sample_free; the mask arrays are NULL when the dataset has no masks. */
typedef struct vw_sample {
    int64_t index;
    char id[32];       /* "000123" */
    int w, h;          /* image size */
    uint8_t *rgb;      /* w*h*3, display values (an EXR image is shown through sRGB) */
    int nlm;           /* landmarks (478) */
    float *lm2d;       /* nlm*2 pixels */
    int *vis;          /* nlm codes */
    uint32_t *label;   /* w*h, or NULL */
    float *tmpl;       /* w*h*3, or NULL */
    float *depth;      /* w*h, or NULL when the masks have no depth channel */
    char *annotation;  /* the annotation JSON text */
} vw_sample;

/* Reads sample k (0..vw_count-1). Missing or corrupt files are input errors naming them. */
int vw_load(const vw_dataset *d, size_t k, vw_sample *s, sp_err *err);
void vw_sample_free(vw_sample *s);

/* ---- contact sheet --------------------------------------------------------------------- */

/* Where things are on a sheet of n samples of (at most) w x h pixels: samples are cells in a
 * grid of `cols` columns (cols = ceil(sqrt(n)) capped at 4), each cell three tiles side by side
 * (0 image + landmarks, 1 segmentation, 2 template coordinates), every tile the image scaled
 * up by the integer `scale` (so small images stay readable), VW_GAP pixels apart; the legend
 * starts at legend_y. A landmark (u, v) of sample k is drawn as a square of side 2*VW_DOT+1
 * around tile-0 pixel (x0 + floor(u*scale), y0 + floor(v*scale)), and the centre pixels of
 * all dots are drawn after all the other dot pixels, so a landmark's centre pixel has its own
 * colour unless another landmark's centre falls on the same pixel. */
#define VW_GAP 6
#define VW_DOT 1
typedef struct vw_sheet_layout {
    int n, cols, rows, tile_w, tile_h, scale;
    int width, height, legend_y;
} vw_sheet_layout;

/* nlabels: entries of the label legend. */
void vw_sheet_layout_for(int n, int w, int h, int nlabels, vw_sheet_layout *l);
/* Top-left pixel of tile t (0..2) of cell k. */
void vw_sheet_tile(const vw_sheet_layout *l, int k, int t, int *x, int *y);

/* Draws the samples at record positions ks[0..n-1] of d and writes the PNG to out_path. */
int vw_write_sheet(const vw_dataset *d, const size_t *ks, int n, const char *out_path,
                   sp_err *err);

/* ---- HTML viewer ----------------------------------------------------------------------- */

/* Writes DIR/view/: index.html (the page, embedded in the binary), data.js (the text
 * "window.SPHEAR_DATA = " followed by one JSON object and ";\n": labels, landmark groups,
 * visibility codes, and per sample of the first max_samples records: id, index, image (path
 * relative to view/), width, height, landmarks_2d, visibility, head_pose, params, and the
 * overlay paths), and per sample the overlays seg/ID.png (labels colourised), tmpl/ID.png
 * (template coordinates as RGB), depth/ID.png, all RGBA with transparent background. Overlays
 * are made only when missing or older than their source, so a run pays only for its new
 * samples. Images the browser cannot show from where they are (webdataset members, EXR) are
 * written to view/img/ID.png the same way. max_samples <= 0 means 500. */
int vw_write_html(const char *dataset_dir, int max_samples, sp_err *err);

#endif

/* sp_labels: the segmentation label table, shared by model/ (which assigns a label to every
 * triangle and strand), render/ (which carries labels into the label AOV without knowing
 * what they mean) and gen/ (which writes the table into every dataset).
 * Left/right are the subject's own (+x in the head frame is the subject's left).
 * Values are stable: datasets depend on them. Append, never renumber. */
#ifndef SP_LABELS_H
#define SP_LABELS_H

enum sp_label {
    SP_LABEL_BACKGROUND = 0,
    SP_LABEL_SKIN = 1,          /* face skin not covered by a finer label */
    SP_LABEL_NOSE = 2,
    SP_LABEL_LIP_UPPER = 3,
    SP_LABEL_LIP_LOWER = 4,
    SP_LABEL_MOUTH_INTERIOR = 5,
    SP_LABEL_TEETH = 6,
    SP_LABEL_TONGUE = 7,
    SP_LABEL_GUMS = 8,
    SP_LABEL_SCLERA_LEFT = 9,
    SP_LABEL_SCLERA_RIGHT = 10,
    SP_LABEL_IRIS_LEFT = 11,
    SP_LABEL_IRIS_RIGHT = 12,
    SP_LABEL_PUPIL_LEFT = 13,
    SP_LABEL_PUPIL_RIGHT = 14,
    SP_LABEL_EYELID_LEFT = 15,
    SP_LABEL_EYELID_RIGHT = 16,
    SP_LABEL_EYEBROW_LEFT = 17,
    SP_LABEL_EYEBROW_RIGHT = 18,
    SP_LABEL_EYELASHES = 19,
    SP_LABEL_EAR_LEFT = 20,
    SP_LABEL_EAR_RIGHT = 21,
    SP_LABEL_NECK = 22,
    SP_LABEL_SCALP = 23,
    SP_LABEL_HAIR = 24,
    SP_LABEL_FACIAL_HAIR = 25,
    SP_LABEL_TEAR_LINE = 26,
    SP_LABEL_EYEBROW_HAIR_LEFT = 27,  /* brow strands (the brow skin under them stays 17/18) */
    SP_LABEL_EYEBROW_HAIR_RIGHT = 28,
    SP_LABEL_COUNT
};

/* Never written by the renderer: reserved for users marking pixels a loss should ignore
 * (the convention of FaceSynthetics). */
#define SP_LABEL_IGNORE 255

/* Stable lower-case names ("lip_upper", ...), indexed by label; NULL past the end. */
static inline const char *sp_label_name(int label)
{
    static const char *const names[SP_LABEL_COUNT] = {
        "background", "skin", "nose", "lip_upper", "lip_lower", "mouth_interior", "teeth",
        "tongue", "gums", "sclera_left", "sclera_right", "iris_left", "iris_right",
        "pupil_left", "pupil_right", "eyelid_left", "eyelid_right", "eyebrow_left",
        "eyebrow_right", "eyelashes", "ear_left", "ear_right", "neck", "scalp", "hair",
        "facial_hair", "tear_line", "eyebrow_hair_left", "eyebrow_hair_right"};
    return (label >= 0 && label < SP_LABEL_COUNT) ? names[label] : 0;
}

/* 1 for the labels of the face region (COCO "face" segmentation): everything of the head but
 * neck, scalp and scalp hair. */
static inline int sp_label_is_face(int label)
{
    return label > 0 && label < SP_LABEL_COUNT && label != SP_LABEL_NECK &&
           label != SP_LABEL_SCALP && label != SP_LABEL_HAIR;
}

/* The label of the mirror image (left <-> right), for horizontal-flip augmentation. */
static inline int sp_label_mirror(int label)
{
    switch (label) {
    case SP_LABEL_SCLERA_LEFT: return SP_LABEL_SCLERA_RIGHT;
    case SP_LABEL_SCLERA_RIGHT: return SP_LABEL_SCLERA_LEFT;
    case SP_LABEL_IRIS_LEFT: return SP_LABEL_IRIS_RIGHT;
    case SP_LABEL_IRIS_RIGHT: return SP_LABEL_IRIS_LEFT;
    case SP_LABEL_PUPIL_LEFT: return SP_LABEL_PUPIL_RIGHT;
    case SP_LABEL_PUPIL_RIGHT: return SP_LABEL_PUPIL_LEFT;
    case SP_LABEL_EYELID_LEFT: return SP_LABEL_EYELID_RIGHT;
    case SP_LABEL_EYELID_RIGHT: return SP_LABEL_EYELID_LEFT;
    case SP_LABEL_EYEBROW_LEFT: return SP_LABEL_EYEBROW_RIGHT;
    case SP_LABEL_EYEBROW_RIGHT: return SP_LABEL_EYEBROW_LEFT;
    case SP_LABEL_EAR_LEFT: return SP_LABEL_EAR_RIGHT;
    case SP_LABEL_EAR_RIGHT: return SP_LABEL_EAR_LEFT;
    case SP_LABEL_EYEBROW_HAIR_LEFT: return SP_LABEL_EYEBROW_HAIR_RIGHT;
    case SP_LABEL_EYEBROW_HAIR_RIGHT: return SP_LABEL_EYEBROW_HAIR_LEFT;
    default: return label;
    }
}

/* A display colour per label (labels.json "colours", overlays, contact sheets): a fixed
 * table so every tool shows a label in the same colour. */
static inline void sp_label_colour(int label, unsigned char rgb[3])
{
    static const unsigned char table[SP_LABEL_COUNT][3] = {
        {0, 0, 0},       {224, 172, 140}, {255, 128, 64},  {220, 40, 80},   {160, 20, 60},
        {90, 20, 30},    {250, 250, 230}, {255, 100, 140}, {200, 80, 100},  {240, 240, 255},
        {200, 200, 255}, {40, 140, 255},  {20, 90, 220},   {10, 10, 60},    {30, 30, 90},
        {255, 200, 0},   {200, 160, 0},   {120, 200, 60},  {60, 160, 40},   {120, 60, 200},
        {0, 200, 200},   {0, 150, 150},   {180, 120, 90},  {255, 220, 180}, {140, 80, 20},
        {100, 60, 30},   {120, 220, 255}, {30, 110, 20},   {10, 80, 10}};
    int l = label >= 0 && label < SP_LABEL_COUNT ? label : 0;
    rgb[0] = table[l][0];
    rgb[1] = table[l][1];
    rgb[2] = table[l][2];
}

#endif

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
    SP_LABEL_COUNT
};

/* Stable lower-case names ("lip_upper", ...), indexed by label; NULL past the end. */
static inline const char *sp_label_name(int label)
{
    static const char *const names[SP_LABEL_COUNT] = {
        "background", "skin", "nose", "lip_upper", "lip_lower", "mouth_interior", "teeth",
        "tongue", "gums", "sclera_left", "sclera_right", "iris_left", "iris_right",
        "pupil_left", "pupil_right", "eyelid_left", "eyelid_right", "eyebrow_left",
        "eyebrow_right", "eyelashes", "ear_left", "ear_right", "neck", "scalp", "hair",
        "facial_hair", "tear_line"};
    return (label >= 0 && label < SP_LABEL_COUNT) ? names[label] : 0;
}

#endif

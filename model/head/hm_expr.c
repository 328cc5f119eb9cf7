/* hm_expr: the expression vocabulary - ICT's 53 ARKit-style shape names, named presets built
 * from them (what recipes sample and mix), and a random sparse mixture.
 *
 * Presets are hand-made FACS-like combinations (see the ICT README's FACS table): e.g. a smile
 * is AU6 + AU12 (cheekSquint + mouthSmile), surprise AU1 + AU2 + AU5 + AU27. They are linear
 * in `intensity` and clamped to [0,1] so a recipe can scale them. */
#include "hm.h"

#include <math.h>
#include <string.h>

static const char *const expr_names[HM_N_EXPRESSION] = {
    "browDown_L", "browDown_R", "browInnerUp_L", "browInnerUp_R", "browOuterUp_L",
    "browOuterUp_R", "cheekPuff_L", "cheekPuff_R", "cheekSquint_L", "cheekSquint_R",
    "eyeBlink_L", "eyeBlink_R", "eyeLookDown_L", "eyeLookDown_R", "eyeLookIn_L", "eyeLookIn_R",
    "eyeLookOut_L", "eyeLookOut_R", "eyeLookUp_L", "eyeLookUp_R", "eyeSquint_L", "eyeSquint_R",
    "eyeWide_L", "eyeWide_R", "jawForward", "jawLeft", "jawOpen", "jawRight", "mouthClose",
    "mouthDimple_L", "mouthDimple_R", "mouthFrown_L", "mouthFrown_R", "mouthFunnel", "mouthLeft",
    "mouthLowerDown_L", "mouthLowerDown_R", "mouthPress_L", "mouthPress_R", "mouthPucker",
    "mouthRight", "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper",
    "mouthSmile_L", "mouthSmile_R", "mouthStretch_L", "mouthStretch_R", "mouthUpperUp_L",
    "mouthUpperUp_R", "noseSneer_L", "noseSneer_R"};

const char *hm_expression_name(int i)
{
    return (i >= 0 && i < HM_N_EXPRESSION) ? expr_names[i] : NULL;
}

int hm_expression_index(const char *name)
{
    for (int i = 0; i < HM_N_EXPRESSION; i++)
        if (strcmp(expr_names[i], name) == 0) return i;
    return -1;
}

typedef struct preset_term { int e; float w; } preset_term;
typedef struct preset {
    const char *name;
    preset_term t[12];
    int n;
} preset;

#define LR(a, w) {a##_L, w}, {a##_R, w}
static const preset presets[] = {
    {"neutral", {{0, 0}}, 0},
    {"smile", {LR(HM_EXPR_MOUTH_SMILE, 0.8f), LR(HM_EXPR_CHEEK_SQUINT, 0.5f),
               LR(HM_EXPR_EYE_SQUINT, 0.2f)}, 6},
    {"laugh", {LR(HM_EXPR_MOUTH_SMILE, 1.0f), LR(HM_EXPR_CHEEK_SQUINT, 0.8f),
               LR(HM_EXPR_EYE_SQUINT, 0.5f), {HM_EXPR_JAW_OPEN, 0.45f},
               LR(HM_EXPR_MOUTH_UPPER_UP, 0.3f)}, 9},
    {"surprise", {LR(HM_EXPR_BROW_INNER_UP, 0.9f), LR(HM_EXPR_BROW_OUTER_UP, 0.9f),
                  LR(HM_EXPR_EYE_WIDE, 0.8f), {HM_EXPR_JAW_OPEN, 0.35f}}, 7},
    {"anger", {LR(HM_EXPR_BROW_DOWN, 0.9f), LR(HM_EXPR_EYE_SQUINT, 0.5f),
               LR(HM_EXPR_NOSE_SNEER, 0.4f), LR(HM_EXPR_MOUTH_PRESS, 0.5f),
               LR(HM_EXPR_MOUTH_FROWN, 0.3f)}, 10},
    {"disgust", {LR(HM_EXPR_NOSE_SNEER, 0.9f), {HM_EXPR_MOUTH_SHRUG_UPPER, 0.6f},
                 LR(HM_EXPR_MOUTH_UPPER_UP, 0.5f), LR(HM_EXPR_BROW_DOWN, 0.4f),
                 LR(HM_EXPR_MOUTH_FROWN, 0.3f)}, 9},
    {"fear", {LR(HM_EXPR_BROW_INNER_UP, 0.9f), LR(HM_EXPR_EYE_WIDE, 0.9f),
              LR(HM_EXPR_MOUTH_STRETCH, 0.6f), {HM_EXPR_JAW_OPEN, 0.2f},
              LR(HM_EXPR_BROW_DOWN, 0.2f)}, 9},
    {"sadness", {LR(HM_EXPR_BROW_INNER_UP, 0.8f), LR(HM_EXPR_MOUTH_FROWN, 0.7f),
                 {HM_EXPR_MOUTH_SHRUG_LOWER, 0.4f}, LR(HM_EXPR_EYE_SQUINT, 0.2f)}, 7},
    {"pout", {{HM_EXPR_MOUTH_PUCKER, 0.6f}, {HM_EXPR_MOUTH_SHRUG_LOWER, 0.6f},
              {HM_EXPR_MOUTH_ROLL_UPPER, 0.2f}, LR(HM_EXPR_MOUTH_FROWN, 0.3f)}, 5},
    {"kiss", {{HM_EXPR_MOUTH_PUCKER, 1.0f}, {HM_EXPR_MOUTH_FUNNEL, 0.4f}}, 2},
    {"jaw_open", {{HM_EXPR_JAW_OPEN, 0.8f}}, 1},
    {"wink_left", {{HM_EXPR_EYE_BLINK_L, 1.0f}, {HM_EXPR_CHEEK_SQUINT_L, 0.4f},
                   {HM_EXPR_MOUTH_SMILE_L, 0.3f}}, 3},
    {"wink_right", {{HM_EXPR_EYE_BLINK_R, 1.0f}, {HM_EXPR_CHEEK_SQUINT_R, 0.4f},
                    {HM_EXPR_MOUTH_SMILE_R, 0.3f}}, 3},
};
#undef LR
#define N_PRESETS ((int)(sizeof presets / sizeof presets[0]))

const char *const *hm_expression_preset_names(void)
{
    static const char *names[N_PRESETS + 1];
    if (!names[0])
        for (int i = 0; i < N_PRESETS; i++) names[i] = presets[i].name;
    return names;
}

int hm_expression_preset(const char *name, float intensity, float weights[HM_N_EXPRESSION],
                         sp_err *err)
{
    for (int i = 0; i < HM_N_EXPRESSION; i++) weights[i] = 0.0f;
    for (int i = 0; i < N_PRESETS; i++) {
        if (strcmp(presets[i].name, name) != 0) continue;
        for (int k = 0; k < presets[i].n; k++) {
            float w = presets[i].t[k].w * intensity;
            weights[presets[i].t[k].e] = w < 0 ? 0 : (w > 1 ? 1 : w);
        }
        return 0;
    }
    char list[512] = "";
    for (int i = 0; i < N_PRESETS; i++) {
        strncat(list, presets[i].name, sizeof list - strlen(list) - 1);
        if (i + 1 < N_PRESETS) strncat(list, ", ", sizeof list - strlen(list) - 1);
    }
    return sp_err_set(err, "unknown expression preset \"%s\" (expected one of: %s)", name, list);
}

/* Index of the mirrored shape (X_L <-> X_R), or -1 for unpaired shapes. */
static int mirror_of(int e)
{
    const char *n = expr_names[e];
    size_t l = strlen(n);
    if (l < 2 || n[l - 2] != '_') return -1;
    char buf[64];
    memcpy(buf, n, l + 1);
    buf[l - 1] = n[l - 1] == 'L' ? 'R' : 'L';
    return hm_expression_index(buf);
}

void hm_expression_random(sp_rng *rng, int max_active, float max_weight,
                          float weights[HM_N_EXPRESSION])
{
    for (int i = 0; i < HM_N_EXPRESSION; i++) weights[i] = 0.0f;
    if (max_active < 1) return;
    int n = 1 + (int)sp_rng_below(rng, (uint32_t)max_active);
    for (int k = 0; k < n; k++) {
        int e = (int)sp_rng_below(rng, HM_N_EXPRESSION);
        /* eyeLook* belong to gaze, not expression: the gaze parameters drive them */
        if (e >= HM_EXPR_EYE_LOOK_DOWN_L && e <= HM_EXPR_EYE_LOOK_UP_R) continue;
        float w = sp_rng_f01(rng) * max_weight;
        if (w > 1.0f) w = 1.0f;
        weights[e] = w;
        int m = mirror_of(e);
        /* faces are mostly symmetric: 70 % of paired shapes come with their mirror */
        if (m >= 0 && sp_rng_f01(rng) < 0.7f) weights[m] = fminf(1.0f, w * (0.8f + 0.4f * sp_rng_f01(rng)));
    }
}

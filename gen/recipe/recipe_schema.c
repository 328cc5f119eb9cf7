/* recipe_schema: every key a recipe may set, as rows of one table.
 *
 * The table is the single source of truth: gen/recipe/recipe.c validates against it, fills defaults
 * from it, writes resolved recipes in its order, and `sphear-gen check --doc` prints the
 * user reference (docs/recipes.md) from it. Defaults are TOML value text, parsed and checked
 * by the same code as user input (tests/recipe/test_recipe.c loads the all-defaults recipe),
 * so a default can never be outside its own range.
 *
 * To add a key: add a row here (keep rows of a section together, sections in rcp_sections
 * order) and read it with the getter of its kind. Units go in the key name (_deg, _m, _px). */
#include "recipe.h"
#include "sp_paths.h"

#include <float.h>

static const char *const layouts[] = {"files", "webdataset", NULL};
static const char *const formats[] = {"png", "jpeg", "exr", NULL};
static const char *const views[] = {"srgb", "aces", NULL};
static const char *const jaws_68[] = {"facemesh", "300w", NULL};
static const char *const framings[] = {"face_fill", "distance", NULL};
static const char *const expressions[] = {
    "neutral", "smile", "laugh", "surprise", "anger", "disgust", "fear", "sadness", "pout",
    "kiss", "jaw_open", "wink_left", "wink_right", "random", NULL};
static const char *const fitzpatrick[] = {"I", "II", "III", "IV", "V", "VI", NULL};
static const char *const iris_colors[] = {"brown", "dark_brown", "hazel", "amber", "green",
                                          "blue", "grey", NULL};
static const char *const hair_styles[] = {
    "bald", "buzz", "short", "crew", "side_part", "bob", "shoulder", "long_straight",
    "long_wavy", "curly", "afro", "ponytail", "bun", "receding", NULL};
static const char *const facial_hair[] = {"none", "stubble", "moustache", "goatee",
                                          "full_beard", NULL};
/* Blender's CC0 studio-light worlds (blender-data), by file stem. */
static const char *const hdris[] = {"city", "courtyard", "forest", "interior", "night",
                                    "studio", "sunrise", "sunset", NULL};
static const char *const bg_modes[] = {"hdri", "color", "hdri_blur", "image", "texture", NULL};
static const char *const bg_textures[] = {"noise", "stripes", "checks", "gradient", NULL};
/* img_sensor's response curves (image/img_sensor.h; the recipe library does not link it) */
static const char *const responses[] = {"linear", "contrast", "flat", "filmic", NULL};
static const char *const light_sources[] = {"hdri", "sky", "studio", NULL};
static const char *const area_shapes[] = {"rect", "sphere", NULL};

#define BIG 1e15 /* "no practical bound" for integers (exact in a double) */

const rcp_section rcp_sections[] = {
    {"dataset", "what is written and where"},
    {"image", "image size, sampling and file format"},
    {"outputs", "which files and labels each sample gets"},
    {"camera", "the camera around the head: framing, pose, thin lens and shake"},
    {"head", "identity, expression, head pose and gaze"},
    {"appearance", "skin"},
    {"eyes", "irises and sclera"},
    {"hair", "scalp hair, facial hair, eyebrows"},
    {"teeth", "procedural teeth"},
    {"lighting", "HDRI environment and an optional key light"},
    {"background", "what is seen behind the head"},
    {"sensor", "the camera's processing after the lens: exposure, noise, white balance, tone "
               "curve, JPEG artefacts (RGB only: labels, masks and landmarks do not change)"},
};
const int rcp_sections_len = (int)(sizeof rcp_sections / sizeof rcp_sections[0]);

const rcp_key rcp_schema[] = {
    /* path, kind, default, lo, hi, allowed, count, flags, doc */
    {"dataset.name", RCP_STRING, "\"quickstart\"", 0, 0, NULL, 0, RCP_F_NAME,
     "dataset name, a plain folder name (letters, digits, '.', '_', '-'); the default output "
     "directory is out/<name>"},
    {"dataset.count", RCP_INT, "8", 1, 1e9, NULL, 0, 0, "number of samples (-n overrides)"},
    {"dataset.seed", RCP_INT, "0", 0, BIG, NULL, 0, 0,
     "recipe seed; sample i is generated from (seed, i) alone (--seed overrides)"},
    {"dataset.layout", RCP_ENUM, "\"files\"", 0, 0, layouts, 0, 0,
     "\"files\": images/, annotations/, masks/ folders; \"webdataset\": tar shards"},
    {"dataset.shard_size", RCP_INT, "1000", 1, 1e7, NULL, 0, 0,
     "samples per tar shard (layout = \"webdataset\")"},
    {"dataset.split_val", RCP_FLOAT, "0.05", 0, 1, NULL, 0, 0,
     "fraction of samples in splits/val.txt (each sample's split is drawn from its seed)"},
    {"dataset.split_test", RCP_FLOAT, "0.05", 0, 1, NULL, 0, 0,
     "fraction of samples in splits/test.txt; the rest is splits/train.txt"},

    {"image.width", RCP_INT, "256", 16, 4096, NULL, 0, 0, "image width in pixels"},
    {"image.height", RCP_INT, "256", 16, 4096, NULL, 0, 0, "image height in pixels"},
    {"image.spp", RCP_INT, "64", 1, 65536, NULL, 0, 0, "path-traced samples per pixel"},
    {"image.max_depth", RCP_INT, "8", 1, 64, NULL, 0, 0, "maximum path length in bounces"},
    {"image.format", RCP_ENUM, "\"png\"", 0, 0, formats, 0, 0,
     "RGB file format (exr keeps scene-linear values)"},
    {"image.jpeg_quality", RCP_INT, "95", 1, 100, NULL, 0, 0, "JPEG quality (format = \"jpeg\")"},
    {"image.view", RCP_ENUM, "\"srgb\"", 0, 0, views, 0, 0,
     "display transform for png/jpeg: plain sRGB or the ACES sRGB output transform"},
    {"image.denoise", RCP_BOOL, "true", 0, 0, NULL, 0, 0,
     "denoise the rgb image (a-trous wavelet filter guided by albedo, normal, depth, label and "
     "per-pixel variance, render/rt_denoise.h; ~0.1 s at 256 x 256); labels and other planes "
     "are never filtered"},
    {"image.noise_threshold", RCP_FLOAT, "0", 0, 1, NULL, 0, 0,
     "adaptive sampling: a pixel stops before image.spp (then the maximum) once the estimated "
     "standard error of its mean is below this, in display units 0..1 (0.01 ~ 2.5/255); 0: off"},

    {"outputs.rgb", RCP_BOOL, "true", 0, 0, NULL, 0, 0,
     "write the RGB image; false: no image file (the annotation's image is null) and, without "
     "outputs.masks, no path-traced colour pass (labels and face mask come from the pixel-centre "
     "ray either way)"},
    {"outputs.landmarks", RCP_BOOL, "true", 0, 0, NULL, 0, 0,
     "478 FaceMesh landmarks (2D, 3D, visibility), the face box and landmarks_68 in the "
     "annotation; false: none of them"},
    {"outputs.masks", RCP_BOOL, "false", 0, 0, NULL, 0, 0,
     "dense masks EXR: template XYZ, segmentation id, alpha"},
    {"outputs.mask_behind_hair", RCP_BOOL, "false", 0, 0, NULL, 0, 0,
     "also the template coordinates of skin hidden behind hair (second layer)"},
    {"outputs.depth", RCP_BOOL, "false", 0, 0, NULL, 0, 0, "camera-space depth in metres (masks EXR)"},
    {"outputs.normals", RCP_BOOL, "false", 0, 0, NULL, 0, 0, "camera-space normals (masks EXR)"},
    {"outputs.albedo", RCP_BOOL, "false", 0, 0, NULL, 0, 0, "first-hit albedo (masks EXR)"},
    {"outputs.coco", RCP_BOOL, "false", 0, 0, NULL, 0, 0,
     "also a COCO keypoints JSON (coco_keypoints.json) for the whole dataset (needs outputs.rgb "
     "and outputs.landmarks)"},
    {"outputs.label_png", RCP_BOOL, "false", 0, 0, NULL, 0, 0,
     "also the segmentation ids as an 8-bit PNG per sample (labels/000123.png; a tenth of the "
     "masks EXR's size)"},
    {"outputs.landmarks_68", RCP_BOOL, "false", 0, 0, NULL, 0, 0,
     "also the 68 Multi-PIE landmarks in the annotation"},
    {"outputs.jaw_68", RCP_ENUM, "\"facemesh\"", 0, 0, jaws_68, 0, 0,
     "jaw points 0-16 of landmarks_68: \"facemesh\" = FaceMesh face-oval vertices (0/16 at the "
     "temples, above the eyes); \"300w\" = the iBUG 300-W convention (ear level just below the "
     "eye corners to the chin), points on the face oval fitted to the 300W mean shape"},

    {"camera.framing", RCP_ENUM, "\"face_fill\"", 0, 0, framings, 0, 0,
     "\"face_fill\": distance set so the face spans camera.face_fill of the image height; "
     "\"distance\": use camera.distance_m"},
    {"camera.face_fill", RCP_DIST, "{ uniform = [0.45, 0.65] }", 0.05, 2.0, NULL, 0, 0,
     "fraction of the image height the face (brow to chin) spans (framing = \"face_fill\")"},
    {"camera.distance_m", RCP_DIST, "0.6", 0.1, 20.0, NULL, 0, 0,
     "camera distance from the head centre in metres (framing = \"distance\")"},
    {"camera.yaw_deg", RCP_DIST, "0", -180, 180, NULL, 0, 0,
     "camera azimuth around the head in degrees (+ = towards the subject's left)"},
    {"camera.pitch_deg", RCP_DIST, "0", -89, 89, NULL, 0, 0,
     "camera elevation in degrees (+ = looking down from above)"},
    {"camera.roll_deg", RCP_DIST, "0", -180, 180, NULL, 0, 0, "camera roll about its axis in degrees"},
    {"camera.fov_deg", RCP_DIST, "30", 1, 150, NULL, 0, 0, "vertical field of view in degrees"},
    {"camera.principal_jitter_px", RCP_DIST, "0", -4096, 4096, NULL, 0, 0,
     "principal point offset in pixels, drawn independently for x and y"},
    {"camera.aperture_fstop", RCP_DIST, "0", 0, 1024, NULL, 0, 0,
     "thin-lens defocus: f-number N of a lens of focal length f = 24 mm x fy / height (the "
     "field of view on a full-frame sensor 24 mm high; 30 degrees: 44.8 mm), aperture radius "
     "f / (2N) in metres; 0 = pinhole (sharp everywhere). Labels and landmarks are the pinhole's"},
    {"camera.focus_offset_m", RCP_DIST, "0", -10, 10, NULL, 0, 0,
     "focus distance minus the face centre's depth in metres (the lens focuses on the face "
     "centre at 0; + = behind it)"},
    {"camera.motion_blur_px", RCP_DIST, "0", 0, 1024, NULL, 0, 0,
     "camera shake: a rotation over the shutter that moves the image centre this many pixels "
     "(a streak centred on the sharp image, which labels and landmarks follow); 0 = none"},
    {"camera.motion_blur_angle_deg", RCP_DIST, "{ uniform = [0, 180] }", -360, 360, NULL, 0, 0,
     "direction of the camera-shake streak in the image in degrees (0 = along x, 90 = along y)"},

    {"head.identity_scale", RCP_DIST, "1.0", 0, 3, NULL, 0, 0,
     "multiplies the N(0,1) identity PCA weights (0 = the mean face)"},
    {"head.identity_modes", RCP_INT, "100", 0, 100, NULL, 0, 0,
     "number of identity PCA modes used (the first N of ICT's 100)"},
    {"head.identity_pool", RCP_INT, "0", 0, 1000000000, NULL, 0, 0,
     "identities shown: sample i shows identity i % N (its identity weights and identity_scale "
     "drawn from the identity's seed) and the splits keep each identity in one split; 0 = every "
     "sample its own identity"},
    {"head.expression", RCP_CHOICE, "\"neutral\"", 0, 0, expressions, 0, 0,
     "expression preset; \"random\" mixes the 53 ARKit shapes sparsely"},
    {"head.expression_intensity", RCP_DIST, "1.0", 0, 1, NULL, 0, 0,
     "scale of the expression preset's shape weights"},
    {"head.random_expression_sparsity", RCP_DIST, "0.85", 0, 1, NULL, 0, 0,
     "fraction of the 53 shapes left at zero by the \"random\" preset"},
    {"head.yaw_deg", RCP_DIST, "0", -90, 90, NULL, 0, 0,
     "head yaw about the neck in degrees (+ = turning to the subject's left)"},
    {"head.pitch_deg", RCP_DIST, "0", -60, 60, NULL, 0, 0,
     "head pitch in degrees (+ = chin down: the face tilts towards the chest, the forehead comes "
     "towards a frontal camera; the annotation's head_pose.pitch_deg has the same sign)"},
    {"head.roll_deg", RCP_DIST, "0", -45, 45, NULL, 0, 0,
     "head roll in degrees (+ = the top of the head towards the subject's right shoulder, as head_pose.roll_deg)"},
    {"head.gaze_yaw_deg", RCP_DIST, "0", -40, 40, NULL, 0, 0,
     "eye gaze yaw relative to the head in degrees (+ = subject's left)"},
    {"head.gaze_pitch_deg", RCP_DIST, "0", -30, 30, NULL, 0, 0,
     "eye gaze pitch relative to the head in degrees (+ = looking up: the opposite sign to head.pitch_deg, the same as the annotation's gaze pitch_deg)"},
    {"head.blink", RCP_DIST, "0", 0, 1, NULL, 0, 0, "eyelid closure (0 open, 1 closed)"},
    {"head.pupil", RCP_DIST, "0.5", 0, 1, NULL, 0, 0,
     "pupil dilation: 0 = the model's rest pupil (ICT's neutral, mid-sized), 1 = fully dilated "
     "(ICT's PupilDilate shape), linear in between (the model's constricted range, below 0, is "
     "not used)"},

    {"appearance.fitzpatrick", RCP_CHOICE,
     "{ choice = [\"I\", \"II\", \"III\", \"IV\", \"V\", \"VI\"] }", 0, 0, fitzpatrick, 0, 0,
     "Fitzpatrick skin type, as a Roman numeral string \"I\" .. \"VI\""},
    {"appearance.age", RCP_DIST, "{ uniform = [20, 70] }", 18, 90, NULL, 0, 0, "apparent age in years"},
    {"appearance.freckles", RCP_DIST, "0.1", 0, 1, NULL, 0, 0, "freckle density"},
    {"appearance.moles", RCP_DIST, "0.1", 0, 1, NULL, 0, 0, "mole density"},
    {"appearance.redness", RCP_DIST, "0.2", 0, 1, NULL, 0, 0, "skin redness (hemoglobin) variation"},
    {"appearance.makeup", RCP_FLAG, "false", 0, 1, NULL, 0, 0, "probability of makeup"},
    {"appearance.pores", RCP_DIST, "0.5", 0, 1, NULL, 0, 0, "pore strength in the normal map"},
    {"appearance.wrinkles", RCP_DIST, "0.3", 0, 1, NULL, 0, 0,
     "wrinkle strength (added to what age implies)"},

    {"eyes.iris_color", RCP_CHOICE,
     "{ choice = [\"brown\", \"dark_brown\", \"hazel\", \"amber\", \"green\", \"blue\", \"grey\"], "
     "weights = [30, 25, 10, 5, 8, 15, 7] }",
     0, 0, iris_colors, 0, 0, "iris colour"},
    {"eyes.sclera_redness", RCP_DIST, "0.1", 0, 1, NULL, 0, 0, "visible vessels in the sclera"},

    {"hair.style", RCP_CHOICE, "\"short\"", 0, 0, hair_styles, 0, 0, "hairstyle"},
    {"hair.length_scale", RCP_DIST, "1.0", 0.1, 3, NULL, 0, 0, "multiplies the style's strand length"},
    {"hair.density", RCP_DIST, "1.0", 0, 2, NULL, 0, 0, "multiplies the style's strand count"},
    {"hair.curl", RCP_DIST, "0.0", 0, 1, NULL, 0, 0, "added curl (0 straight, 1 tight curls)"},
    {"hair.frizz", RCP_DIST, "0.1", 0, 1, NULL, 0, 0, "per-strand noise"},
    {"hair.clumping", RCP_DIST, "0.3", 0, 1, NULL, 0, 0, "how strongly strands gather into clumps"},
    {"hair.volume", RCP_DIST, "1.0", 0, 2, NULL, 0, 0, "how far hair stands off the scalp"},
    {"hair.gravity", RCP_DIST, "1.0", 0, 2, NULL, 0, 0, "how strongly long hair falls"},
    {"hair.eumelanin", RCP_DIST, "{ uniform = [0.2, 0.9] }", 0, 1, NULL, 0, 0,
     "brown-black pigment (0 none, 1 black)"},
    {"hair.pheomelanin", RCP_DIST, "{ uniform = [0.0, 0.3] }", 0, 1, NULL, 0, 0,
     "red-yellow pigment"},
    {"hair.grey", RCP_DIST, "0.0", 0, 1, NULL, 0, 0, "fraction of unpigmented (grey) strands"},
    {"hair.facial_hair", RCP_CHOICE, "\"none\"", 0, 0, facial_hair, 0, 0, "facial hair style"},
    {"hair.eyebrow_density", RCP_DIST, "1.0", 0, 2, NULL, 0, 0, "multiplies the eyebrow strand count"},

    {"teeth.missing_prob", RCP_DIST, "0.02", 0, 1, NULL, 0, 0, "probability each tooth is missing"},
    {"teeth.discoloration", RCP_DIST, "0.2", 0, 1, NULL, 0, 0, "yellowing of the enamel"},
    {"teeth.erosion", RCP_DIST, "0.1", 0, 1, NULL, 0, 0, "wear of the incisal edges"},
    {"teeth.cavity_prob", RCP_DIST, "0.02", 0, 1, NULL, 0, 0, "probability each tooth has a cavity"},

    {"lighting.hdri", RCP_CHOICE,
     "{ choice = [\"city\", \"courtyard\", \"forest\", \"interior\", \"night\", \"studio\", "
     "\"sunrise\", \"sunset\"] }",
     0, 0, hdris, 0, RCP_F_PATHS,
     "environment map: a Blender studio-world name (looked up in lighting.search_path) or a "
     "path to an .exr/.hdr file, or a folder (\"hdris/\") or glob (\"hdris/*.exr\") of them: each "
     "sample then draws one file uniformly from the sorted matches"},
    {"lighting.search_path", RCP_STRINGS, "[\"" SP_BLENDER_HDRI_DIR "\"]",
     0, 64, NULL, 0, RCP_F_DIRS, "directories where a bare lighting.hdri name NAME is NAME.exr"},
    {"lighting.rotation_deg", RCP_DIST, "{ uniform = [0, 360] }", -360, 360, NULL, 0, 0,
     "rotation of the environment about the vertical axis in degrees"},
    {"lighting.exposure_ev", RCP_DIST, "0", -10, 10, NULL, 0, 0, "exposure in stops"},
    {"lighting.key_light", RCP_FLAG, "false", 0, 1, NULL, 0, 0,
     "probability of an extra area key light"},
    {"lighting.key_intensity", RCP_DIST, "1.0", 0, 100, NULL, 0, 0,
     "key light intensity relative to the environment's mean radiance"},
    {"lighting.cache_mb", RCP_INT, "512", 1, 1e6, NULL, 0, 0,
     "memory bound of the decoded-HDRI cache in MB (least recently used maps are dropped; a "
     "map takes about 24 bytes per texel, 50 MB for 2048x1024)"},
    {"lighting.source", RCP_CHOICE, "\"hdri\"", 0, 0, light_sources, 0, 0,
     "light source: \"hdri\" (lighting.hdri), \"sky\" (a Preetham daylight sky with a sun disc, "
     "lighting.sky_*) or \"studio\" (lighting.area_* area lights and a backdrop, in a dim room); "
     "--set lighting.hdri without --set lighting.source makes it \"hdri\""},
    {"lighting.sky_sun_elevation_deg", RCP_DIST, "{ uniform = [5, 70] }", -10, 90, NULL, 0, 0,
     "sky: the sun's elevation above the horizon in degrees (<= 0: set, a dusk sky)"},
    {"lighting.sky_sun_azimuth_deg", RCP_DIST, "0", -360, 360, NULL, 0, 0,
     "sky: the sun's azimuth in the environment map (0 = behind the head, 180 = in front of the face), "
     "turned with lighting.rotation_deg"},
    {"lighting.sky_turbidity", RCP_DIST, "{ uniform = [2, 6] }", 1.7, 10, NULL, 0, 0,
     "sky: atmospheric turbidity (2 clear, 10 hazy)"},
    {"lighting.sky_ground_albedo", RCP_DIST, "0.2", 0, 1, NULL, 0, 0,
     "sky: albedo of the ground below the horizon"},
    {"lighting.area_count", RCP_DIST, "{ uniform = [0.5, 3.5] }", 0.5, 4.5, NULL, 0, 0,
     "studio: number of area lights, rounded to the nearest integer (1 to 4)"},
    {"lighting.area_shape", RCP_CHOICE, "{ choice = [\"rect\", \"sphere\"], weights = [3, 1] }", 0, 0,
     area_shapes, 0, 0, "studio: shape of each area light (rectangle softbox or sphere)"},
    {"lighting.area_size_m", RCP_DIST, "{ uniform = [0.1, 1.2] }", 0.01, 5, NULL, 0, 0,
     "studio: edge of a square area light or diameter of a sphere, metres (small = hard light)"},
    {"lighting.area_distance_m", RCP_DIST, "{ uniform = [0.8, 2.5] }", 0.2, 20, NULL, 0, 0,
     "studio: distance of each area light from the face centre, metres"},
    {"lighting.area_elevation_deg", RCP_DIST, "{ uniform = [-10, 60] }", -89, 89, NULL, 0, 0,
     "studio: elevation of each area light seen from the face centre, degrees (90 = above)"},
    {"lighting.area_azimuth_deg", RCP_DIST, "{ uniform = [-100, 100] }", -180, 180, NULL, 0, 0,
     "studio: azimuth of each area light around the head, degrees (0 = in front of the face, "
     "+90 = the subject's left)"},
    {"lighting.area_kelvin", RCP_DIST, "{ uniform = [3000, 7000] }", 1667, 25000, NULL, 0, 0,
     "studio: colour temperature of each area light in kelvin"},
    {"lighting.area_intensity", RCP_DIST, "{ uniform = [1, 4] }", 0, 100, NULL, 0, 0,
     "studio: irradiance of each area light at the face centre (on a surface facing it)"},
    {"lighting.area_backdrop_color", RCP_FLOATS, "[0.18, 0.18, 0.18]", 0, 1, NULL, 3, 0,
     "studio: linear RGB albedo of the backdrop behind the head (background label 0)"},

    {"background.mode", RCP_CHOICE, "\"hdri\"", 0, 0, bg_modes, 0, 0,
     "\"hdri\": the environment; \"color\": background.color; \"hdri_blur\": a blurred environment; "
     "\"image\": a random crop of a file of background.images; \"texture\": a procedural texture "
     "(background.texture); a name or a choice drawn per sample"},
    {"background.color", RCP_FLOATS, "[0.5, 0.5, 0.5]", 0, 1, NULL, 3, 0,
     "linear RGB background (mode = \"color\")"},
    {"background.color_random", RCP_FLAG, "false", 0, 1, NULL, 0, 0,
     "probability that the colour (mode color) is drawn per channel in [color_min, color_max] "
     "instead of background.color"},
    {"background.color_min", RCP_FLOATS, "[0.0, 0.0, 0.0]", 0, 1, NULL, 3, 0,
     "linear RGB lower bound of drawn colours (color_random, textures)"},
    {"background.color_max", RCP_FLOATS, "[1.0, 1.0, 1.0]", 0, 1, NULL, 3, 0,
     "linear RGB upper bound of drawn colours (color_random, textures)"},
    {"background.images", RCP_STRINGS, "[]", 0, 64, NULL, 0, RCP_F_DIRS,
     "files, folders or globs of background photos (.png, .jpg, .jpeg, .exr, .hdr, .tif) for mode "
     "image; relative to the recipe; one file is drawn uniformly per sample from all matches"},
    {"background.image_zoom", RCP_DIST, "{ uniform = [1, 2] }", 1, 16, NULL, 0, 0,
     "mode image: the crop covers 1/zoom of the largest crop of the image's aspect (1: the "
     "whole height or width); its position is drawn uniformly"},
    {"background.texture", RCP_CHOICE, "{ choice = [\"noise\", \"stripes\", \"checks\", \"gradient\"] }",
     0, 0, bg_textures, 0, 0, "mode texture: value-noise fBm, stripes, checks or a linear gradient"},
    {"background.texture_scale", RCP_DIST, "{ uniform = [2, 12] }", 0.5, 64, NULL, 0, 0,
     "mode texture: pattern periods across the image height"},

    {"sensor.exposure_ev", RCP_DIST, "0", -16, 16, NULL, 0, 0,
     "exposure in stops: linear RGB times 2^ev (first of the sensor steps)"},
    {"sensor.noise_shot", RCP_DIST, "0", 0, 10, NULL, 0, 0,
     "shot noise: Poisson-Gaussian sensor noise in linear light (after exposure), variance "
     "noise_shot * x + noise_read^2 for a linear value x; noise_shot is the linear value of one "
     "photo-electron (e.g. 0.002); 0 = none"},
    {"sensor.noise_read", RCP_DIST, "0", 0, 10, NULL, 0, 0,
     "read noise: its standard deviation in linear units (e.g. 0.002); 0 = none"},
    {"sensor.white_balance_kelvin", RCP_DIST, "0", 0, 25000, NULL, 0, 0,
     "white balance: the colour temperature in kelvin the camera assumes the light has (it "
     "divides by that black body's colour, luminance kept): lower than the light's makes the "
     "image bluer, higher warmer; 0 = off (1667-25000 used, clamped)"},
    {"sensor.white_balance_tint", RCP_DIST, "0", -2, 2, NULL, 0, 0,
     "white balance tint: the assumed illuminant's green times 2^tint (+ = more magenta image, "
     "- = greener); used with white_balance_kelvin > 0"},
    {"sensor.response", RCP_CHOICE, "\"linear\"", 0, 0, responses, 0, 0,
     "camera tone curve in linear light before the display transform: \"linear\" (none), "
     "\"contrast\" 0.18 (x/0.18)^1.2, \"flat\" 0.18 (x/0.18)^0.8, \"filmic\" "
     "x (1 + x/16) / (1 + x) (linear 4 reaches white)"},
    {"sensor.jpeg_quality", RCP_DIST, "0", 0, 100, NULL, 0, 0,
     "JPEG artefacts: the display-referred image compressed and decompressed at this quality "
     "(rounded; 1-100) before it is written in image.format; 0 = off"},
};
const int rcp_schema_len = (int)(sizeof rcp_schema / sizeof rcp_schema[0]);

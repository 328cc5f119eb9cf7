/* sc_camera: the one look-at camera, and framing a face from its landmarks.
 *
 * An orbit camera: it sits at target + dist * (sin yaw cos pitch, sin pitch, cos yaw cos pitch)
 * (yaw about world +y from +z, the face's front; pitch up), looks at the target with world +y
 * up, rolled about its optical axis; a pinhole with square pixels whose vertical field of view
 * is fov_deg, principal point at the image centre plus an offset in pixels. Cameras follow
 * rt.h (OpenCV: x right, y down, z forward). Yaw 0, pitch 0, roll 0 is the frontal view: image
 * right is world +x (the subject's left).
 *
 * Framing (the dataset's camera.framing = "face_fill"): the target is the mean of the 468 face
 * landmarks and the distance the one where forehead point 10 to chin point 152 spans a given
 * fraction of the image height.
 *
 * Ownership: plain values in and out; nothing is allocated or kept. */
#ifndef SC_CAMERA_H
#define SC_CAMERA_H

#include "hm.h"
#include "rt.h"

typedef struct sc_orbit {
    float target[3];   /* looked-at point (world) */
    float yaw_deg, pitch_deg, roll_deg;
    float dist;        /* camera centre to target, world units */
    float fov_deg;     /* vertical field of view */
    float principal[2]; /* principal point offset from the image centre, pixels */
} sc_orbit;

/* Fills cam (width x height) and, if cam_pos is non-NULL, the camera centre. */
void sc_camera_orbit(rt_camera *cam, int width, int height, const sc_orbit *o, float cam_pos[3]);

/* Focal length in pixels of a vertical field of view over height pixels. */
float sc_camera_focal(int height, float fov_deg);

/* The face's centre (mean of the 468 face landmarks) and height (point 10 to point 152). */
void sc_face_frame(const hm_head *h, float centre[3], float *face_height);

/* The distance at which a face of face_height fills `fill` of an image height pixels high
 * with focal length fy. */
float sc_face_fill_distance(float face_height, float fy, float fill, int height);

/* The face's height on screen (point 10 to point 152, pixels): the hair level of detail. */
float sc_face_pixels(const rt_camera *cam, const hm_head *h);

/* ---- lens and shutter ---- */

/* The nominal sensor the f-number refers to: full-frame 35 mm, 24 mm high. A camera whose
 * vertical field of view covers SC_SENSOR_HEIGHT_M has the lens focal length
 * f = SC_SENSOR_HEIGHT_M fy / height (metres; 30 degrees: 44.8 mm). */
#define SC_SENSOR_HEIGHT_M 0.024f

typedef struct sc_lens {
    float fstop;            /* f-number N; <= 0: pinhole */
    float focus_dist;       /* camera-space depth of the plane in focus (world units, metres) */
    float motion_px;        /* shake over the shutter: the image centre moves this many pixels */
    float motion_angle_deg; /* direction of that streak in the image (0 = +x, 90 = +y down) */
} sc_lens;

/* Lens focal length in metres of cam on the nominal sensor. */
float sc_camera_lens_focal_m(const rt_camera *cam);

/* Sets cam's thin lens (aperture radius f / (2N) in world units, metres as the generator
 * uses them, focused at lens->focus_dist) and shutter rotation from lens; fields of a
 * zero sc_lens leave the pinhole. */
void sc_camera_lens(rt_camera *cam, const sc_lens *lens);

/* Camera-space depth z_c of a world point (negative behind the camera). */
float sc_camera_depth(const rt_camera *cam, const float p[3]);

#endif

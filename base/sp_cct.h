/* sp_cct: colour temperature (kelvin) to a scene-linear Rec.709 colour.
 *
 * The Planckian locus in CIE 1931 xy by the cubic fits of Kim et al. (2002), valid 1667-25000 K
 * (kelvin is clamped to that range), converted to XYZ at Y = 1 and to linear Rec.709 (D65
 * white). Components below 0 (deep red light) are clipped, then the colour is scaled to a
 * luminance (0.2126 R + 0.7152 G + 0.0722 B) of 1, so a light's colour and its intensity are
 * independent. About 6500 K gives ~(1, 1, 1); lower is warmer (redder), higher is bluer. Used by
 * area lights (a light's colour temperature) and white balance (the camera's). */
#ifndef SP_CCT_H
#define SP_CCT_H

/* The colour of a black body at kelvin, luminance 1. */
void sp_cct_rgb(double kelvin, float rgb[3]);

/* The CIE 1931 chromaticity of the Planckian locus at kelvin (clamped as above). */
void sp_cct_xy(double kelvin, double *x, double *y);

#endif

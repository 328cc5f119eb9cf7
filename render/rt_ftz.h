/* rt_ftz: flush denormals to zero on the calling thread (Embree's advice for speed);
 * every render thread calls it once at start. */
#ifndef RT_FTZ_H
#define RT_FTZ_H
void rt_set_ftz_daz(void);
#endif

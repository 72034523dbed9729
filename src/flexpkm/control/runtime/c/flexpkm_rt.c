/* flexpkm_rt: controller + plant simulator of one sampled loop (see flexpkm_rt.h).
 * Pure arithmetic on fixed arrays: no operating-system or library call. */
#include "flexpkm_rt.h"

void flexpkm_rt_reset(flexpkm_rt_state *s)
{
    int i;
    for (i = 0; i < FLEXPKM_RT_NX; ++i) {
        s->x[i] = 0.0;
        s->x_next[i] = 0.0;
    }
    for (i = 0; i < FLEXPKM_RT_DELAY_SLOTS; ++i) {
        s->delayed[i] = 0.0;
    }
    s->head = 0;
    flexpkm_irc_reset(&s->controller);
}

double flexpkm_rt_plant_output(const flexpkm_rt_state *s)
{
    int i;
    double y = 0.0;
    for (i = 0; i < FLEXPKM_RT_NX; ++i) {
        y += flexpkm_rt_Cy[i] * s->x[i];
    }
    return y;
}

double flexpkm_rt_plant_measured(const flexpkm_rt_state *s)
{
    int i;
    double m = 0.0;
    for (i = 0; i < FLEXPKM_RT_NX; ++i) {
        m += flexpkm_rt_Cm[i] * s->x[i];
    }
    return m;
}

void flexpkm_rt_plant_update(flexpkm_rt_state *s, double v)
{
    int i, j;
    for (i = 0; i < FLEXPKM_RT_NX; ++i) {
        double acc = 0.0;
        for (j = 0; j < FLEXPKM_RT_NX; ++j) {
            acc += flexpkm_rt_Ad[i][j] * s->x[j];
        }
        s->x_next[i] = acc + flexpkm_rt_Bd[i] * v;
    }
    for (i = 0; i < FLEXPKM_RT_NX; ++i) {
        s->x[i] = s->x_next[i];
    }
}

double flexpkm_rt_controller(flexpkm_rt_state *s, double m)
{
    return flexpkm_irc_step(&s->controller, m);
}

double flexpkm_rt_step(flexpkm_rt_state *s, double d, int closed, double *y)
{
    double u = 0.0;
    double v;
#if FLEXPKM_RT_DELAY > 0
    v = d + s->delayed[s->head];
    if (closed) {
        u = flexpkm_rt_controller(s, flexpkm_rt_plant_measured(s) + FLEXPKM_RT_DM * v);
    }
    s->delayed[s->head] = u;
    s->head = (s->head + 1) % FLEXPKM_RT_DELAY;
#else
    if (closed) {
        u = flexpkm_rt_controller(s, flexpkm_rt_plant_measured(s)); /* Dm = 0 (checked) */
    }
    v = d + u;
#endif
    *y = flexpkm_rt_plant_output(s) + FLEXPKM_RT_DY * v;
    flexpkm_rt_plant_update(s, v);
    return u;
}

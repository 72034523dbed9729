/* flexpkm_rt: the sampled loop of flexpkm.control.runtime -- controller + plant simulator.
 *
 * No operating-system call, no allocation, no library call: the two parts build as a
 * library for a user's own real-time target (``flexpkm rt --emit DIR``).  Generated
 * headers give the data:
 *   flexpkm_irc.h             the exported controller (flexpkm.control.export.c_header)
 *   flexpkm_rt_plant_data.h   the exact zero-order-hold discretisation of the plant and
 *                             its anti-aliasing filter (state space in fixed arrays)
 *
 * One sample k of the loop (the model of flexpkm.control.discrete_loop):
 *   v_k = d_k + u_{k - D}         actuator voltage: disturbance + delayed control [V]
 *   m_k = Cm x_k + Dm v_k         measured output (after the anti-aliasing filter) [V]
 *   u_k = K(m_k)                  controller output, negative feedback included [V]
 *   y_k = Cy x_k + Dy v_k         plant output (sensor voltage before the filter) [V]
 *   x_{k+1} = Ad x_k + Bd v_k     D = FLEXPKM_RT_DELAY samples of computation delay
 * (D = 0: v_k = d_k + u_k and Dm = 0.)
 */
#ifndef FLEXPKM_RT_H
#define FLEXPKM_RT_H

#include "flexpkm_irc.h"
#include "flexpkm_rt_plant_data.h"

#if FLEXPKM_RT_DELAY > 0
#define FLEXPKM_RT_DELAY_SLOTS FLEXPKM_RT_DELAY
#else
#define FLEXPKM_RT_DELAY_SLOTS 1
#endif

typedef struct {
    double x[FLEXPKM_RT_NX];                 /* plant + filter state */
    double x_next[FLEXPKM_RT_NX];            /* work array of the update */
    double delayed[FLEXPKM_RT_DELAY_SLOTS];  /* controller outputs waiting for the DAC */
    int head;                                /* oldest entry of delayed[] */
    flexpkm_irc_state controller;            /* second-order sections' state */
} flexpkm_rt_state;

/* Zero state (plant at rest, controller and delay line cleared). */
void flexpkm_rt_reset(flexpkm_rt_state *s);

/* Plant output Cy x [V] (without the feed-through Dy v). */
double flexpkm_rt_plant_output(const flexpkm_rt_state *s);

/* Measured output Cm x [V] (after the anti-aliasing filter; without Dm v). */
double flexpkm_rt_plant_measured(const flexpkm_rt_state *s);

/* x <- Ad x + Bd v for the actuator voltage v [V]. */
void flexpkm_rt_plant_update(flexpkm_rt_state *s, double v);

/* Controller output u = K(m) [V] for the measured sample m [V]. */
double flexpkm_rt_controller(flexpkm_rt_state *s, double m);

/* One sample of the loop for the disturbance d [V]; closed = 0 runs the plant open-loop
 * (the controller is not called, u = 0).  Writes y_k to *y and returns u_k. */
double flexpkm_rt_step(flexpkm_rt_state *s, double d, int closed, double *y);

#endif /* FLEXPKM_RT_H */

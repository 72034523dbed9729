/* flexpkm_rt_main: host program of `flexpkm rt` -- runs the loop of flexpkm_rt.c at the
 * controller's rate on an absolute-deadline schedule and logs it.
 *
 *   flexpkm_rt IN OUT MODE CLOSED FIFO_PRIORITY LOCK
 *     IN             binary: int64 n, then n doubles (the disturbance d_k [V])
 *     OUT            binary log written after the run (see write_log)
 *     MODE           free  = no waiting (deterministic, as fast as possible)
 *                    sleep = clock_nanosleep(TIMER_ABSTIME) to each release time
 *                    busy  = spin on clock_gettime to each release time
 *     CLOSED         1 = closed loop, 0 = open loop (controller not called)
 *     FIFO_PRIORITY  > 0: try SCHED_FIFO at this priority; 0: do not try
 *     LOCK           1: try mlockall(MCL_CURRENT | MCL_FUTURE)
 *
 * Everything is allocated and touched before the loop; inside it there is no allocation,
 * no I/O and no system call other than the clock (and the sleep in MODE sleep).
 * Exit status: 0 ok, 2 bad arguments or input, 3 cannot write the log. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "flexpkm_rt.h"

#define LOG_MAGIC 0x54525046L /* "FPRT" */
#define LOG_VERSION 1L

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + (int64_t)t.tv_nsec;
}

static struct timespec to_timespec(int64_t ns)
{
    struct timespec t;
    t.tv_sec = (time_t)(ns / 1000000000LL);
    t.tv_nsec = (long)(ns % 1000000000LL);
    return t;
}

static int write_log(const char *path, int64_t n, const int64_t flags[4], const double *y,
                     const double *u, const int64_t *latency, const int64_t *compute)
{
    FILE *f = fopen(path, "wb");
    int64_t head[7];
    size_t un = (size_t)n;
    int ok;
    if (f == NULL) {
        return 0;
    }
    head[0] = LOG_MAGIC;
    head[1] = LOG_VERSION;
    head[2] = n;
    head[3] = flags[0]; /* mode: 0 free, 1 sleep, 2 busy */
    head[4] = flags[1]; /* SCHED_FIFO granted */
    head[5] = flags[2]; /* mlockall granted */
    head[6] = flags[3]; /* period [ns] */
    ok = fwrite(head, sizeof head[0], 7, f) == 7 && fwrite(y, sizeof y[0], un, f) == un &&
         fwrite(u, sizeof u[0], un, f) == un &&
         fwrite(latency, sizeof latency[0], un, f) == un &&
         fwrite(compute, sizeof compute[0], un, f) == un;
    return fclose(f) == 0 && ok;
}

int main(int argc, char **argv)
{
    FILE *in;
    int64_t n, k, period, release, t0, t1;
    int64_t flags[4] = {0, 0, 0, 0};
    int mode, closed, priority, lock;
    double *d, *y, *u;
    int64_t *latency, *compute;
    flexpkm_rt_state state;

    if (argc != 7) {
        fprintf(stderr, "usage: %s IN OUT free|sleep|busy CLOSED FIFO_PRIORITY LOCK\n", argv[0]);
        return 2;
    }
    if (strcmp(argv[3], "free") == 0) {
        mode = 0;
    } else if (strcmp(argv[3], "sleep") == 0) {
        mode = 1;
    } else if (strcmp(argv[3], "busy") == 0) {
        mode = 2;
    } else {
        fprintf(stderr, "MODE must be free, sleep or busy, got %s\n", argv[3]);
        return 2;
    }
    closed = atoi(argv[4]) != 0;
    priority = atoi(argv[5]);
    lock = atoi(argv[6]) != 0;

    in = fopen(argv[1], "rb");
    if (in == NULL || fread(&n, sizeof n, 1, in) != 1 || n < 1 || n > 1000000000LL) {
        fprintf(stderr, "cannot read the disturbance file %s\n", argv[1]);
        return 2;
    }
    d = malloc((size_t)n * sizeof *d);
    y = malloc((size_t)n * sizeof *y);
    u = malloc((size_t)n * sizeof *u);
    latency = malloc((size_t)n * sizeof *latency);
    compute = malloc((size_t)n * sizeof *compute);
    if (d == NULL || y == NULL || u == NULL || latency == NULL || compute == NULL) {
        fprintf(stderr, "cannot allocate the log of %lld samples\n", (long long)n);
        return 2;
    }
    if (fread(d, sizeof *d, (size_t)n, in) != (size_t)n) {
        fprintf(stderr, "the disturbance file %s holds fewer than %lld samples\n", argv[1],
                (long long)n);
        return 2;
    }
    fclose(in);
    /* touch every page of the log before the loop (no page fault inside it) */
    memset(y, 0, (size_t)n * sizeof *y);
    memset(u, 0, (size_t)n * sizeof *u);
    memset(latency, 0, (size_t)n * sizeof *latency);
    memset(compute, 0, (size_t)n * sizeof *compute);

    if (lock && mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        flags[2] = 1;
    }
    if (priority > 0) {
        struct sched_param sp;
        memset(&sp, 0, sizeof sp);
        sp.sched_priority = priority;
        if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
            flags[1] = 1;
        }
    }
    flags[0] = mode;
    period = (int64_t)(1.0e9 / FLEXPKM_RT_FS_HZ + 0.5);
    flags[3] = period;

    flexpkm_rt_reset(&state);
    release = now_ns() + 2 * period; /* first release: two periods from now */
    for (k = 0; k < n; ++k) {
        if (mode == 1) {
            struct timespec ts = to_timespec(release);
            while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
            }
        } else if (mode == 2) {
            while (now_ns() < release) {
            }
        }
        t0 = now_ns();
        u[k] = flexpkm_rt_step(&state, d[k], closed, &y[k]);
        t1 = now_ns();
        latency[k] = mode == 0 ? 0 : t0 - release;
        compute[k] = t1 - t0;
        release += period;
    }
    if (!write_log(argv[2], n, flags, y, u, latency, compute)) {
        fprintf(stderr, "cannot write the log %s\n", argv[2]);
        return 3;
    }
    free(d);
    free(y);
    free(u);
    free(latency);
    free(compute);
    return 0;
}

/* ca.c -- collision avoidance by configuration control (thesis Chapter 3, THESIS-SPEC §A).
 * Interface and layouts: ca.h. C99, no allocation, no globals. (First step: the interface; the
 * rows, the step and the loop follow.) */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <string.h>
#include <stdio.h>
#include <time.h>
#include "rt_cfg.h"
#include "ca.h"

#define N RT_N
#define CA_PI 3.14159265358979323846

double ca_jla_weight(double lo, double hi, double buf, double w0, double q, double *qlim)
{
    double d;
    if (q > hi - buf) {
        *qlim = hi;
        d = hi - q;
    } else if (q < lo + buf) {
        *qlim = lo;
        d = q - lo;
    } else {
        *qlim = q;
        return 0.0;
    }
    return d < 0.0 ? 0.5 * w0 : 0.25 * w0 * (1.0 + cos(CA_PI * d / buf));
}

void ca_singular_values(const double *J, double *sv)
{
    int i;
    (void)J;
    for (i = 0; i < 6; i++) sv[i] = 0.0;
}

int ca_rows(ca_sim *c, double t, const double *q, const double *qd, int level, double *Jrows, double *w,
            double *target)
{
    (void)t; (void)q; (void)qd; (void)level; (void)Jrows; (void)w; (void)target;
    snprintf(c->msg, sizeof c->msg, "ca_rows: not built yet");
    return -1;
}

int ca_vel_step(ca_sim *c, double t, const double *q, const double *traj_row, double *qdot)
{
    (void)t; (void)q; (void)traj_row; (void)qdot;
    snprintf(c->msg, sizeof c->msg, "ca_vel_step: not built yet");
    return -1;
}

long ca_run(ca_sim *c, const double *q0, const double *traj, long nk, double dt, double *log)
{
    (void)q0; (void)traj; (void)nk; (void)dt; (void)log;
    snprintf(c->msg, sizeof c->msg, "ca_run: not built yet");
    return 0;
}

double ca_time_step(ca_sim *c, const double *qs, const double *traj, long n, double *us)
{
    (void)c; (void)qs; (void)traj; (void)n; (void)us;
    return 0.0;
}

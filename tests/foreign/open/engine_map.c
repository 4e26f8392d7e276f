/* EngineMap: a mean-value engine as an engine-simulation tool would export it (its own names and
 * value references, vars.h is generated from tests/foreign/open_fmus.py).  The crank torque
 * depends on the crank speed it is given, so a flywheel's speed closes a loop through it:
 *
 *   crankTorque = throttle torqueMax activeCylinders / cylinders   (0 with ignition off)
 *               + pulseAmplitude sin(2 pi pulseFrequency t) - friction crankSpeed
 *
 * at the time the FMU holds (t_n after the step to t_n). */
#include <math.h>

#include "vars.h"

static void model_reset(Model *m) { (void)m; }

static const char *model_check(Model *m) {
    if (!(m->r[R_torqueMax] >= 0.0)) return "torqueMax must be >= 0 N.m";
    if (!(m->r[R_friction] >= 0.0)) return "friction must be >= 0 N.m.s/rad";
    if (m->i[I_cylinders] < 1) return "cylinders must be >= 1";
    return NULL;
}

static void model_outputs(Model *m) {
    double drive = 0.0;
    if (m->i[B_ignition])
        drive = m->r[R_throttle] * m->r[R_torqueMax] * (double)m->i[I_activeCylinders] / (double)m->i[I_cylinders];
    double tau = drive;
    if (m->r[R_pulseAmplitude] != 0.0)
        tau += m->r[R_pulseAmplitude] * sin(2.0 * M_PI * m->r[R_pulseFrequency] * m->time);
    m->r[R_crankTorque] = tau + -(0.0 + m->r[R_friction] * m->r[R_crankSpeed]);
}

static void model_step(Model *m, double h) { (void)m; (void)h; }

#include "fmi2_skeleton.c"

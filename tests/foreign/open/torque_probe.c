/* TorqueProbe: a pass-through (a measurement block another tool inserts into a torque line):
 * torqueOut = torqueIn, and the number of steps taken (an Integer state). */
#include "vars.h"

static void model_reset(Model *m) { m->i[I_steps] = 0; }

static const char *model_check(Model *m) { (void)m; return NULL; }

static void model_outputs(Model *m) { m->r[R_torqueOut] = m->r[R_torqueIn]; }

static void model_step(Model *m, double h) { (void)h; m->i[I_steps] += 1; }

#include "fmi2_skeleton.c"

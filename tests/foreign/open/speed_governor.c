/* SpeedGovernor: a PI speed controller as a controls tool would export it, with Integer and
 * Boolean ports (vars.h is generated from tests/foreign/open_fmus.py):
 *
 *   e = speedTarget - measuredSpeed,  u = Kp (e + integral / Ti),  throttle = clamp(u, 0, 1)
 *   saturated       = u outside [0, 1]                              (Boolean)
 *   cylinderRequest = cylinders, or cylinders / 2 below lowLoad     (Integer: cylinder deactivation)
 *   ignition        = measuredSpeed < overspeed                     (Boolean: fuel cut)
 *
 * The integral (forward Euler, d integral/dt = e) stops while the output saturates (conditional
 * integration against wind-up) and while enable is false; disabled, the throttle is 0. */
#include "vars.h"

static void model_reset(Model *m) { m->r[R_integral] = m->r[R_integralStart]; }

static const char *model_check(Model *m) {
    if (!(m->r[R_Ti] > 0.0)) return "Ti must be > 0 s";
    if (m->i[I_cylinders] < 2) return "cylinders must be >= 2";
    return NULL;
}

static void model_outputs(Model *m) {
    double e = m->r[R_speedTarget] - m->r[R_measuredSpeed];
    double u = m->r[R_Kp] * (e + m->r[R_integral] / m->r[R_Ti]);
    if (!m->i[B_enable]) u = 0.0;
    double y = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
    m->r[R_throttle] = y;
    m->r[R_error] = e;
    m->i[B_saturated] = y != u;
    m->i[I_cylinderRequest] = y < m->r[R_lowLoad] ? m->i[I_cylinders] / 2 : m->i[I_cylinders];
    m->i[B_ignition] = m->r[R_measuredSpeed] < m->r[R_overspeed];
}

static void model_step(Model *m, double h) {
    if (m->i[B_enable] && !m->i[B_saturated]) m->r[R_integral] += m->r[R_error] * h;
}

#include "fmi2_skeleton.c"

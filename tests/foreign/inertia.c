/*
 * ForeignInertia -- a hand-written FMI 2.0 Co-Simulation FMU of a rotational inertia with six
 * torque inputs, standing in for "another tool's" export of the library's Inertia block.
 *
 * It integrates EXACTLY as components/inertia.py does (velocity Verlet with the closing
 * half-kick deferred to the next step), in the same order of operations, so that a system of
 * these FMUs reproduces the library's FMUs bit for bit.  Build with -ffp-contract=off: a fused
 * multiply-add would round differently from Python's separate multiply and add.
 *
 *   acceleration = (torque1 + ... + torque6) / inertia        (from the current inputs)
 *   speed        = speedStart before the first step, else w_half + 0.5 * a_prev * h_prev
 *   fmi2DoStep(h): a = acceleration at the current inputs;
 *                  w_half = started ? w_half + 0.5 * a * (h_prev + h) : speedStart + 0.5 * a * h;
 *                  angle += w_half * h;  a_prev = a;  h_prev = h;  started = 1
 *
 * angle and speed do not depend on the inputs (so a master can read them first and no algebraic
 * loop forms through a damper); acceleration does.  Value references are deliberately unlike
 * the native block's.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#define FI_GUID "{b3e1a9c4-7d25-4f60-8e1b-2c94d0a7f531}"

/* value references */
#define VR_INERTIA       1
#define VR_ANGLE_START   2
#define VR_SPEED_START   3
#define VR_TORQUE1      11 /* torque1..torque6 are 11..16 */
#define N_TORQUES        6
#define VR_ANGLE        30
#define VR_SPEED        31
#define VR_ACCELERATION 32

typedef enum {
    MODE_INSTANTIATED = 1,
    MODE_INITIALIZATION = 2,
    MODE_STEP = 4,
    MODE_TERMINATED = 8,
    MODE_ERROR = 16
} Mode;

/* everything that makes up the FMU state (copied by Get/SetFMUstate and serialized) */
typedef struct {
    double inertia, angleStart, speedStart;
    double torque[N_TORQUES];
    double angle, w_half, a_prev, h_prev; /* the integrator's state */
    int started;
    double time;
    int mode;
} Snapshot;

#define SNAPSHOT_MAGIC 0x46494e52u /* "FINR" */

typedef struct {
    unsigned int magic;
    Snapshot s;
} SerialImage;

typedef struct {
    char *name;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment env;
    fmi2Boolean loggingOn;
    Snapshot s;
} Inertia;

static const char *const CATEGORY_ERROR = "logStatusError";
static const char *const CATEGORY_CALLS = "logCalls";

static void say(Inertia *m, fmi2Status status, const char *category, const char *fmt, ...)
{
    char text[512];
    va_list args;
    if (m == NULL || m->logger == NULL) return;
    /* errors are always reported; everything else only with debug logging on */
    if (status < fmi2Error && !m->loggingOn) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    m->logger(m->env, m->name, status, category, "%s", text);
}

static fmi2Status fail(Inertia *m, const char *fmt, ...)
{
    char text[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    say(m, fmi2Error, CATEGORY_ERROR, "%s", text);
    return fmi2Error;
}

/* Reject a call made in a mode where it is not allowed. */
static int wrong_mode(Inertia *m, const char *function, int allowed)
{
    if (m == NULL) return 1;
    if (m->s.mode & allowed) return 0;
    fail(m, "%s: not allowed in the current state (%d)", function, m->s.mode);
    return 1;
}

/* the sum in the library's order, (u0+u1+u2+u3+u4+u5)/J, so that it rounds the same */
static double acceleration(const Snapshot *s)
{
    const double *u = s->torque;
    return (u[0] + u[1] + u[2] + u[3] + u[4] + u[5]) / s->inertia;
}

static double speed(const Snapshot *s)
{
    return s->started ? s->w_half + 0.5 * s->a_prev * s->h_prev : s->speedStart;
}

static int is_torque(fmi2ValueReference vr) { return vr >= VR_TORQUE1 && vr < VR_TORQUE1 + N_TORQUES; }

/* ---------------------------------------------------------------------------------------- */
/* inquiry, logging                                                                         */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Inertia *m = (Inertia *)c;
    size_t i;
    if (m == NULL) return fmi2Error;
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL ||
            (strcmp(categories[i], CATEGORY_ERROR) != 0 && strcmp(categories[i], CATEGORY_CALLS) != 0))
            return fail(m, "fmi2SetDebugLogging: unknown log category '%s'",
                        categories[i] ? categories[i] : "(null)");
    }
    m->loggingOn = loggingOn;
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* life cycle                                                                               */

static void set_defaults(Snapshot *s)
{
    memset(s, 0, sizeof *s);
    s->inertia = 1.0e-3;
    s->angleStart = 0.0;
    s->speedStart = 0.0;
    s->mode = MODE_INSTANTIATED;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Inertia *m;
    size_t len;
    (void)fmuResourceLocation;
    (void)visible;

    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) return NULL;
    if (instanceName == NULL || instanceName[0] == '\0') {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, "ForeignInertia", fmi2Error, CATEGORY_ERROR,
                              "%s", "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, CATEGORY_ERROR,
                              "%s", "fmi2Instantiate: ForeignInertia supports co-simulation only");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, FI_GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, CATEGORY_ERROR,
                              "fmi2Instantiate: GUID %s does not match %s", fmuGUID ? fmuGUID : "(null)",
                              FI_GUID);
        return NULL;
    }

    m = (Inertia *)functions->allocateMemory(1, sizeof(Inertia));
    if (m == NULL) return NULL;
    len = strlen(instanceName);
    m->name = (char *)functions->allocateMemory(len + 1, 1);
    if (m->name == NULL) {
        functions->freeMemory(m);
        return NULL;
    }
    memcpy(m->name, instanceName, len + 1);
    m->logger = functions->logger;
    m->allocate = functions->allocateMemory;
    m->release = functions->freeMemory;
    m->env = functions->componentEnvironment;
    m->loggingOn = loggingOn;
    set_defaults(&m->s);
    say(m, fmi2OK, CATEGORY_CALLS, "fmi2Instantiate: %s", instanceName);
    return (fmi2Component)m;
}

void fmi2FreeInstance(fmi2Component c)
{
    Inertia *m = (Inertia *)c;
    fmi2CallbackFreeMemory release;
    if (m == NULL) return;
    say(m, fmi2OK, CATEGORY_CALLS, "fmi2FreeInstance");
    release = m->release;
    release(m->name);
    release(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Inertia *m = (Inertia *)c;
    (void)toleranceDefined;
    (void)tolerance;
    if (wrong_mode(m, "fmi2SetupExperiment", MODE_INSTANTIATED)) return fmi2Error;
    if (stopTimeDefined && stopTime < startTime)
        return fail(m, "fmi2SetupExperiment: stopTime %g is before startTime %g", stopTime, startTime);
    m->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Inertia *m = (Inertia *)c;
    if (wrong_mode(m, "fmi2EnterInitializationMode", MODE_INSTANTIATED)) return fmi2Error;
    m->s.mode = MODE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Inertia *m = (Inertia *)c;
    if (wrong_mode(m, "fmi2ExitInitializationMode", MODE_INITIALIZATION)) return fmi2Error;
    if (!(m->s.inertia > 0.0)) { /* also catches NaN */
        m->s.mode = MODE_ERROR;
        return fail(m, "fmi2ExitInitializationMode: inertia = %g kg.m2 is invalid, it must be > 0", m->s.inertia);
    }
    m->s.mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Inertia *m = (Inertia *)c;
    if (wrong_mode(m, "fmi2Terminate", MODE_STEP)) return fmi2Error;
    m->s.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Inertia *m = (Inertia *)c;
    if (m == NULL) return fmi2Error;
    set_defaults(&m->s);
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* variable access                                                                          */

#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED | MODE_ERROR)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Inertia *m = (Inertia *)c;
    size_t i;
    if (wrong_mode(m, "fmi2GetReal", ANY_MODE)) return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(m, "fmi2GetReal: NULL argument");
    for (i = 0; i < nvr; i++) {
        if (is_torque(vr[i])) {
            value[i] = m->s.torque[vr[i] - VR_TORQUE1];
            continue;
        }
        switch (vr[i]) {
        case VR_INERTIA: value[i] = m->s.inertia; break;
        case VR_ANGLE_START: value[i] = m->s.angleStart; break;
        case VR_SPEED_START: value[i] = m->s.speedStart; break;
        case VR_ANGLE: value[i] = m->s.angle; break;
        case VR_SPEED: value[i] = speed(&m->s); break;
        case VR_ACCELERATION: value[i] = acceleration(&m->s); break;
        default: return fail(m, "fmi2GetReal: unknown value reference %u", (unsigned)vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Inertia *m = (Inertia *)c;
    size_t i;
    int parameters_open;
    if (wrong_mode(m, "fmi2SetReal", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP)) return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(m, "fmi2SetReal: NULL argument");
    parameters_open = (m->s.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)) != 0;
    /* validate everything first so that a failing call changes nothing */
    for (i = 0; i < nvr; i++) {
        if (is_torque(vr[i])) continue;
        switch (vr[i]) {
        case VR_INERTIA:
        case VR_ANGLE_START:
        case VR_SPEED_START:
            if (!parameters_open)
                return fail(m, "fmi2SetReal: parameter with value reference %u is fixed after initialization",
                            (unsigned)vr[i]);
            break;
        case VR_ANGLE:
        case VR_SPEED:
        case VR_ACCELERATION:
            return fail(m, "fmi2SetReal: value reference %u is an output and cannot be set", (unsigned)vr[i]);
        default:
            return fail(m, "fmi2SetReal: unknown value reference %u", (unsigned)vr[i]);
        }
    }
    for (i = 0; i < nvr; i++) {
        if (is_torque(vr[i])) {
            m->s.torque[vr[i] - VR_TORQUE1] = value[i];
            continue;
        }
        switch (vr[i]) {
        case VR_INERTIA: m->s.inertia = value[i]; break;
        /* before the first step the angle is its start value (the library's initial state) */
        case VR_ANGLE_START: m->s.angleStart = m->s.angle = value[i]; break;
        case VR_SPEED_START: m->s.speedStart = value[i]; break;
        default: break;
        }
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* derivatives                                                                              */

/* Only acceleration depends on the inputs, each torque with 1/inertia; angle and speed depend on none. */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    Inertia *m = (Inertia *)c;
    size_t i, j;
    double dtorque = 0.0;
    if (wrong_mode(m, "fmi2GetDirectionalDerivative", MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED))
        return fmi2Error;
    if ((nUnknown > 0 && (vUnknown_ref == NULL || dvUnknown == NULL)) ||
        (nKnown > 0 && (vKnown_ref == NULL || dvKnown == NULL)))
        return fail(m, "fmi2GetDirectionalDerivative: NULL argument");
    for (j = 0; j < nKnown; j++) {
        if (!is_torque(vKnown_ref[j]))
            return fail(m, "fmi2GetDirectionalDerivative: value reference %u is not an input",
                        (unsigned)vKnown_ref[j]);
        dtorque += dvKnown[j];
    }
    for (i = 0; i < nUnknown; i++) {
        switch (vUnknown_ref[i]) {
        case VR_ANGLE:
        case VR_SPEED: dvUnknown[i] = 0.0; break;
        case VR_ACCELERATION: dvUnknown[i] = dtorque / m->s.inertia; break;
        default:
            return fail(m, "fmi2GetDirectionalDerivative: value reference %u is not an output",
                        (unsigned)vUnknown_ref[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Inertia *)c, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Inertia *)c, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
}

/* ---------------------------------------------------------------------------------------- */
/* stepping                                                                                 */

/* The library's leapfrog step (components/inertia.py update), term for term. */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Inertia *m = (Inertia *)c;
    Snapshot *s;
    double a, h = communicationStepSize;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (wrong_mode(m, "fmi2DoStep", MODE_STEP)) return fmi2Error;
    if (h < 0.0) return fail(m, "fmi2DoStep: negative communication step size %g", h);
    s = &m->s;
    a = acceleration(s); /* the torques held over the step are those set at its start */
    if (s->started)
        s->w_half += 0.5 * a * (s->h_prev + h);
    else
        s->w_half = s->speedStart + 0.5 * a * h;
    s->angle += s->w_half * h;
    s->a_prev = a;
    s->h_prev = h;
    s->started = 1;
    s->time = currentCommunicationPoint + h;
    return fmi2OK;
}


#define FMU_MODEL Inertia
#define MODEL_LABEL "ForeignInertia"
#include "fmi2_common.c"

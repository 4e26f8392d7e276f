/*
 * ForeignSpring -- a hand-written FMI 2.0 Co-Simulation FMU of a rotational
 * spring-damper, standing in for "another tool's" export of the same physics.
 *
 *   tau      = stiffness * (angleB - angleA - angleOffset) + damping * (speedB - speedA)
 *   torqueA  = +tau     (torque acting on the inertia attached at flange A)
 *   torqueB  = -tau
 *   springTorque = tau
 *
 * The element is memoryless: all outputs are direct feedthrough of the inputs
 * and are recomputed on every fmi2GetReal, so no fmi2DoStep is needed after
 * fmi2SetReal.  Value references are deliberately unlike the native block's.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#define FS_GUID "{5f0c2d7e-4b1a-4e3c-9a61-0d7f6c2b9e14}"

/* value references */
#define VR_STIFFNESS     100
#define VR_DAMPING       101
#define VR_ANGLE_OFFSET  102
#define VR_ANGLE_A         7
#define VR_SPEED_A         8
#define VR_ANGLE_B         9
#define VR_SPEED_B        10
#define VR_TORQUE_A       20
#define VR_TORQUE_B       21
#define VR_SPRING_TORQUE  22

typedef enum {
    MODE_INSTANTIATED = 1,
    MODE_INITIALIZATION = 2,
    MODE_STEP = 4,
    MODE_TERMINATED = 8,
    MODE_ERROR = 16
} Mode;

/* everything that makes up the FMU state (copied by Get/SetFMUstate and serialized) */
typedef struct {
    double stiffness, damping, angleOffset;
    double angleA, speedA, angleB, speedB;
    double time;
    int mode;
} Snapshot;

#define SNAPSHOT_MAGIC 0x46535052u /* "FSPR" */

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
} Spring;

static const char *const CATEGORY_ERROR = "logStatusError";
static const char *const CATEGORY_CALLS = "logCalls";

static void say(Spring *sp, fmi2Status status, const char *category, const char *fmt, ...)
{
    char text[512];
    va_list args;
    if (sp == NULL || sp->logger == NULL) return;
    /* errors are always reported; everything else only with debug logging on */
    if (status < fmi2Error && !sp->loggingOn) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    sp->logger(sp->env, sp->name, status, category, "%s", text);
}

static fmi2Status fail(Spring *sp, const char *fmt, ...)
{
    char text[512];
    va_list args;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    say(sp, fmi2Error, CATEGORY_ERROR, "%s", text);
    return fmi2Error;
}

/* Reject a call made in a mode where it is not allowed. */
static int wrong_mode(Spring *sp, const char *function, int allowed)
{
    if (sp == NULL) return 1;
    if (sp->s.mode & allowed) return 0;
    fail(sp, "%s: not allowed in the current state (%d)", function, sp->s.mode);
    return 1;
}

static double spring_torque(const Snapshot *s)
{
    return s->stiffness * (s->angleB - s->angleA - s->angleOffset) + s->damping * (s->speedB - s->speedA);
}

/* ---------------------------------------------------------------------------------------- */
/* inquiry, logging                                                                         */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Spring *sp = (Spring *)c;
    size_t i;
    if (sp == NULL) return fmi2Error;
    for (i = 0; i < nCategories; i++) {
        if (categories[i] == NULL ||
            (strcmp(categories[i], CATEGORY_ERROR) != 0 && strcmp(categories[i], CATEGORY_CALLS) != 0))
            return fail(sp, "fmi2SetDebugLogging: unknown log category '%s'",
                        categories[i] ? categories[i] : "(null)");
    }
    sp->loggingOn = loggingOn;
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* life cycle                                                                               */

static void set_defaults(Snapshot *s)
{
    s->stiffness = 1.0e4;
    s->damping = 0.0;
    s->angleOffset = 0.0;
    s->angleA = s->speedA = s->angleB = s->speedB = 0.0;
    s->time = 0.0;
    s->mode = MODE_INSTANTIATED;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Spring *sp;
    size_t len;
    (void)fmuResourceLocation;
    (void)visible;

    if (functions == NULL || functions->allocateMemory == NULL || functions->freeMemory == NULL) return NULL;
    if (instanceName == NULL || instanceName[0] == '\0') {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, "ForeignSpring", fmi2Error, CATEGORY_ERROR,
                              "%s", "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, CATEGORY_ERROR,
                              "%s", "fmi2Instantiate: ForeignSpring supports co-simulation only");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, FS_GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, CATEGORY_ERROR,
                              "fmi2Instantiate: GUID %s does not match %s", fmuGUID ? fmuGUID : "(null)",
                              FS_GUID);
        return NULL;
    }

    sp = (Spring *)functions->allocateMemory(1, sizeof(Spring));
    if (sp == NULL) return NULL;
    len = strlen(instanceName);
    sp->name = (char *)functions->allocateMemory(len + 1, 1);
    if (sp->name == NULL) {
        functions->freeMemory(sp);
        return NULL;
    }
    memcpy(sp->name, instanceName, len + 1);
    sp->logger = functions->logger;
    sp->allocate = functions->allocateMemory;
    sp->release = functions->freeMemory;
    sp->env = functions->componentEnvironment;
    sp->loggingOn = loggingOn;
    set_defaults(&sp->s);
    say(sp, fmi2OK, CATEGORY_CALLS, "fmi2Instantiate: %s", instanceName);
    return (fmi2Component)sp;
}

void fmi2FreeInstance(fmi2Component c)
{
    Spring *sp = (Spring *)c;
    fmi2CallbackFreeMemory release;
    if (sp == NULL) return;
    say(sp, fmi2OK, CATEGORY_CALLS, "fmi2FreeInstance");
    release = sp->release;
    release(sp->name);
    release(sp);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Spring *sp = (Spring *)c;
    (void)toleranceDefined;
    (void)tolerance;
    if (wrong_mode(sp, "fmi2SetupExperiment", MODE_INSTANTIATED)) return fmi2Error;
    if (stopTimeDefined && stopTime < startTime)
        return fail(sp, "fmi2SetupExperiment: stopTime %g is before startTime %g", stopTime, startTime);
    sp->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Spring *sp = (Spring *)c;
    if (wrong_mode(sp, "fmi2EnterInitializationMode", MODE_INSTANTIATED)) return fmi2Error;
    sp->s.mode = MODE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Spring *sp = (Spring *)c;
    if (wrong_mode(sp, "fmi2ExitInitializationMode", MODE_INITIALIZATION)) return fmi2Error;
    if (!(sp->s.stiffness >= 0.0)) { /* also catches NaN */
        sp->s.mode = MODE_ERROR;
        return fail(sp, "fmi2ExitInitializationMode: stiffness = %g N.m/rad is invalid, it must be >= 0",
                    sp->s.stiffness);
    }
    sp->s.mode = MODE_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Spring *sp = (Spring *)c;
    if (wrong_mode(sp, "fmi2Terminate", MODE_STEP)) return fmi2Error;
    sp->s.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Spring *sp = (Spring *)c;
    if (sp == NULL) return fmi2Error;
    set_defaults(&sp->s);
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* variable access                                                                          */

#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED | MODE_ERROR)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Spring *sp = (Spring *)c;
    size_t i;
    double tau;
    if (wrong_mode(sp, "fmi2GetReal", ANY_MODE)) return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(sp, "fmi2GetReal: NULL argument");
    tau = spring_torque(&sp->s);
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_STIFFNESS: value[i] = sp->s.stiffness; break;
        case VR_DAMPING: value[i] = sp->s.damping; break;
        case VR_ANGLE_OFFSET: value[i] = sp->s.angleOffset; break;
        case VR_ANGLE_A: value[i] = sp->s.angleA; break;
        case VR_SPEED_A: value[i] = sp->s.speedA; break;
        case VR_ANGLE_B: value[i] = sp->s.angleB; break;
        case VR_SPEED_B: value[i] = sp->s.speedB; break;
        case VR_TORQUE_A: value[i] = tau; break;
        case VR_TORQUE_B: value[i] = -tau; break;
        case VR_SPRING_TORQUE: value[i] = tau; break;
        default: return fail(sp, "fmi2GetReal: unknown value reference %u", (unsigned)vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Spring *sp = (Spring *)c;
    size_t i;
    int parameters_open;
    if (wrong_mode(sp, "fmi2SetReal", MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP)) return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(sp, "fmi2SetReal: NULL argument");
    parameters_open = (sp->s.mode & (MODE_INSTANTIATED | MODE_INITIALIZATION)) != 0;
    /* validate everything first so that a failing call changes nothing */
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_STIFFNESS:
        case VR_DAMPING:
        case VR_ANGLE_OFFSET:
            if (!parameters_open)
                return fail(sp, "fmi2SetReal: parameter with value reference %u is fixed after initialization",
                            (unsigned)vr[i]);
            break;
        case VR_ANGLE_A:
        case VR_SPEED_A:
        case VR_ANGLE_B:
        case VR_SPEED_B:
            break;
        case VR_TORQUE_A:
        case VR_TORQUE_B:
        case VR_SPRING_TORQUE:
            return fail(sp, "fmi2SetReal: value reference %u is an output and cannot be set", (unsigned)vr[i]);
        default:
            return fail(sp, "fmi2SetReal: unknown value reference %u", (unsigned)vr[i]);
        }
    }
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case VR_STIFFNESS: sp->s.stiffness = value[i]; break;
        case VR_DAMPING: sp->s.damping = value[i]; break;
        case VR_ANGLE_OFFSET: sp->s.angleOffset = value[i]; break;
        case VR_ANGLE_A: sp->s.angleA = value[i]; break;
        case VR_SPEED_A: sp->s.speedA = value[i]; break;
        case VR_ANGLE_B: sp->s.angleB = value[i]; break;
        case VR_SPEED_B: sp->s.speedB = value[i]; break;
        default: break;
        }
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* derivatives                                                                              */

/* partial derivative of tau with respect to a known (an input); 0 with *found = 0 if not an input */
static double dtau_dknown(const Snapshot *s, fmi2ValueReference known, int *found)
{
    *found = 1;
    switch (known) {
    case VR_ANGLE_A: return -s->stiffness;
    case VR_SPEED_A: return -s->damping;
    case VR_ANGLE_B: return s->stiffness;
    case VR_SPEED_B: return s->damping;
    default: *found = 0; return 0.0;
    }
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    Spring *sp = (Spring *)c;
    size_t i, j;
    double dtau = 0.0;
    int found;
    if (wrong_mode(sp, "fmi2GetDirectionalDerivative", MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED))
        return fmi2Error;
    if ((nUnknown > 0 && (vUnknown_ref == NULL || dvUnknown == NULL)) ||
        (nKnown > 0 && (vKnown_ref == NULL || dvKnown == NULL)))
        return fail(sp, "fmi2GetDirectionalDerivative: NULL argument");
    for (j = 0; j < nKnown; j++) {
        double g = dtau_dknown(&sp->s, vKnown_ref[j], &found);
        if (!found)
            return fail(sp, "fmi2GetDirectionalDerivative: value reference %u is not an input",
                        (unsigned)vKnown_ref[j]);
        dtau += g * dvKnown[j];
    }
    for (i = 0; i < nUnknown; i++) {
        switch (vUnknown_ref[i]) {
        case VR_TORQUE_A:
        case VR_SPRING_TORQUE: dvUnknown[i] = dtau; break;
        case VR_TORQUE_B: dvUnknown[i] = -dtau; break;
        default:
            return fail(sp, "fmi2GetDirectionalDerivative: value reference %u is not an output",
                        (unsigned)vUnknown_ref[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Spring *)c, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Spring *)c, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
}

/* ---------------------------------------------------------------------------------------- */
/* stepping                                                                                 */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Spring *sp = (Spring *)c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (wrong_mode(sp, "fmi2DoStep", MODE_STEP)) return fmi2Error;
    if (communicationStepSize < 0.0)
        return fail(sp, "fmi2DoStep: negative communication step size %g", communicationStepSize);
    /* memoryless element: nothing to integrate, only the clock advances */
    sp->s.time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}


#define FMU_MODEL Spring
#define MODEL_LABEL "ForeignSpring"
#include "fmi2_common.c"

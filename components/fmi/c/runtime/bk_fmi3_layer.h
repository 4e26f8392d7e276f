/*
 * The FMI 3.0 calls that map one to one onto the FMI 2.0 instance an FMI 3.0 instance wraps, for
 * both FMI 3.0 builds: the native one (bk_fmi3.c over bk_fmi2.c) and the Python one
 * (components/fmi/native/pyfmu3.c over pyfmu.c).  Written once, so that the two layers cannot
 * drift apart.  The includer defines, before including it:
 *
 *   BK3_INSTANCE_T            its instance type, with the fields inner (the FMI 2.0 instance) and early
 *   INSTANCE3()               the instance check, declaring `BK3_INSTANCE_T *w` (fmi3Error if not ours)
 *   BK3_SAY(w, st, call, msg) a message to the host's log; returns st
 *   BK3_TIME_VR(w)            the value reference of `time`
 *   BK3_CLOCK(w, t)           the FMU's clock into *t (double *); an fmi3Status
 *   BK3_PROBE(w, h)           the step to take: h, or where the first event output changes (early return)
 */
#ifndef BK_FMI3_LAYER_H
#define BK_FMI3_LAYER_H

#include <math.h>

/* scalars only, and arrays where values are asked for: 1 (said) if the call is refused */
static int bk3_arrays_wrong(BK3_INSTANCE_T *w, const char *call, const fmi3ValueReference vr[], size_t nvr,
                            const void *values, size_t nValues)
{
    char msg[256];
    if (nvr != nValues) {
        snprintf(msg, sizeof msg, "nValues = %zu for %zu value references; this FMU's variables are scalars", nValues,
                 nvr);
    } else if (nvr > 0 && (vr == NULL || values == NULL)) {
        snprintf(msg, sizeof msg, "%zu value references, but no %s array", nvr, vr == NULL ? "value reference" : "value");
    } else {
        return 0;
    }
    BK3_SAY(w, fmi3Error, call, msg);
    return 1;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    INSTANCE3()
    return (fmi3Status)fmi2SetDebugLogging(w->inner, loggingOn ? fmi2True : fmi2False, nCategories, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    INSTANCE3()
    if (fmi2SetupExperiment(w->inner, toleranceDefined ? fmi2True : fmi2False, tolerance, startTime,
                            stopTimeDefined ? fmi2True : fmi2False, stopTime) != fmi2OK) return fmi3Error;
    return (fmi3Status)fmi2EnterInitializationMode(w->inner);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { INSTANCE3() return (fmi3Status)fmi2ExitInitializationMode(w->inner); }
fmi3Status fmi3Terminate(fmi3Instance instance) { INSTANCE3() return (fmi3Status)fmi2Terminate(w->inner); }
fmi3Status fmi3Reset(fmi3Instance instance) { INSTANCE3() return (fmi3Status)fmi2Reset(w->inner); }

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues)
{
    INSTANCE3()
    size_t i, start = 0;
    if (bk3_arrays_wrong(w, "fmi3GetFloat64", vr, nvr, values, nValues)) return fmi3Error;
    for (i = 0; i < nvr; i++) { /* runs between the clock's value references, one call each */
        if (vr[i] != BK3_TIME_VR(w)) continue;
        if (i > start && fmi2GetReal(w->inner, vr + start, i - start, values + start) != fmi2OK) return fmi3Error;
        if (BK3_CLOCK(w, &values[i]) != fmi3OK) return fmi3Error;
        start = i + 1;
    }
    if (nvr > start && fmi2GetReal(w->inner, vr + start, nvr - start, values + start) != fmi2OK) return fmi3Error;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3SetFloat64", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] == BK3_TIME_VR(w))
            return BK3_SAY(w, fmi3Error, "fmi3SetFloat64", "time is the independent variable; it cannot be set");
    return (fmi3Status)fmi2SetReal(w->inner, vr, nvr, values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3GetInt32", vr, nvr, values, nValues)) return fmi3Error;
    return (fmi3Status)fmi2GetInteger(w->inner, vr, nvr, (fmi2Integer *)values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3SetInt32", vr, nvr, values, nValues)) return fmi3Error;
    return (fmi3Status)fmi2SetInteger(w->inner, vr, nvr, (const fmi2Integer *)values);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3GetBoolean", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) { /* fmi2Boolean is an int, fmi3Boolean a bool: one at a time */
        fmi2Boolean b = fmi2False;
        if (fmi2GetBoolean(w->inner, vr + i, 1, &b) != fmi2OK) return fmi3Error;
        values[i] = b != fmi2False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3SetBoolean", vr, nvr, values, nValues)) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        fmi2Boolean b = values[i] ? fmi2True : fmi2False;
        if (fmi2SetBoolean(w->inner, vr + i, 1, &b) != fmi2OK) return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3GetString", vr, nvr, values, nValues)) return fmi3Error;
    return (fmi3Status)fmi2GetString(w->inner, vr, nvr, values);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues)
{
    INSTANCE3()
    if (bk3_arrays_wrong(w, "fmi3SetString", vr, nvr, values, nValues)) return fmi3Error;
    return (fmi3Status)fmi2SetString(w->inner, vr, nvr, values);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    INSTANCE3()
    double h = communicationStepSize;
    if (w->early && h > 0.0 && isfinite(h) && isfinite(currentCommunicationPoint)) h = BK3_PROBE(w, h);
    fmi2Status s = fmi2DoStep(w->inner, currentCommunicationPoint, h,
                              noSetFMUStatePriorToCurrentPoint ? fmi2True : fmi2False);
    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
    if (earlyReturn != NULL) *earlyReturn = s == fmi2OK && h < communicationStepSize;
    if (lastSuccessfulTime != NULL)
        *lastSuccessfulTime = s == fmi2OK ? currentCommunicationPoint + h : currentCommunicationPoint;
    return (fmi3Status)s;
}

/* -- FMU state: the FMI 2.0 layer's, the same buffer ------------------------------------------ */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *s) { INSTANCE3() return (fmi3Status)fmi2GetFMUstate(w->inner, s); }
fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState s) { INSTANCE3() return (fmi3Status)fmi2SetFMUstate(w->inner, s); }
fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *s) { INSTANCE3() return (fmi3Status)fmi2FreeFMUstate(w->inner, s); }

#endif

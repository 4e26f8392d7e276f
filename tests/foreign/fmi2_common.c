/* The part of the FMI 2.0 co-simulation interface that the hand-written ForeignSpring and
 * ForeignInertia FMUs (spring_damper.c, inertia.c) share word for word: the Integer, Boolean and
 * String accessors of a model that has none, the FMU state snapshots, cancelStep and the status
 * queries.  Included at the end of each model's file, after its own definitions of
 *
 *   FMU_MODEL            the instance type (a struct with the Snapshot `s`, `s.mode`, `s.time`)
 *   MODEL_LABEL          the model's name in messages ("ForeignSpring")
 *   Snapshot, SNAPSHOT_MAGIC, ANY_MODE, fail(), wrong_mode()
 *
 * so that each FMU is still one C file for its compiler (its sources/ carry both files). */

/* The model has no Integer, Boolean or String variables: every value reference is unknown. */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2GetInteger", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2GetInteger: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2SetInteger", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2SetInteger: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2GetBoolean", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2GetBoolean: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2SetBoolean", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2SetBoolean: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2GetString", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2GetString: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)value;
    if (wrong_mode(m, "fmi2SetString", ANY_MODE)) return fmi2Error;
    if (nvr > 0) return fail(m, "fmi2SetString: unknown value reference %u", vr ? (unsigned)vr[0] : 0u);
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
/* FMU state                                                                                */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    Snapshot *copy;
    if (wrong_mode(m, "fmi2GetFMUstate", ANY_MODE)) return fmi2Error;
    if (FMUstate == NULL) return fail(m, "fmi2GetFMUstate: NULL argument");
    copy = (Snapshot *)*FMUstate;
    if (copy == NULL) {
        copy = (Snapshot *)m->allocate(1, sizeof(Snapshot));
        if (copy == NULL) return fail(m, "fmi2GetFMUstate: out of memory");
        *FMUstate = (fmi2FMUstate)copy;
    }
    *copy = m->s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    if (wrong_mode(m, "fmi2SetFMUstate", ANY_MODE)) return fmi2Error;
    if (FMUstate == NULL) return fail(m, "fmi2SetFMUstate: NULL state");
    m->s = *(const Snapshot *)FMUstate;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    if (m == NULL) return fmi2Error;
    if (FMUstate == NULL || *FMUstate == NULL) return fmi2OK;
    m->release(*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    (void)FMUstate;
    if (m == NULL) return fmi2Error;
    if (size == NULL) return fail(m, "fmi2SerializedFMUstateSize: NULL argument");
    *size = sizeof(SerialImage);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    SerialImage image;
    if (m == NULL) return fmi2Error;
    if (FMUstate == NULL || serializedState == NULL) return fail(m, "fmi2SerializeFMUstate: NULL argument");
    if (size < sizeof image)
        return fail(m, "fmi2SerializeFMUstate: buffer of %lu bytes is too small (%lu needed)",
                    (unsigned long)size, (unsigned long)sizeof image);
    memset(&image, 0, sizeof image);
    image.magic = SNAPSHOT_MAGIC;
    image.s = *(const Snapshot *)FMUstate;
    memcpy(serializedState, &image, sizeof image);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    SerialImage image;
    Snapshot *copy;
    if (m == NULL) return fmi2Error;
    if (serializedState == NULL || FMUstate == NULL) return fail(m, "fmi2DeSerializeFMUstate: NULL argument");
    if (size != sizeof image) return fail(m, "fmi2DeSerializeFMUstate: wrong size %lu", (unsigned long)size);
    memcpy(&image, serializedState, sizeof image);
    if (image.magic != SNAPSHOT_MAGIC) return fail(m, "fmi2DeSerializeFMUstate: not a " MODEL_LABEL " state");
    copy = (Snapshot *)*FMUstate;
    if (copy == NULL) {
        copy = (Snapshot *)m->allocate(1, sizeof(Snapshot));
        if (copy == NULL) return fail(m, "fmi2DeSerializeFMUstate: out of memory");
        *FMUstate = (fmi2FMUstate)copy;
    }
    *copy = image.s;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fail((FMU_MODEL *)c, "fmi2CancelStep: not supported (fmi2DoStep never returns fmi2Pending)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return fail((FMU_MODEL *)c, "fmi2GetStatus: not supported (no asynchronous steps)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    if (m == NULL) return fmi2Error;
    if (s == fmi2LastSuccessfulTime && value != NULL) {
        *value = m->s.time;
        return fmi2OK;
    }
    return fail(m, "fmi2GetRealStatus: status kind %d not supported", (int)s);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)value;
    return fail((FMU_MODEL *)c, "fmi2GetIntegerStatus: status kind %d not supported", (int)s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    FMU_MODEL *m = (FMU_MODEL *)c;
    if (m == NULL) return fmi2Error;
    if (s == fmi2Terminated && value != NULL) {
        *value = fmi2False; /* the model never asks the master to stop */
        return fmi2OK;
    }
    return fail(m, "fmi2GetBooleanStatus: status kind %d not supported", (int)s);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)value;
    return fail((FMU_MODEL *)c, "fmi2GetStringStatus: status kind %d not supported", (int)s);
}

/*
 * The FMU's binary as a host sees it: binaries/linux64/<modelIdentifier>.so.
 *
 * It has no dependency on Python, so any host can dlopen it (PythonFMU's binary
 * cannot: "undefined symbol: _Py_NoneStruct" in a C host, PythonFMU issue #202).
 * On the first fmi2Instantiate it makes sure a CPython of a supported version
 * (3.8 or newer: pyfmu_impl.so is built against the limited API of 3.8) is in the
 * process and then loads the Python-facing implementation, pyfmu_impl.so, from
 * the same folder, forwarding every FMI call to it.
 *
 *   - In a host that already has a CPython (fmpy, any Python tool) it uses that
 *     interpreter, whatever its version from 3.8 on; a process holds one.
 *   - In any other host it looks for a libpython, in this order, and takes the
 *     first that is usable:
 *       1. the one named by the user: $BACKLASH_FMU_PYTHON, then the first line of
 *          resources/python.txt that is not a comment (a libpython file, a
 *          Python executable, or an installation's prefix);
 *       2. the libpython that built the FMU (line 1 of resources/pyfmu_python.txt);
 *       3. libpython3.X.so.1.0 on the system's library path (LD_LIBRARY_PATH,
 *          ld.so.cache), newest X first;
 *       4. any libpython in the usual places (/usr/local/lib, /usr/lib, pyenv,
 *          conda, uv, and the folders beside the recorded prefix), newest first;
 *       5. libpython3.so (the stable ABI's own library) on the library path.
 *     Usable means: it loads, its Py_GetVersion says 3.8 or newer, it has the
 *     initialisation calls pyfmu_impl uses, and a standard library lies beside it
 *     (home/lib/python3.X/os.py, home being the folder above the library's, or
 *     two above for Debian's lib/<triplet>; then the recorded prefix).  A library
 *     is opened with local symbols to be checked, and made global only once
 *     chosen, so that the interpreter's own extension modules find its symbols
 *     (loading it as a plain NEEDED library would hide them).  If none is usable,
 *     fmi2Instantiate fails with every candidate tried and why each was refused.
 *
 * The implementation then starts the interpreter itself, isolated (neither PATH
 * nor PYTHONHOME nor PYTHONPATH of the host matter), with that home.
 *
 * POSIX only (dlopen, dladdr, realpath, opendir): docs/portability.md says what
 * Windows and macOS need.
 */
#define _GNU_SOURCE
#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <pwd.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "find_python.h"
#include "fmi2Functions.h"
#include "uri.h"

/* a message longer than its buffer is cut there, on purpose: paths can be long */
#pragma GCC diagnostic ignored "-Wformat-truncation"


#define FORWARDED(X)                                                                          \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetDebugLogging) X(fmi2SetupExperiment)      \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal)         \
    X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate) \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate)                  \
    X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives)  \
    X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep) X(fmi2GetStatus)           \
    X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

#define IMPL_FILE "/pyfmu_impl.so"
#define LOG_CONTEXT const fmi2CallbackFunctions *

static void say(const fmi2CallbackFunctions *cb, const char *instance, int status, const char *msg)
{
    const char *category = status == fmi2OK ? "logAll" : status == fmi2Warning ? "logStatusWarning" : "logStatusError";
    if (cb != NULL && cb->logger != NULL)
        cb->logger(cb->componentEnvironment, instance, (fmi2Status)status, category, "%s", msg);
    else
        fprintf(stderr, "[%s] %s\n", instance ? instance : "fmu", msg);
}

/* the search for a Python, loading pyfmu_impl.so and the FORWARDED calls from it */
#include "loader_common.h"

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    if (resources == NULL) {
        say(cb, name, fmi2Error, "no resource location given");
        return NULL;
    }
    const char *why = NULL;
    char *dir = uri_to_path(resources, &why);
    if (dir == NULL) {
        char msg[1024];
        snprintf(msg, sizeof msg, "fmi2Instantiate: the resource location \"%.700s\" is not a valid file URI: %s",
                 resources, why ? why : "?");
        say(cb, name, fmi2Error, msg);
        return NULL;
    }
    free(dir);
    if (load_impl(resources, cb, name, logging) != 0) return NULL;
    fmi2Component c = p_fmi2Instantiate(name, type, guid, resources, cb, visible, logging);
    if (c != NULL) live++;
    else if (live == 0) unload_impl();
    return c;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (impl == NULL || c == NULL) return;
    p_fmi2FreeInstance(c);
    if (--live <= 0) { live = 0; unload_impl(); }
}

/* Every other call goes straight through; without an instance there is no impl yet. */
#define GUARD if (impl == NULL) return fmi2Error;
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { GUARD return p_fmi2SetDebugLogging(c, on, n, cats); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { GUARD return p_fmi2SetupExperiment(c, td, tol, t0, sd, t1); }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { GUARD return p_fmi2EnterInitializationMode(c); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { GUARD return p_fmi2ExitInitializationMode(c); }
fmi2Status fmi2Terminate(fmi2Component c) { GUARD return p_fmi2Terminate(c); }
fmi2Status fmi2Reset(fmi2Component c) { GUARD return p_fmi2Reset(c); }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) { GUARD return p_fmi2GetReal(c, vr, n, v); }
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { GUARD return p_fmi2GetInteger(c, vr, n, v); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { GUARD return p_fmi2GetBoolean(c, vr, n, v); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { GUARD return p_fmi2GetString(c, vr, n, v); }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) { GUARD return p_fmi2SetReal(c, vr, n, v); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { GUARD return p_fmi2SetInteger(c, vr, n, v); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { GUARD return p_fmi2SetBoolean(c, vr, n, v); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { GUARD return p_fmi2SetString(c, vr, n, v); }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { GUARD return p_fmi2GetFMUstate(c, s); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { GUARD return p_fmi2SetFMUstate(c, s); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { GUARD return p_fmi2FreeFMUstate(c, s); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { GUARD return p_fmi2SerializedFMUstateSize(c, s, n); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { GUARD return p_fmi2SerializeFMUstate(c, s, b, n); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { GUARD return p_fmi2DeSerializeFMUstate(c, b, n, s); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { GUARD return p_fmi2GetDirectionalDerivative(c, u, nu, z, nz, dv, dz); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { GUARD return p_fmi2SetRealInputDerivatives(c, vr, n, o, v); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { GUARD return p_fmi2GetRealOutputDerivatives(c, vr, n, o, v); }
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean nsp) { GUARD return p_fmi2DoStep(c, t, h, nsp); }
fmi2Status fmi2CancelStep(fmi2Component c) { GUARD return p_fmi2CancelStep(c); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { GUARD return p_fmi2GetStatus(c, s, v); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { GUARD return p_fmi2GetRealStatus(c, s, v); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { GUARD return p_fmi2GetIntegerStatus(c, s, v); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { GUARD return p_fmi2GetBooleanStatus(c, s, v); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { GUARD return p_fmi2GetStringStatus(c, s, v); }

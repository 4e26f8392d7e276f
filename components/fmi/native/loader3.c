/*
 * The FMI 3.0 FMU's binary as a host sees it: binaries/x86_64-linux/<modelIdentifier>.so.
 *
 * loader.c's FMI 3.0 twin, and the same code (loader_common.h): no dependency on Python; on the
 * first fmi3InstantiateCoSimulation it makes sure a CPython 3.8 or newer is in the process (the
 * host's, or one found as loader.c's header says) and loads pyfmu3_impl.so from its own folder,
 * forwarding every fmi3 call to it.  pyfmu3_impl.so is the Python FMU's FMI 2.0 implementation
 * (pyfmu.c, its fmi2 functions hidden) inside an FMI 3.0 layer (pyfmu3.c).  This binary exports
 * the 75 fmi3 functions and nothing else.
 *
 * FMI 3.0's resourcePath is a path, not a URI: the search for a Python reads the resources through
 * the URI of that path (uri.h path_to_uri).  Model exchange and scheduled execution are refused
 * here, without loading anything.
 */
#define _GNU_SOURCE
#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "find_python.h"
#define BK3_CALLS_ONLY
#include "bk_fmi3_common.h" /* fmi3Functions.h and the lists of the fmi3 calls */
#include "uri.h"

/* a message longer than its buffer is cut there, on purpose: paths can be long */
#pragma GCC diagnostic ignored "-Wformat-truncation"

#define FORWARDED(X) X(fmi3InstantiateCoSimulation) X(fmi3FreeInstance) BK3_IMPLEMENTED(X) BK3_UNSUPPORTED(X)
#define IMPL_FILE "/pyfmu3_impl.so"

typedef struct { fmi3InstanceEnvironment env; fmi3LogMessageCallback log; } Log3;
#define LOG_CONTEXT const Log3 *

static void say(const Log3 *to, const char *instance, int status, const char *msg)
{
    const char *category = status == fmi3OK ? "logAll" : status == fmi3Warning ? "logStatusWarning" : "logStatusError";
    char text[9000];
    snprintf(text, sizeof text, "'%s': fmi3InstantiateCoSimulation: %s", instance ? instance : "fmu", msg);
    if (to != NULL && to->log != NULL)
        to->log(to->env, (fmi3Status)status, category, text);
    else
        fprintf(stderr, "%s\n", text);
}

/* the search for a Python, loading pyfmu3_impl.so and the FORWARDED calls from it */
#include "loader_common.h"

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    Log3 to = {instanceEnvironment, logMessage};
    if (resourcePath == NULL) {
        say(&to, instanceName, LOG_ERROR, "no resource path given (this FMU runs the Python in its resources)");
        return NULL;
    }
    char *uri = path_to_uri(resourcePath);
    if (uri == NULL) {
        say(&to, instanceName, LOG_ERROR, "out of memory");
        return NULL;
    }
    const char *why = NULL;
    char *dir = uri_to_path(uri, &why); /* what the search and the implementation will read */
    if (dir == NULL) {
        char msg[1024];
        snprintf(msg, sizeof msg, "the resource path \"%.700s\" cannot be used: %s", resourcePath, why ? why : "?");
        say(&to, instanceName, LOG_ERROR, msg);
        free(uri);
        return NULL;
    }
    free(dir);
    int failed = load_impl(uri, &to, instanceName, loggingOn);
    free(uri);
    if (failed) return NULL;
    fmi3Instance c = p_fmi3InstantiateCoSimulation(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                                   eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
                                                   nRequiredIntermediateVariables, instanceEnvironment, logMessage,
                                                   intermediateUpdate);
    if (c != NULL) live++;
    else if (live == 0) unload_impl();
    return c;
}

static fmi3Instance co_simulation_only(fmi3String instanceName, fmi3InstanceEnvironment env,
                                       fmi3LogMessageCallback logMessage, const char *call)
{
    if (logMessage != NULL) {
        char text[512];
        snprintf(text, sizeof text, "'%.200s': %s: this FMU supports co-simulation only",
                 instanceName ? instanceName : "fmu", call);
        logMessage(env, fmi3Error, "logStatusError", text);
    }
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    return co_simulation_only(instanceName, instanceEnvironment, logMessage, "fmi3InstantiateModelExchange");
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    return co_simulation_only(instanceName, instanceEnvironment, logMessage, "fmi3InstantiateScheduledExecution");
}

void fmi3FreeInstance(fmi3Instance c)
{
    if (impl == NULL || c == NULL) return;
    p_fmi3FreeInstance(c);
    if (--live <= 0) { live = 0; unload_impl(); }
}

/* Every other call goes straight through (the refused ones too: the implementation says which
 * function, through the instance's log); without an instance there is no implementation yet. */
#define FORWARD(name, params, args) fmi3Status name params { if (impl == NULL) return fmi3Error; return p_##name args; }
BK3_IMPLEMENTED(FORWARD)
BK3_UNSUPPORTED(FORWARD)

/*
 * What the FMU's two loaders share (loader.c, the FMI 2.0 binary; loader3.c, the FMI 3.0 one):
 * making sure a CPython is in the process (find_python.c's search when the host has none),
 * loading the implementation from the binary's own folder, resolving the calls forwarded to it,
 * starting the interpreter, and unloading the implementation with the last instance.  The steps
 * and why are in loader.c's header comment.
 *
 * Included once by each loader, after it has defined
 *   FORWARDED(X)   the calls taken from the implementation: X(name) or X(name, ...) for each (the rest
 *                  ignored here), name##TYPE its type;
 *   IMPL_FILE      the implementation's file name in the binary's folder ("/pyfmu_impl.so");
 *   LOG_CONTEXT    the type of what its say() logs through;
 *   say(LOG_CONTEXT log, const char *instance, int status, const char *msg), its log.
 * Statuses are LOG_OK, LOG_WARNING, LOG_ERROR: the numbers fmi2Status and fmi3Status share.
 */
#ifndef PYFMU_LOADER_COMMON_H
#define PYFMU_LOADER_COMMON_H

enum { LOG_OK = 0, LOG_WARNING = 1, LOG_ERROR = 3 };

static void say(LOG_CONTEXT log, const char *instance, int status, const char *msg);

#define DECLARE(name, ...) static name##TYPE *p_##name = NULL;
FORWARDED(DECLARE)

static void *impl = NULL;
static long live = 0; /* instances made through this copy of the binary and not yet freed */

/* Once the last instance is freed, pyfmu_impl.so goes too: a host that unpacks each instance into
 * a folder of its own loads a new copy of this binary and of pyfmu_impl.so for each, and keeping
 * them would add their memory maps every time (a sweep ran out at 65 530 maps). */
static void unload_impl(void)
{
    if (impl == NULL) return;
    void (*release)(void) = (void (*)(void))dlsym(impl, "pyfmu_release");
    if (release != NULL) release();
    dlclose(impl);
    impl = NULL;
}

__attribute__((destructor)) static void unload_at_close(void) { if (live == 0) unload_impl(); }

/* Load a Python (if the host has none) and the implementation; 0 on success. */
static int load_impl(const char *resources_uri, LOG_CONTEXT cb, const char *instance, int logging)
{
    char msg[8192];
    if (impl != NULL) return 0;
    Python py;
    memset(&py, 0, sizeof py);
    int started = 0;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL) {
        if (host_python(&py, msg, sizeof msg) != 0) { say(cb, instance, LOG_ERROR, msg); return -1; }
        int (*running)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        started = running();
        if (!started) { /* linked in but not started: its home from where the library lies */
            char why[3 * PATH_MAX];
            if (find_home(py.lib, py.minor, NULL, py.home, sizeof py.home, why, sizeof why) != 0) {
                snprintf(msg, sizeof msg, "the Python %s in this process (%s) has %s", py.version, py.lib, why);
                say(cb, instance, LOG_ERROR, msg);
                return -1;
            }
        }
    } else {
        Search *sp = (Search *)calloc(1, sizeof(Search)); /* 256 kB: not on a host thread's stack */
        if (sp == NULL) { say(cb, instance, LOG_ERROR, "out of memory"); return -1; }
        int rc = discover(resources_uri, &py, sp);
        if (rc != 0) {
            Text t = {0};
            add(&t, "no usable Python for this FMU: it needs the shared library of a CPython 3.%d or newer "
                "(libpython3.X.so.1.0 with its standard library); name one in $" USER_VARIABLE " or in "
                "resources/python.txt (a libpython file, a python executable or a prefix). Tried, in order:%s",
                MIN_MINOR, sp->tried.s ? sp->tried.s : "");
            say(cb, instance, LOG_ERROR, t.s ? t.s : "no usable Python for this FMU");
            free(t.s);
        } else if (sp->warnings.len) {
            snprintf(msg, sizeof msg, "%s; running on Python %s, %s", sp->warnings.s, py.version, py.lib);
            say(cb, instance, LOG_WARNING, msg);
        }
        free(sp->tried.s);
        free(sp->warnings.s);
        free(sp);
        if (rc != 0) return -1;
    }
    Dl_info self;
    if (!dladdr((void *)&load_impl, &self) || self.dli_fname == NULL) {
        say(cb, instance, LOG_ERROR, "cannot find the folder of the FMU binary");
        return -1;
    }
    char path[PATH_MAX];
    dirname_of(self.dli_fname, path, sizeof path - 16);
    strncat(path, IMPL_FILE, sizeof path - strlen(path) - 1);
    impl = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (impl == NULL) {
        snprintf(msg, sizeof msg, "cannot load %s: %s", path, dlerror());
        say(cb, instance, LOG_ERROR, msg);
        return -1;
    }
#define RESOLVE(name, ...)                                                 \
    p_##name = (name##TYPE *)dlsym(impl, #name);                           \
    if (p_##name == NULL) {                                                \
        snprintf(msg, sizeof msg, "%s lacks %s", path, #name);             \
        say(cb, instance, LOG_ERROR, msg);                                 \
        dlclose(impl);                                                     \
        impl = NULL;                                                       \
        return -1;                                                         \
    }
    FORWARDED(RESOLVE)
    if (!started) {
        int (*start)(const char *, char *, size_t) = (int (*)(const char *, char *, size_t))dlsym(impl, "pyfmu_start_python");
        char err[2 * PATH_MAX] = "pyfmu_impl.so lacks pyfmu_start_python";
        if (start == NULL || start(py.home, err, sizeof err) != 0) {
            snprintf(msg, sizeof msg, "cannot start Python %s (%s, home %s): %s", py.version, py.lib, py.home, err);
            say(cb, instance, LOG_ERROR, msg);
            dlclose(impl);
            impl = NULL;
            return -1;
        }
        if (logging) {
            snprintf(msg, sizeof msg, "started Python %s from %s, home %s", py.version, py.lib, py.home);
            say(cb, instance, LOG_OK, msg);
        }
    }
    return 0;
}

#endif

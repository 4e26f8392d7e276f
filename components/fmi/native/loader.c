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

#include "fmi2Functions.h"
#include "uri.h"

/* a message longer than its buffer is cut there, on purpose: paths can be long */
#pragma GCC diagnostic ignored "-Wformat-truncation"

#define MIN_MINOR 8          /* the limited API pyfmu_impl.so is built for: 3.8 */
#define NEWEST_MINOR 30      /* the newest 3.X whose soname is tried on the library path */
#define USER_VARIABLE "BACKLASH_FMU_PYTHON"

#if defined(__x86_64__)
#define TRIPLET "x86_64-linux-gnu"
#elif defined(__aarch64__)
#define TRIPLET "aarch64-linux-gnu"
#else
#define TRIPLET "unknown-linux-gnu"
#endif

#define FORWARDED(X)                                                                          \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetDebugLogging) X(fmi2SetupExperiment)      \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal)         \
    X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate) \
    X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate)                  \
    X(fmi2DeSerializeFMUstate) X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives)  \
    X(fmi2GetRealOutputDerivatives) X(fmi2DoStep) X(fmi2CancelStep) X(fmi2GetStatus)           \
    X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)

#define DECLARE(name) static name##TYPE *p_##name = NULL;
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

static void say(const fmi2CallbackFunctions *cb, fmi2String instance, fmi2Status status, const char *msg)
{
    const char *category = status == fmi2OK ? "logAll" : status == fmi2Warning ? "logStatusWarning" : "logStatusError";
    if (cb != NULL && cb->logger != NULL)
        cb->logger(cb->componentEnvironment, instance, status, category, "%s", msg);
    else
        fprintf(stderr, "[%s] %s\n", instance ? instance : "fmu", msg);
}

/* -- a growing text: the list of candidates tried ---------------------------------------------- */
typedef struct { char *s; size_t len, cap; } Text;

static void add(Text *t, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        size_t room = t->cap - t->len;
        va_start(ap, fmt);
        int n = t->s ? vsnprintf(t->s + t->len, room, fmt, ap) : -1;
        va_end(ap);
        if (n >= 0 && (size_t)n < room) { t->len += (size_t)n; return; }
        size_t cap = t->cap * 2 + (n > 0 ? (size_t)n : 0) + 256;
        char *s = (char *)realloc(t->s, cap);
        if (s == NULL) return;
        t->s = s;
        t->cap = cap;
    }
}

/* -- one Python -------------------------------------------------------------------------------- */
typedef struct {
    char lib[PATH_MAX];   /* the library file, resolved */
    char home[PATH_MAX];  /* the prefix of its standard library */
    char version[64];
    int minor;
} Python;

static int is_file(const char *p) { struct stat st; return stat(p, &st) == 0 && S_ISREG(st.st_mode); }
static int is_dir(const char *p) { struct stat st; return stat(p, &st) == 0 && S_ISDIR(st.st_mode); }

static void dirname_of(const char *path, char *out, size_t n)
{
    snprintf(out, n, "%s", path);
    char *slash = strrchr(out, '/');
    if (slash == NULL) snprintf(out, n, ".");
    else if (slash == out) out[1] = 0;
    else *slash = 0;
}

/* Is there a standard library of 3.minor under home (as Python itself looks for it)? */
static int has_stdlib(const char *home, int minor)
{
    static const char *const libdirs[] = {"lib", "lib64"};
    char p[PATH_MAX + 64];
    for (int i = 0; i < 2; i++) {
        snprintf(p, sizeof p, "%s/%s/python3.%d/os.py", home, libdirs[i], minor);
        if (!is_file(p)) continue;
        snprintf(p, sizeof p, "%s/%s/python3.%d/encodings/__init__.py", home, libdirs[i], minor);
        if (is_file(p)) return 1;
    }
    snprintf(p, sizeof p, "%s/lib/python3%d.zip", home, minor); /* an embedded, zipped standard library */
    return is_file(p);
}

/* The home of the library at lib: the folder above its own, two above (Debian's lib/<triplet>),
 * or the prefix recorded at build time.  0 if found, else -1 with the places looked at in why. */
static int find_home(const char *lib, int minor, const char *recorded_home, char *home, size_t n, char *why, size_t nw)
{
    char dir[PATH_MAX], up[PATH_MAX], up2[PATH_MAX];
    dirname_of(lib, dir, sizeof dir);
    dirname_of(dir, up, sizeof up);
    dirname_of(up, up2, sizeof up2);
    const char *tries[3] = {up, up2, recorded_home};
    for (int i = 0; i < 3; i++) {
        if (tries[i] == NULL || !tries[i][0]) continue;
        if (has_stdlib(tries[i], minor)) { snprintf(home, n, "%s", tries[i]); return 0; }
    }
    snprintf(why, nw, "no standard library beside it (no lib/python3.%d/os.py and encodings/ under %s, %s%s%s)",
             minor, up, up2, recorded_home && recorded_home[0] ? " or " : "", recorded_home ? recorded_home : "");
    return -1;
}

static int parse_version(const char *v, int *major, int *minor)
{
    return sscanf(v, "%d.%d", major, minor) == 2 ? 0 : -1;
}

/* The symbols pyfmu_impl.so calls before the interpreter runs, looked up there at run time. */
static const char *const PREINIT[] = {"Py_SetPythonHome", "Py_IsolatedFlag", "Py_IgnoreEnvironmentFlag",
                                      "Py_NoUserSiteDirectory", "Py_InitializeEx", NULL};

/* Check one library (a path, or a bare name for the library path) and, if it is usable, make its
 * symbols global and fill py.  0 if chosen; -1 with why (not found: 1 in *absent). */
static int probe(const char *what, const char *recorded_home, Python *py, char *why, size_t nw, int *absent)
{
    if (absent) *absent = 0;
    void *h = dlopen(what, RTLD_NOW | RTLD_LOCAL);
    if (h == NULL) {
        const char *e = dlerror();
        if (absent && e && strstr(e, "No such file")) *absent = 1;
        snprintf(why, nw, "cannot load it: %s", e ? e : "?");
        return -1;
    }
    const char *(*getver)(void) = (const char *(*)(void))dlsym(h, "Py_GetVersion");
    if (getver == NULL) {
        snprintf(why, nw, "not a Python library (no Py_GetVersion)");
        dlclose(h);
        return -1;
    }
    Dl_info info;
    char real[PATH_MAX];
    if (!dladdr((void *)getver, &info) || info.dli_fname == NULL || realpath(info.dli_fname, real) == NULL)
        snprintf(real, sizeof real, "%s", what);
    snprintf(py->lib, sizeof py->lib, "%s", real); /* also when refused: the search skips it later */
    int major = 0, minor = 0;
    snprintf(py->version, sizeof py->version, "%.40s", getver());
    py->version[strcspn(py->version, " [")] = 0;
    if (parse_version(py->version, &major, &minor) != 0 || major != 3 || minor < MIN_MINOR) {
        snprintf(why, nw, "%s is Python %s, older than 3.%d, the oldest this FMU runs on", real, py->version, MIN_MINOR);
        dlclose(h);
        return -1;
    }
    for (int i = 0; PREINIT[i]; i++) {
        if (dlsym(h, PREINIT[i]) == NULL) {
            snprintf(why, nw, "%s is Python %s, which lacks %s (this FMU starts its interpreter with the "
                     "initialisation calls of 3.8-3.13)", real, py->version, PREINIT[i]);
            dlclose(h);
            return -1;
        }
    }
    char whyhome[3 * PATH_MAX];
    if (find_home(real, minor, recorded_home, py->home, sizeof py->home, whyhome, sizeof whyhome) != 0) {
        snprintf(why, nw, "%s is Python %s with %s", real, py->version, whyhome);
        dlclose(h);
        return -1;
    }
    /* chosen: its symbols (and its dependencies', for libpython3.so) become global */
    if (dlopen(real, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD) == NULL && dlopen(what, RTLD_NOW | RTLD_GLOBAL) == NULL) {
        snprintf(why, nw, "%s: cannot make its symbols global: %s", real, dlerror());
        dlclose(h);
        return -1;
    }
    py->minor = minor;
    return 0; /* h stays open: the interpreter lives as long as the process */
}

/* -- candidates -------------------------------------------------------------------------------- */
typedef struct { char path[PATH_MAX]; int major, minor; } Found;

/* libpythonM.N[m].so.1.0 (or .so) -> M, N; 0 if the name is one */
static int lib_name(const char *name, int *major, int *minor)
{
    int used = 0;
    if (sscanf(name, "libpython%d.%d%n", major, minor, &used) != 2) return 0;
    const char *rest = name + used;
    if (*rest == 'm') rest++;
    return strcmp(rest, ".so.1.0") == 0 || strcmp(rest, ".so") == 0;
}

/* Every libpython in dir (resolved, no duplicates), appended to found. */
static void scan_dir(const char *dir, Found **found, size_t *n, size_t *cap, int only_minor)
{
    DIR *d = opendir(dir);
    if (d == NULL) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        int major, minor;
        if (!lib_name(e->d_name, &major, &minor)) continue;
        if (only_minor >= 0 && (major != 3 || minor != only_minor)) continue;
        char p[PATH_MAX + 256], real[PATH_MAX];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (realpath(p, real) == NULL || !is_file(real)) continue;
        int dup = 0;
        for (size_t i = 0; i < *n; i++) dup |= strcmp((*found)[i].path, real) == 0;
        if (dup) continue;
        if (*n == *cap) {
            *cap = *cap * 2 + 8;
            Found *f = (Found *)realloc(*found, *cap * sizeof(Found));
            if (f == NULL) break;
            *found = f;
        }
        Found *f = &(*found)[(*n)++];
        snprintf(f->path, sizeof f->path, "%s", real);
        f->major = major;
        f->minor = minor;
    }
    closedir(d);
}

static int newest_first(const void *a, const void *b)
{
    const Found *x = (const Found *)a, *y = (const Found *)b;
    if (x->major != y->major) return y->major - x->major;
    if (x->minor != y->minor) return y->minor - x->minor;
    return strcmp(x->path, y->path);
}

/* Every <base>/<each>/lib, for the folders of installations (pyenv's versions/, ...). */
static void scan_installations(const char *base, Found **found, size_t *n, size_t *cap, Text *looked)
{
    add(looked, "%s%s/*/lib", looked->len ? ", " : "", base);
    DIR *d = opendir(base);
    if (d == NULL) return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char lib[PATH_MAX + 256];
        snprintf(lib, sizeof lib, "%s/%s/lib", base, e->d_name);
        if (!is_dir(lib)) continue;
        scan_dir(lib, found, n, cap, -1);
    }
    closedir(d);
}

static const char *home_dir(void)
{
    const char *h = getenv("HOME");
    if (h && h[0]) return h;
    struct passwd *pw = getpwuid(getuid());
    return pw ? pw->pw_dir : NULL;
}

/* The libraries a user-given name stands for: a libpython file itself, the library of a Python
 * executable (in <prefix>/lib beside its bin/), or the libraries of an installation's prefix. */
static void resolve_user(const char *given, Found **found, size_t *n, size_t *cap)
{
    char real[PATH_MAX];
    if (realpath(given, real) == NULL) snprintf(real, sizeof real, "%s", given);
    const char *base = strrchr(real, '/');
    base = base ? base + 1 : real;
    int major, minor;
    char prefix[PATH_MAX];
    int only = -1;
    if (is_file(real) && strncmp(base, "libpython", 9) == 0) {
        Found f;
        snprintf(f.path, sizeof f.path, "%s", real);
        f.major = f.minor = 0;
        *found = (Found *)realloc(*found, (*n + 1) * sizeof(Found));
        (*found)[(*n)++] = f;
        return;
    }
    if (is_file(real)) { /* an executable: bin/python3.X -> its prefix */
        char bin[PATH_MAX];
        dirname_of(real, bin, sizeof bin);
        dirname_of(bin, prefix, sizeof prefix);
        if (sscanf(base, "python%d.%d", &major, &minor) == 2 && major == 3) only = minor;
    } else {
        snprintf(prefix, sizeof prefix, "%s", real);
    }
    static const char *const subdirs[] = {"lib", "lib64", "lib/" TRIPLET, "", NULL};
    for (int i = 0; subdirs[i]; i++) {
        char d[PATH_MAX + 64];
        snprintf(d, sizeof d, "%s/%s", prefix, subdirs[i]);
        scan_dir(d, found, n, cap, only);
    }
}

/* The first non-comment line of a file, or "" */
static void first_line(const char *path, char *out, size_t n)
{
    out[0] = 0;
    FILE *f = fopen(path, "r");
    if (f == NULL) return;
    char line[PATH_MAX + 64];
    while (fgets(line, sizeof line, f)) {
        char *s = line;
        while (*s == ' ' || *s == '\t') s++;
        s[strcspn(s, "\r\n")] = 0;
        size_t len = strlen(s);
        while (len && (s[len - 1] == ' ' || s[len - 1] == '\t')) s[--len] = 0;
        if (*s && *s != '#') { snprintf(out, n, "%s", s); break; }
    }
    fclose(f);
}

typedef struct {
    Text tried;            /* every candidate and why it was refused */
    Text warnings;         /* refused candidates the user named */
    char seen[64][PATH_MAX];
    int nseen;
} Search;

static int seen(Search *s, const char *path)
{
    char real[PATH_MAX];
    if (realpath(path, real) == NULL) return 0;
    for (int i = 0; i < s->nseen; i++)
        if (strcmp(s->seen[i], real) == 0) return 1;
    if (s->nseen < 64) snprintf(s->seen[s->nseen++], PATH_MAX, "%s", real);
    return 0;
}

/* Try one candidate; 0 if chosen.  label says where it came from. */
static int try_one(Search *s, const char *label, const char *what, const char *recorded_home, Python *py, int user)
{
    if (what[0] == '/' && seen(s, what)) return -1;
    char why[4 * PATH_MAX];
    if (probe(what, recorded_home, py, why, sizeof why, NULL) == 0) return 0;
    add(&s->tried, "\n  %s %s: %s", label, what, why);
    if (user) add(&s->warnings, "%s%s %s not used: %s", s->warnings.len ? "; " : "", label, what, why);
    return -1;
}

static int try_user(Search *s, const char *label, const char *given, const char *recorded_home, Python *py)
{
    Found *found = NULL;
    size_t n = 0, cap = 0;
    resolve_user(given, &found, &n, &cap);
    if (n == 0) {
        add(&s->tried, "\n  %s %s: no libpython there (a libpython3.X.so file, a Python executable or an "
            "installation's prefix is expected)", label, given);
        add(&s->warnings, "%s%s %s not used: no libpython there", s->warnings.len ? "; " : "", label, given);
        return -1;
    }
    qsort(found, n, sizeof(Found), newest_first);
    int rc = -1;
    for (size_t i = 0; i < n && rc != 0; i++) rc = try_one(s, label, found[i].path, recorded_home, py, 1);
    free(found);
    return rc;
}

static char *resource_path(const char *uri, const char *file)
{
    char *dir = uri_to_path(uri, NULL); /* checked in fmi2Instantiate before any search */
    if (dir == NULL) dir = strdup(".");
    char *out = (char *)malloc(strlen(dir) + strlen(file) + 2);
    sprintf(out, "%s/%s", dir, file);
    free(dir);
    return out;
}

/* Find a Python for a host that has none.  0 with py filled, or -1 with the whole story in s. */
static int discover(const char *resources_uri, Python *py, Search *s)
{
    char given[PATH_MAX + 64], recorded[PATH_MAX] = {0}, recorded_home[PATH_MAX] = {0};
    char *info = resource_path(resources_uri, "pyfmu_python.txt");
    FILE *f = fopen(info, "r");
    if (f != NULL) {
        if (fgets(recorded, sizeof recorded, f)) recorded[strcspn(recorded, "\r\n")] = 0;
        if (fgets(recorded_home, sizeof recorded_home, f)) recorded_home[strcspn(recorded_home, "\r\n")] = 0;
        fclose(f);
    }
    free(info);

    /* 1. named by the user */
    const char *env = getenv(USER_VARIABLE);
    if (env && env[0]) {
        if (try_user(s, "$" USER_VARIABLE " =", env, recorded_home, py) == 0) return 0;
    } else {
        add(&s->tried, "\n  $" USER_VARIABLE ": not set");
    }
    char *user_file = resource_path(resources_uri, "python.txt");
    first_line(user_file, given, sizeof given);
    if (given[0]) {
        int rc = try_user(s, "resources/python.txt names", given, recorded_home, py);
        free(user_file);
        if (rc == 0) return 0;
    } else {
        add(&s->tried, "\n  resources/python.txt: names no Python");
        free(user_file);
    }
    /* 2. the library that built the FMU */
    if (recorded[0]) {
        if (try_one(s, "the build's", recorded, recorded_home, py, 0) == 0) return 0;
    } else {
        add(&s->tried, "\n  the build's libpython: resources/pyfmu_python.txt is missing");
    }
    /* 3. by soname on the library path */
    char name[64], why[4 * PATH_MAX];
    int absent_all = 1;
    for (int minor = NEWEST_MINOR; minor >= MIN_MINOR; minor--) {
        snprintf(name, sizeof name, "libpython3.%d.so.1.0", minor);
        int absent;
        py->lib[0] = 0;
        if (probe(name, recorded_home, py, why, sizeof why, &absent) == 0) return 0;
        if (absent) continue;
        absent_all = 0;
        if (py->lib[0]) seen(s, py->lib);
        add(&s->tried, "\n  %s on the library path: %s", name, why);
    }
    if (absent_all)
        add(&s->tried, "\n  libpython3.%d.so.1.0 ... libpython3.%d.so.1.0 on the library path: none there",
            NEWEST_MINOR, MIN_MINOR);
    /* 4. the usual places */
    Found *found = NULL;
    size_t n = 0, cap = 0;
    Text looked = {0};
    static const char *const dirs[] = {"/usr/local/lib", "/usr/local/lib64", "/usr/lib/" TRIPLET, "/lib/" TRIPLET,
                                       "/usr/lib64", "/usr/lib", "/opt/conda/lib", NULL};
    for (int i = 0; dirs[i]; i++) {
        scan_dir(dirs[i], &found, &n, &cap, -1);
        add(&looked, "%s%s", looked.len ? ", " : "", dirs[i]);
    }
    const char *home = home_dir(), *pyenv = getenv("PYENV_ROOT");
    char d[PATH_MAX + 64];
    if (pyenv && pyenv[0]) {
        snprintf(d, sizeof d, "%s/versions", pyenv);
        scan_installations(d, &found, &n, &cap, &looked);
    }
    if (home) {
        static const char *const installs[] = {".pyenv/versions", ".local/share/uv/python", NULL};
        for (int i = 0; installs[i]; i++) {
            snprintf(d, sizeof d, "%s/%s", home, installs[i]);
            scan_installations(d, &found, &n, &cap, &looked);
        }
        static const char *const conda[] = {"miniconda3/lib", "miniforge3/lib", "anaconda3/lib", NULL};
        for (int i = 0; conda[i]; i++) {
            snprintf(d, sizeof d, "%s/%s", home, conda[i]);
            scan_dir(d, &found, &n, &cap, -1);
            add(&looked, ", %s", d);
        }
    }
    if (recorded_home[0]) { /* other versions installed beside the one that built the FMU */
        char parent[PATH_MAX];
        dirname_of(recorded_home, parent, sizeof parent);
        scan_installations(parent, &found, &n, &cap, &looked);
    }
    qsort(found, n, sizeof(Found), newest_first);
    int tried_any = 0;
    for (size_t i = 0; i < n; i++) {
        if (seen(s, found[i].path)) continue;
        tried_any = 1;
        if (try_one(s, "found", found[i].path, recorded_home, py, 0) == 0) { free(found); free(looked.s); return 0; }
    }
    add(&s->tried, "\n  the usual places%s: %s", tried_any ? " (the rest had no libpython)" : ", none has a libpython",
        looked.s ? looked.s : "");
    free(found);
    free(looked.s);
    /* 5. the stable ABI's library */
    int absent;
    if (probe("libpython3.so", recorded_home, py, why, sizeof why, &absent) == 0) return 0;
    add(&s->tried, "\n  libpython3.so on the library path: %s", absent ? "not there" : why);
    return -1;
}

/* The host's own interpreter (a Python host, or a library linked in): usable if 3.8 or newer. */
static int host_python(Python *py, char *why, size_t nw)
{
    const char *(*getver)(void) = (const char *(*)(void))dlsym(RTLD_DEFAULT, "Py_GetVersion");
    int major = 0, minor = 0;
    snprintf(py->version, sizeof py->version, "%.40s", getver ? getver() : "?");
    py->version[strcspn(py->version, " [")] = 0;
    if (parse_version(py->version, &major, &minor) != 0 || major != 3 || minor < MIN_MINOR) {
        snprintf(why, nw, "this process already runs Python %s, older than 3.%d, the oldest this FMU runs on "
                 "(a process holds one Python: run the FMU in a host with a newer one)", py->version, MIN_MINOR);
        return -1;
    }
    py->minor = minor;
    Dl_info info;
    py->lib[0] = py->home[0] = 0;
    if (getver && dladdr((void *)getver, &info) && info.dli_fname && realpath(info.dli_fname, py->lib) == NULL)
        py->lib[0] = 0;
    return 0;
}

/* Load a Python (if the host has none) and the implementation; 0 on success. */
static int load_impl(const char *resources_uri, const fmi2CallbackFunctions *cb, fmi2String instance,
                     fmi2Boolean logging)
{
    char msg[8192];
    if (impl != NULL) return 0;
    Python py;
    memset(&py, 0, sizeof py);
    int started = 0;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL) {
        if (host_python(&py, msg, sizeof msg) != 0) { say(cb, instance, fmi2Error, msg); return -1; }
        int (*running)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        started = running();
        if (!started) { /* linked in but not started: its home from where the library lies */
            char why[3 * PATH_MAX];
            if (find_home(py.lib, py.minor, NULL, py.home, sizeof py.home, why, sizeof why) != 0) {
                snprintf(msg, sizeof msg, "the Python %s in this process (%s) has %s", py.version, py.lib, why);
                say(cb, instance, fmi2Error, msg);
                return -1;
            }
        }
    } else {
        Search *sp = (Search *)calloc(1, sizeof(Search)); /* 256 kB: not on a host thread's stack */
        if (sp == NULL) { say(cb, instance, fmi2Error, "out of memory"); return -1; }
        int rc = discover(resources_uri, &py, sp);
        if (rc != 0) {
            Text t = {0};
            add(&t, "no usable Python for this FMU: it needs the shared library of a CPython 3.%d or newer "
                "(libpython3.X.so.1.0 with its standard library); name one in $" USER_VARIABLE " or in "
                "resources/python.txt (a libpython file, a python executable or a prefix). Tried, in order:%s",
                MIN_MINOR, sp->tried.s ? sp->tried.s : "");
            say(cb, instance, fmi2Error, t.s ? t.s : "no usable Python for this FMU");
            free(t.s);
        } else if (sp->warnings.len) {
            snprintf(msg, sizeof msg, "%s; running on Python %s, %s", sp->warnings.s, py.version, py.lib);
            say(cb, instance, fmi2Warning, msg);
        }
        free(sp->tried.s);
        free(sp->warnings.s);
        free(sp);
        if (rc != 0) return -1;
    }
    Dl_info self;
    if (!dladdr((void *)&load_impl, &self) || self.dli_fname == NULL) {
        say(cb, instance, fmi2Error, "cannot find the folder of the FMU binary");
        return -1;
    }
    char path[PATH_MAX];
    dirname_of(self.dli_fname, path, sizeof path - 16);
    strncat(path, "/pyfmu_impl.so", sizeof path - strlen(path) - 1);
    impl = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (impl == NULL) {
        snprintf(msg, sizeof msg, "cannot load %s: %s", path, dlerror());
        say(cb, instance, fmi2Error, msg);
        return -1;
    }
#define RESOLVE(name)                                                      \
    p_##name = (name##TYPE *)dlsym(impl, #name);                           \
    if (p_##name == NULL) {                                                \
        snprintf(msg, sizeof msg, "%s lacks %s", path, #name);             \
        say(cb, instance, fmi2Error, msg);                                 \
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
            say(cb, instance, fmi2Error, msg);
            dlclose(impl);
            impl = NULL;
            return -1;
        }
        if (logging) {
            snprintf(msg, sizeof msg, "started Python %s from %s, home %s", py.version, py.lib, py.home);
            say(cb, instance, fmi2OK, msg);
        }
    }
    return 0;
}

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

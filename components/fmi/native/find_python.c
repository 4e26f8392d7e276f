/*
 * Finding a CPython for a host that has none: find_python.h says what, loader.c's header comment
 * in which order.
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
#include "uri.h"

/* a message longer than its buffer is cut there, on purpose: paths can be long */
#pragma GCC diagnostic ignored "-Wformat-truncation"

#if defined(__x86_64__)
#define TRIPLET "x86_64-linux-gnu"
#elif defined(__aarch64__)
#define TRIPLET "aarch64-linux-gnu"
#else
#define TRIPLET "unknown-linux-gnu"
#endif

/* -- a growing text: the list of candidates tried ---------------------------------------------- */

HIDDEN void add(Text *t, const char *fmt, ...)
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

static int is_file(const char *p) { struct stat st; return stat(p, &st) == 0 && S_ISREG(st.st_mode); }
static int is_dir(const char *p) { struct stat st; return stat(p, &st) == 0 && S_ISDIR(st.st_mode); }

HIDDEN void dirname_of(const char *path, char *out, size_t n)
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
HIDDEN int find_home(const char *lib, int minor, const char *recorded_home, char *home, size_t n, char *why, size_t nw)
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
HIDDEN int discover(const char *resources_uri, Python *py, Search *s)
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
HIDDEN int host_python(Python *py, char *why, size_t nw)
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


/*
 * Finding a CPython for a host that has none (loader.c's search, its steps in loader.c's header
 * comment): the candidates the user names, the one that built the FMU, the library path and
 * the usual installations, each probed for a version, its initialisation calls and a standard
 * library.  Internal to the FMU binary: nothing here is exported from it.
 */
#ifndef FIND_PYTHON_H
#define FIND_PYTHON_H

#include <limits.h>
#include <stddef.h>

#define HIDDEN __attribute__((visibility("hidden")))

#define MIN_MINOR 8          /* the limited API pyfmu_impl.so is built for: 3.8 */
#define NEWEST_MINOR 30      /* the newest 3.X whose soname is tried on the library path */
#define USER_VARIABLE "BACKLASH_FMU_PYTHON"

/* a growing text: the list of candidates tried */
typedef struct { char *s; size_t len, cap; } Text;
HIDDEN void add(Text *t, const char *fmt, ...);

/* one Python */
typedef struct {
    char lib[PATH_MAX];   /* the library file, resolved */
    char home[PATH_MAX];  /* the prefix of its standard library */
    char version[64];
    int minor;
} Python;

/* one search: every candidate tried and why it was refused, and the user's that were not used */
typedef struct {
    Text tried;            /* every candidate and why it was refused */
    Text warnings;         /* refused candidates the user named */
    char seen[64][PATH_MAX];
    int nseen;
} Search;

/* Find a Python for a host that has none: 0 with py filled, or -1 with the whole story in s. */
HIDDEN int discover(const char *resources_uri, Python *py, Search *s);
/* The host's own interpreter (a Python host, or a library linked in): 0 if 3.8 or newer. */
HIDDEN int host_python(Python *py, char *why, size_t nw);
/* The prefix of lib's standard library (home), from where the library lies or the recorded one. */
HIDDEN int find_home(const char *lib, int minor, const char *recorded_home, char *home, size_t n, char *why, size_t nw);
HIDDEN void dirname_of(const char *path, char *out, size_t n);

#endif

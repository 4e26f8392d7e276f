/*
 * What a native block's generated C needs besides its kernels: the variable table's record and
 * the messages' text, with numbers written as Python's repr() writes them (the shortest digits
 * that read back to the same double; positional from 1e-4 to 1e16, else d.ddde+XX), so that a
 * native FMU's message says what the Python FMU's says.
 */
#ifndef BK_SUPPORT_H
#define BK_SUPPORT_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef BK_FMI3
/* an FMI 3.0 binary (runtime/bk_fmi3.c): the FMI 2.0 layer is its inside, its functions declared
   nowhere with an export attribute, so -fvisibility=hidden keeps them out of the binary's
   interface (mingw exports only the dllexport'ed fmi3 functions once there are any) */
#include "fmi2FunctionTypes.h"
#define fmi2Version "2.0"
#else
#include "fmi2Functions.h"
#endif

enum { BK_PARAMETER, BK_INPUT, BK_OUTPUT };
enum { BK_REAL, BK_INTEGER, BK_BOOLEAN, BK_STRING };

typedef struct {
    const char *name;
    int kind;       /* BK_PARAMETER, BK_INPUT, BK_OUTPUT */
    int type;       /* BK_REAL, BK_INTEGER, ... */
    size_t index;   /* a parameter: its offset in bk_params; an input or output: its place */
    double start;
    const char *unit;
} bk_var;

#define BK_TEXT 4096
typedef struct { char s[BK_TEXT]; size_t n; } bk_text;

static void bk_printf(bk_text *t, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (t->n >= sizeof t->s - 1) return;
    va_start(ap, fmt);
    k = vsnprintf(t->s + t->n, sizeof t->s - t->n, fmt, ap);
    va_end(ap);
    if (k > 0) t->n = t->n + (size_t)k < sizeof t->s ? t->n + (size_t)k : sizeof t->s - 1;
}

/* repr(x) of a Python float */
static void bk_repr(bk_text *t, double x)
{
    char buf[40], digits[24];
    int p, exp10, nd = 0;
    if (isnan(x)) { bk_printf(t, "nan"); return; }
    if (isinf(x)) { bk_printf(t, x > 0 ? "inf" : "-inf"); return; }
    if (x == 0.0) { bk_printf(t, signbit(x) ? "-0.0" : "0.0"); return; }
    for (p = 0; p < 17; p++) { /* the shortest %.{p}e that reads back as x */
        snprintf(buf, sizeof buf, "%.*e", p, x);
        if (strtod(buf, NULL) == x) break;
    }
    { /* buf: [-]d.ddde[+-]XX -> the digits and the decimal exponent */
        const char *s = buf;
        if (*s == '-') s++;
        for (; *s && *s != 'e'; s++)
            if (*s >= '0' && *s <= '9') digits[nd++] = *s;
        digits[nd] = 0;
        exp10 = atoi(s + 1);
        while (nd > 1 && digits[nd - 1] == '0') digits[--nd] = 0;
    }
    if (x < 0) bk_printf(t, "-");
    if (exp10 < -4 || exp10 >= 16) {
        bk_printf(t, "%c", digits[0]);
        if (nd > 1) bk_printf(t, ".%s", digits + 1);
        bk_printf(t, "e%c%02d", exp10 < 0 ? '-' : '+', exp10 < 0 ? -exp10 : exp10);
    } else if (exp10 < 0) {
        bk_printf(t, "0.");
        for (int i = 0; i < -exp10 - 1; i++) bk_printf(t, "0");
        bk_printf(t, "%s", digits);
    } else {
        for (int i = 0; i <= exp10; i++) bk_printf(t, "%c", i < nd ? digits[i] : '0');
        bk_printf(t, ".");
        if (nd > exp10 + 1) bk_printf(t, "%s", digits + exp10 + 1);
        else bk_printf(t, "0");
    }
}

/* str(x) of a Python float is its repr */
static void bk_float_str(bk_text *t, double x) { bk_repr(t, x); }

#endif

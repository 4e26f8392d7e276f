/* file:// URI of an FMU's resources -> local path (percent-decoded, no trailing slash);
 * shared by the loader and the implementation.  The caller frees the result.
 * A malformed URI gives NULL and the reason in *why (a static string): a '%' not followed by two
 * hex digits (%zz, a trailing %), an encoded NUL (%00, which would cut the path short), a
 * scheme other than file:, a host other than localhost, or a decoded path longer than
 * URI_PATH_LIMIT bytes (the callers append a file name to it in PATH_MAX-sized buffers, and a
 * path cut short there could name another file).  A plain path is taken as it is. */
#ifndef PYFMU_URI_H
#define PYFMU_URI_H

#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#define URI_PATH_LIMIT 3900

static int hex_digit(char ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

__attribute__((unused)) static char *uri_to_path(const char *uri, const char **why)
{
    static const char *ignored;
    if (why == NULL) why = &ignored;
    *why = NULL;
    if (uri == NULL || uri[0] == 0) { *why = "it is empty"; return NULL; }
    const char *p = uri;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
        else if (*p != '/') { *why = "file:// is followed by a host other than localhost"; return NULL; }
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    } else if (isalpha((unsigned char)p[0])) {
        const char *q = p;
        while (isalnum((unsigned char)*q) || *q == '+' || *q == '-' || *q == '.') q++;
        if (*q == ':' && q - p > 1) { *why = "its scheme is not file:"; return NULL; }
    }
    char *out = (char *)malloc(strlen(p) + 1), *o = out;
    if (out == NULL) { *why = "out of memory"; return NULL; }
    for (; *p; p++) {
        if (*p != '%') { *o++ = *p; continue; }
        int hi = p[1] ? hex_digit(p[1]) : -1, lo = (hi >= 0 && p[2]) ? hex_digit(p[2]) : -1;
        if (hi < 0 || lo < 0) { *why = "a '%' is not followed by two hex digits"; free(out); return NULL; }
        if (hi == 0 && lo == 0) { *why = "it encodes a NUL character (%00)"; free(out); return NULL; }
        *o++ = (char)(hi * 16 + lo);
        p += 2;
    }
    *o = 0;
    size_t n = strlen(out);
    if (n > URI_PATH_LIMIT) {
        *why = "it names a path longer than 3900 bytes (decoded), more than this FMU takes";
        free(out);
        return NULL;
    }
    while (n > 1 && out[n - 1] == '/') out[--n] = 0;
    return out;
}

/* A local path (FMI 3.0's resourcePath) as the file:// URI uri_to_path reads back to the same path:
 * every byte but letters, digits, '/', '-', '.', '_' and '~' percent-encoded, so a '%' or a space
 * in a folder's name is itself again.  The caller frees the result; NULL without memory. */
static inline char *path_to_uri(const char *path)
{
    static const char hex[] = "0123456789ABCDEF";
    char *out = (char *)malloc(7 + 3 * strlen(path) + 1), *o = out;
    if (out == NULL) return NULL;
    const char *scheme = path[0] == '/' ? "file://" : "file:"; /* a relative path stays one */
    memcpy(o, scheme, strlen(scheme));
    o += strlen(scheme);
    for (const unsigned char *p = (const unsigned char *)path; *p; p++) {
        unsigned char ch = *p; /* not isalnum: a locale's letters are not the URI's */
        if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '/' ||
            ch == '-' || ch == '.' || ch == '_' || ch == '~') {
            *o++ = (char)ch;
        } else {
            *o++ = '%';
            *o++ = hex[ch >> 4];
            *o++ = hex[ch & 15];
        }
    }
    *o = 0;
    return out;
}

#endif

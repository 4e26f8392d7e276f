/* The communication loop of our Gauss-Seidel master, in C: the compiled FMU master.
 *
 * It makes exactly the FMI calls the Python master (systems/engines/master.py and the run loop
 * of systems/engines/cosim.py) makes, in the same order, through the FMUs' own function
 * pointers, which the host (fmpy) has already loaded and instantiated:
 *
 *   for n in [n0, n1):  t = n h
 *     for every plan entry (dependency order): fmi2GetReal(src, vrs) -> values, all finite,
 *         then for every destination fmi2SetReal(dst, its vrs, the values at its positions);
 *         an Integer or Boolean entry the same through fmi2Get/SetInteger or fmi2Get/SetBoolean
 *         (fmi2Integer and fmi2Boolean are both int in FMI 2.0), its values kept as doubles;
 *     the bonds' delivered and received energies from the values read;
 *     every output time: one fmi2GetReal / fmi2GetInteger per record group, all finite;
 *     if n == n_steps: stop;  fmi2DoStep(fmu, t, h, fmi2True) for every FMU.
 *
 * Every status is checked; the first call that does not return fmi2OK or fmi2Warning ends the
 * chunk with its place (err), and Python reports it with the FMU's log messages.  Nothing here
 * knows what the FMUs compute.
 */
#include <math.h>
#include <stddef.h>

typedef int (*get_real_t)(void *, const unsigned int *, size_t, double *);
typedef int (*set_real_t)(void *, const unsigned int *, size_t, const double *);
typedef int (*get_int_t)(void *, const unsigned int *, size_t, int *);
typedef int (*set_int_t)(void *, const unsigned int *, size_t, const int *);
typedef int (*do_step_t)(void *, double, double, int);

enum { OK = 0, E_GET = 1, E_SET = 2, E_STEP = 3, E_NONFINITE = 4, E_GETINT = 5, E_RECORD_NONFINITE = 6,
       E_SETINT = 7, E_GETBOOL = 8, E_SETBOOL = 9 };
enum { K_REAL = 0, K_INTEGER = 1, K_BOOLEAN = 2 };

typedef struct {
    int n_fmus;
    void **comp;
    get_real_t *get_real;
    set_real_t *set_real;
    get_int_t *get_int;
    do_step_t *do_step;
    /* plan entries: source fmu, its output vrs (vr_pool[e_vr..e_vr+e_n]), values at val[e_val..] */
    int n_entries;
    const int *e_src, *e_n, *e_vr, *e_val, *e_tgt, *e_ntgt;
    /* targets: destination fmu, count, vrs (vr_pool), positions into the entry's values (pos_pool) */
    const int *t_dst, *t_n, *t_vr, *t_pos;
    const unsigned int *vr_pool;
    const int *pos_pool;
    double *val;      /* every value read by the plan, one slot each */
    double *scratch;  /* the values one destination is given */
    /* record groups: fmu, integer?, count, vrs (vr_pool), columns (col_pool) */
    int n_groups;
    const int *g_fmu, *g_int, *g_n, *g_vr, *g_col;
    const int *col_pool;
    int n_cols;
    int *iscratch;
    double *rowbuf;
    /* bonds: slots in val of the element's torque, the node's speed and angle */
    int n_bonds;
    const int *b_tau, *b_w, *b_phi;
    double *b_prev; /* tau, w, phi of the last point */
    int *b_has;
    double *b_acc;  /* delivered, received */
    /* the kind of each plan entry (K_REAL, K_INTEGER, K_BOOLEAN) and the functions of the other kinds */
    const int *e_kind;
    get_int_t *get_bool;
    set_int_t *set_int;
    set_int_t *set_bool;
} Plan;

/* An Integer or Boolean entry: read into iscratch, kept in v as doubles, set from them. */
static int transfer_ints(Plan *p, int e, double *v, int *err, long n) {
    int src = p->e_src[e], cnt = p->e_n[e], boolean = p->e_kind[e] == K_BOOLEAN;
    int st = (boolean ? p->get_bool[src] : p->get_int[src])(p->comp[src], p->vr_pool + p->e_vr[e], (size_t)cnt,
                                                             p->iscratch);
    (void)n;
    if (st > 1) { err[0] = boolean ? E_GETBOOL : E_GETINT; err[1] = src; err[2] = st; err[3] = e; return 1; }
    for (int i = 0; i < cnt; i++) v[i] = (double)p->iscratch[i];
    for (int k = p->e_tgt[e]; k < p->e_tgt[e] + p->e_ntgt[e]; k++) {
        int dst = p->t_dst[k], m = p->t_n[k];
        const int *pos = p->pos_pool + p->t_pos[k];
        for (int i = 0; i < m; i++) p->iscratch[i] = (int)v[pos[i]];
        st = (boolean ? p->set_bool[dst] : p->set_int[dst])(p->comp[dst], p->vr_pool + p->t_vr[k], (size_t)m,
                                                             p->iscratch);
        if (st > 1) { err[0] = boolean ? E_SETBOOL : E_SETINT; err[1] = dst; err[2] = st; err[3] = k; return 1; }
    }
    return 0;
}

/* err[0] what failed, err[1] fmu, err[2] status or slot, err[3] step */
long run_chunk(Plan *p, long n0, long n1, long n_steps, double h, long every, double *rec, int *err) {
    for (long n = n0; n < n1; n++) {
        double t = n * h;
        for (int e = 0; e < p->n_entries; e++) {
            int src = p->e_src[e], cnt = p->e_n[e];
            double *v = p->val + p->e_val[e];
            if (p->e_kind[e] != K_REAL) {
                if (transfer_ints(p, e, v, err, n)) return n;
                continue;
            }
            int st = p->get_real[src](p->comp[src], p->vr_pool + p->e_vr[e], (size_t)cnt, v);
            if (st > 1) { err[0] = E_GET; err[1] = src; err[2] = st; err[3] = e; return n; }
            for (int i = 0; i < cnt; i++)
                if (!isfinite(v[i])) { err[0] = E_NONFINITE; err[1] = src; err[2] = p->e_val[e] + i; err[3] = e; return n; }
            for (int k = p->e_tgt[e]; k < p->e_tgt[e] + p->e_ntgt[e]; k++) {
                int dst = p->t_dst[k], m = p->t_n[k];
                const int *pos = p->pos_pool + p->t_pos[k];
                for (int i = 0; i < m; i++) p->scratch[i] = v[pos[i]];
                st = p->set_real[dst](p->comp[dst], p->vr_pool + p->t_vr[k], (size_t)m, p->scratch);
                if (st > 1) { err[0] = E_SET; err[1] = dst; err[2] = st; err[3] = k; return n; }
            }
        }
        for (int b = 0; b < p->n_bonds; b++) {
            double tau = p->val[p->b_tau[b]], w = p->val[p->b_w[b]], phi = p->val[p->b_phi[b]];
            if (p->b_has[b]) {
                double *prev = p->b_prev + 3 * b;
                /* components.interfaces.bond_energy, in C */
                p->b_acc[2 * b] += prev[0] * prev[1] * h;
                p->b_acc[2 * b + 1] += prev[0] * (phi - prev[2]);
            }
            p->b_prev[3 * b] = tau; p->b_prev[3 * b + 1] = w; p->b_prev[3 * b + 2] = phi;
            p->b_has[b] = 1;
        }
        if (n % every == 0) {
            double *row = rec + ((n - n0) / every) * p->n_cols;
            for (int g = 0; g < p->n_groups; g++) {
                int f = p->g_fmu[g], cnt = p->g_n[g], st;
                const int *cols = p->col_pool + p->g_col[g];
                if (p->g_int[g]) {  /* K_INTEGER or K_BOOLEAN */
                    get_int_t get = p->g_int[g] == K_BOOLEAN ? p->get_bool[f] : p->get_int[f];
                    st = get(p->comp[f], p->vr_pool + p->g_vr[g], (size_t)cnt, p->iscratch);
                    if (st > 1) { err[0] = p->g_int[g] == K_BOOLEAN ? E_GETBOOL : E_GETINT; err[1] = f; err[2] = st; err[3] = -1 - g; return n; }
                    for (int i = 0; i < cnt; i++) row[cols[i]] = (double)p->iscratch[i];
                } else {
                    st = p->get_real[f](p->comp[f], p->vr_pool + p->g_vr[g], (size_t)cnt, p->rowbuf);
                    if (st > 1) { err[0] = E_GET; err[1] = f; err[2] = st; err[3] = -1 - g; return n; }
                    for (int i = 0; i < cnt; i++) row[cols[i]] = p->rowbuf[i];
                }
            }
            /* checked in the order the groups were read, as the Python observer does */
            for (int g = 0; g < p->n_groups; g++) {
                const int *cols = p->col_pool + p->g_col[g];
                for (int i = 0; i < p->g_n[g]; i++)
                    if (!isfinite(row[cols[i]])) { err[0] = E_RECORD_NONFINITE; err[1] = p->g_fmu[g]; err[2] = cols[i]; err[3] = g; return n; }
            }
        }
        if (n == n_steps) return n + 1;
        for (int f = 0; f < p->n_fmus; f++) {
            int st = p->do_step[f](p->comp[f], t, h, 1);
            if (st > 1) { err[0] = E_STEP; err[1] = f; err[2] = st; err[3] = -1; return n; }
        }
    }
    return n1;
}

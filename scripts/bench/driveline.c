/* The default driveline (seed 004 Fig. 5b, gear 5) written by hand in C: the benchmark's
 * yardstick for the compiled engine, and nothing else uses it.
 *
 * Same scheme and the same arithmetic as the kernels in components/ (leapfrog inertias with
 * held torques, the clutch's Jenkins element split at +-theta12, Cai stiffness, Hunt-Crossley
 * contact, the mesh's damping work), in the master's calling order.  The constants come from
 * params.h, which scripts/benchmark.py writes from the kernels' own prepared parameters.
 *
 *   driveline N_STEPS   -> prints "RI <value> ns_per_step <value>"
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "params.h"

typedef struct { double phi, w_half, a_prev, h_prev, started; } Inertia;

static double speed(const Inertia *j, double w_start) {
    return j->started != 0.0 ? j->w_half + 0.5 * j->a_prev * j->h_prev : w_start;
}

static void advance(Inertia *j, double w_start, double a, double h) {
    if (j->started != 0.0) j->w_half += 0.5 * a * (j->h_prev + h);
    else j->w_half = w_start + 0.5 * a * h;
    j->phi += j->w_half * h;
    j->a_prev = a; j->h_prev = h; j->started = 1.0;
}

static int stage_of(double d) { return d > CL_TH12 ? 1 : (d < -CL_TH12 ? -1 : 0); }

static double elastic(double d) {
    if (d > CL_TH12) return CL_K1 * CL_TH12 + CL_K2 * (d - CL_TH12);
    if (d < -CL_TH12) return -(CL_K1 * CL_TH12 + CL_K2 * (-d - CL_TH12));
    return CL_K1 * d;
}

static double jenkins(double H, double a, double b, double *dE) {
    int st = stage_of(0.5 * (a + b));
    double lo = -0.5 * CL_H1, hi = 0.5 * CL_H1;
    if (st == 1) { lo = -0.5 * CL_H1; hi = CL_H2 - 0.5 * CL_H1; }
    else if (st == -1) { lo = -(CL_H2 - 0.5 * CL_H1); hi = 0.5 * CL_H1; }
    double H0 = fmin(fmax(H, lo), hi);
    double release = (H * H - H0 * H0) / (2.0 * CL_KH);
    double dth = b - a, trial = H0 + CL_KH * dth;
    double H1 = fmin(fmax(trial, lo), hi);
    if (H1 == trial) { *dE = release; return H1; }
    *dE = release + H1 * (dth - (H1 - H0) / CL_KH);
    return H1;
}

static double path(double H, double start, double end, double *dE) {
    double c1 = end > start ? -CL_TH12 : CL_TH12, c2 = -c1;
    double lo = fmin(start, end), hi = fmax(start, end), a = start, e;
    *dE = 0.0;
    if (lo < c1 && c1 < hi) { H = jenkins(H, a, c1, &e); *dE += e; a = c1; }
    if (lo < c2 && c2 < hi) { H = jenkins(H, a, c2, &e); *dE += e; a = c2; }
    H = jenkins(H, a, end, &e); *dE += e;
    return H;
}

static double cai(double s) {
    double total = 0.0;
    for (int i = 0; i < ME_NPAIRS; i++) {
        double v = i + s;
        if (v < 0.0 || v > ME_EPS) continue;
        double z = (v - 0.5 * ME_EPS) / (1.125 * ME_EPSA);
        total += exp(ME_CA * pow(fabs(z), 3.0));
    }
    return ME_KP * total;
}

int main(int argc, char **argv) {
    long n_steps = argc > 1 ? atol(argv[1]) : 200000;
    const double h = STEP, two_pi = 2.0 * M_PI;
    Inertia fw = {0}, hub = {0}, sh = {0}, gr = {0};
    double H = CL_HSTART, dth_c = 0.0, E_cl = 0.0, E_ds = 0.0, E_dg = 0.0;
    double E_damp = 0.0, x0 = 0.0, Fd0 = 0.0, has_prev = 0.0;
    double sum_g = 0.0, sum_f = 0.0; long n_rec = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long n = 0; n <= n_steps; n++) {
        double t = n * h, tev = n == 0 ? 0.0 : (n - 1) * h + h;
        double T_eng = EN_TAU0;
        if (EN_A1 != 0.0) T_eng += EN_A1 * sin(EN_OM1 * tev + EN_P1);
        double w_fw = speed(&fw, 0.0), w_hub = speed(&hub, 0.0), w_sh = speed(&sh, 0.0), w_gr = speed(&gr, 0.0);
        /* clutch: flange a flywheel, b hub */
        double dth = fw.phi - hub.phi;
        if (n == 0) dth_c = dth;
        double dEc, Hn = path(H, dth_c, dth, &dEc), dw = w_fw - w_hub;
        double T = elastic(dth) + Hn + CL_D * dw;
        /* input shaft: a hub, b shaft */
        double prel = sh.phi - hub.phi, wrel = w_sh - w_hub;
        double tau_in = IS_C * (prel - IS_PHI0) + IS_D * wrel;
        double tau_ds = -(DS_T + DS_D * w_sh), tau_dg = -(DG_T + DG_D * w_gr);
        /* mesh: a shaft (pinion), b gear */
        double arg = ME_ZA * sh.phi + ME_EPH;
        double e = ME_E0 + ME_E1 * sin(arg), e_dot = ME_E1 * cos(arg) * ME_ZA * w_sh;
        double x = ME_RBA * sh.phi - ME_RBB * gr.phi - e;
        double x_dot = ME_RBA * w_sh - ME_RBB * w_gr - e_dot;
        double v = ME_ZA * sh.phi / two_pi + ME_S0, s = v - floor(v);
        double k = cai(s), p_d = x - ME_HALFB, p_b = -x - ME_HALFB, F_d = 0.0, F_b = 0.0;
        if (p_d > 0.0) { F_d = k * p_d * (1.0 + 1.5 * ME_GAMMA * x_dot); if (!(F_d > 0.0)) F_d = 0.0; }
        if (p_b > 0.0) { F_b = k * p_b * (1.0 + 1.5 * ME_GAMMA * -x_dot); if (!(F_b > 0.0)) F_b = 0.0; }
        double F = F_d - F_b;
        double el = (p_d > 0.0 ? k * p_d : 0.0) - (p_b > 0.0 ? k * p_b : 0.0);
        if (has_prev != 0.0) E_damp += Fd0 * (x - x0);
        double tau_ma = -ME_RBA * F, tau_mb = ME_RBB * F;
        /* the inertias' accelerations from the six torque inputs (unconnected ones 0) */
        double a_fw = (T_eng + -T + 0.0 + 0.0 + 0.0 + 0.0) / FW_J;
        double a_hub = (T + tau_in + 0.0 + 0.0 + 0.0 + 0.0) / HUB_J;
        double a_sh = (-tau_in + tau_ds + tau_ma + 0.0 + 0.0 + 0.0) / SH_J;
        double a_gr = (tau_mb + tau_dg + 0.0 + 0.0 + 0.0 + 0.0) / GR_J;
        if (n % EVERY == 0 && t >= T_SETTLE) { sum_g += a_gr * a_gr; sum_f += a_fw * a_fw; n_rec++; }
        if (n == n_steps) break;
        /* doStep */
        advance(&fw, 0.0, a_fw, h); advance(&hub, 0.0, a_hub, h);
        advance(&sh, 0.0, a_sh, h); advance(&gr, 0.0, a_gr, h);
        H = Hn; dth_c = dth; E_cl = E_cl + (dEc + CL_D * dw * dw * h);
        E_ds = E_ds + (-tau_ds * w_sh) * h; E_dg = E_dg + (-tau_dg * w_gr) * h;
        has_prev = 1.0; x0 = x; Fd0 = F - el;
        (void)t;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)n_steps;
    printf("RI %.17g ns_per_step %.3f E %.6g\n", sqrt(sum_g / n_rec) / sqrt(sum_f / n_rec), ns, E_cl + E_ds + E_dg + E_damp);
    return 0;
}

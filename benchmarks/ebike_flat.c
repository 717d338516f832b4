/* Reference implementation in C of the fuel-cell pedal-assist bicycle (reference specification ebike.md,
 * section 2), written from the specification alone: flat road, no speed control, classical RK4 at h = 1 ms,
 * the controller (PAS filter, current limit, applied ratio) sampled every 10 ms, one design after another on
 * one thread.  It serves as the speed baseline of the 1000-design sweep and as an independent oracle.
 *
 * Usage: ebike_flat DURATION_S < designs   (one "cells fuel_pressure_bar" pair per line)
 * Output: one line per design: x(T) v(T) E_fc(T) n_H2(T) E_fc(T - 10 s), then "seconds S" (the loop alone).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

/* parameters of the specification's section 3 (parameter set hung2020) */
static const double M_B = 23.0, M_R = 75.0, R_W = 0.34, L_C = 0.175, GAMMA = 4.0, G_ACC = 9.81, RHO = 1.2;
static const double R_GAS = 8.314462618, FARADAY = 96485.33212, CDA = 0.5, C_R = 0.006, V_WIND = 0.0;
static const double F_H = 125.0, K_B = 0.9, R_A = 0.5, L_A = 2e-3, J_ROT = 0.02, B_1 = 0.005, I_MAX = 22.0;
static const double T_ST = 328.15, P_AIR = 1.0, ALPHA = 0.5, N_EL = 2.0, J_0 = 1e-6, J_N = 2e-3, R_ASR = 0.15;
static const double J_L = 1.4, B_C = 0.05, A_CELL = 45.0, ETA_DC = 0.95, TAU_F = 0.5, TAU_ON = 10.0;
static const double D_0 = 1.0, U_MAX = 1.6, T_S = 0.01, H = 1e-3;

typedef struct { double k, e_n, a_act; } Stack;

static double stack_voltage(const Stack *s, double i_st) {
    double j = fmin(i_st / A_CELL, 0.999 * J_L);
    return s->k * (s->e_n - s->a_act * log((j + J_N) / J_0) - j * R_ASR - B_C * log(J_L / (J_L - j)));
}

/* y = (x, v, i_a, theta, E_fc, n_H2); d the held ratio; flat road (G = 0) */
static void rhs(const Stack *s, const double *y, double d, double *dy) {
    const double m = M_B + M_R, omega = y[1] / R_W, ia = fmax(y[2], 0.0);
    const double i_st = d * ia / ETA_DC, v_s = stack_voltage(s, i_st), u_a = d * v_s;
    const double t_r = L_C * F_H * fabs(cos(y[3])) / GAMMA, vr = y[1] + V_WIND;
    const double f_w = 0.5 * RHO * CDA * vr * fabs(vr), f_r = m * G_ACC * C_R;
    dy[0] = y[1];
    dy[1] = ((t_r + K_B * ia - B_1 * omega) / R_W - f_w - f_r) / (m + J_ROT / (R_W * R_W));
    dy[2] = (y[2] <= 0.0 && u_a <= K_B * omega) ? 0.0 : (u_a - R_A * y[2] - K_B * omega) / L_A;
    dy[3] = omega / GAMMA;
    dy[4] = v_s * i_st;
    dy[5] = s->k * i_st / (2.0 * FARADAY);
}

static void rk4_step(const Stack *s, double *y, double d) {
    double k1[6], k2[6], k3[6], k4[6], t[6];
    rhs(s, y, d, k1);
    for (int i = 0; i < 6; i++) t[i] = y[i] + 0.5 * H * k1[i];
    rhs(s, t, d, k2);
    for (int i = 0; i < 6; i++) t[i] = y[i] + 0.5 * H * k2[i];
    rhs(s, t, d, k3);
    for (int i = 0; i < 6; i++) t[i] = y[i] + H * k3[i];
    rhs(s, t, d, k4);
    for (int i = 0; i < 6; i++) y[i] += H / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    y[2] = fmax(y[2], 0.0);
}

static void ride(double cells, double p_fuel, long samples, double *out) {
    Stack s = {cells, 1.229 - 8.5e-4 * (T_ST - 298.15)
                          + R_GAS * T_ST / (2.0 * FARADAY) * log(p_fuel * sqrt(0.21 * P_AIR)),
               R_GAS * T_ST / (ALPHA * N_EL * FARADAY)};
    double y[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, tau = 0.0, d = 0.0, e_back = 0.0;
    for (long n = 0; n < samples; n++) {
        tau += T_S / TAU_F * (L_C * F_H * fabs(cos(y[3])) - tau);
        double share = fmin(fmax(tau / TAU_ON, 0.0), 1.0);
        double v_s = stack_voltage(&s, d * fmax(y[2], 0.0) / ETA_DC);  /* measured with the held d_{n-1} */
        double d_lim = (K_B * y[1] / R_W + R_A * I_MAX) / v_s;
        d = fmax(0.0, fmin(share * fmin(fmax(D_0, 0.0), U_MAX), d_lim));
        if (n == samples - 1001) e_back = y[4];
        if (n == samples - 1) break;
        for (int i = 0; i < 10; i++) rk4_step(&s, y, d);
    }
    out[0] = y[0]; out[1] = y[1]; out[2] = y[4]; out[3] = y[5]; out[4] = e_back;
}

int main(int argc, char **argv) {
    if (argc != 2) { fprintf(stderr, "usage: ebike_flat DURATION_S < designs\n"); return 2; }
    long samples = lround(atof(argv[1]) / T_S) + 1;
    size_t cap = 1024, n = 0;
    double *designs = malloc(2 * cap * sizeof *designs);
    while (scanf("%lf %lf", &designs[2 * n], &designs[2 * n + 1]) == 2)
        if (++n == cap) designs = realloc(designs, 2 * (cap *= 2) * sizeof *designs);
    double *out = malloc(5 * (n ? n : 1) * sizeof *out);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (size_t i = 0; i < n; i++) ride(designs[2 * i], designs[2 * i + 1], samples, out + 5 * i);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    for (size_t i = 0; i < n; i++)
        printf("%.17g %.17g %.17g %.17g %.17g\n", out[5 * i], out[5 * i + 1], out[5 * i + 2], out[5 * i + 3],
               out[5 * i + 4]);
    printf("seconds %.6f\n", (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    free(designs); free(out);
    return 0;
}

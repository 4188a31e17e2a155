/* The modal wheel shared by the FMI 2.0 and FMI 3.0 test FMUs (modal_wheel.c, modal_wheel_fmi3.c):
 * the modes read from resources/modes.txt (n, then per mode f[Hz] zeta mass phi1..phi6), the
 * outputs in the FMU's own units (mm/s, rad/s, mm) and the state derivatives for inputs in kN, kN.m.
 * States: modal velocities then modal displacements (mass-normalised modeshapes). */
#ifndef MODAL_WHEEL_CORE_H
#define MODAL_WHEEL_CORE_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXN 64
#define NIN 4
#define NOUT 5

typedef struct {
    int n;
    double w[MAXN], z[MAXN], phi[6][MAXN];
} Modes;

static const int ROW[4] = {0, 1, 2, 5};   /* contact directions 1, 2, 3, 6 in the 6-row modeshape */

/* 0 on success; the file is <resources>/modes.txt, resources given as a path or a file:// URI */
static int read_modes(Modes *m, const char *resources) {
    char path[4096];
    const char *p = resources ? resources : "";
    if (strncmp(p, "file://", 7) == 0) p += 7;
    if (strncmp(p, "localhost", 9) == 0) p += 9;
    size_t len = strlen(p);
    snprintf(path, sizeof path, "%s%smodes.txt", p, (len && p[len - 1] == '/') ? "" : "/");
    FILE *f = fopen(path, "r");
    if (!f) return 1;
    if (fscanf(f, "%d", &m->n) != 1 || m->n < 1 || m->n > MAXN) { fclose(f); return 2; }
    for (int i = 0; i < m->n; i++) {
        double fr, zeta, mass, ph[6];
        if (fscanf(f, "%lf %lf %lf %lf %lf %lf %lf %lf %lf", &fr, &zeta, &mass, &ph[0], &ph[1], &ph[2], &ph[3],
                   &ph[4], &ph[5]) != 9) { fclose(f); return 3; }
        m->w[i] = 2.0 * M_PI * fr;
        m->z[i] = zeta;
        for (int k = 0; k < 6; k++) m->phi[k][i] = ph[k] / sqrt(mass);
    }
    fclose(f);
    return 0;
}

/* output k: 0..2 contact velocities [mm/s], 3 spin angular velocity [rad/s], 4 normal displacement [mm] */
static double modal_output(const Modes *m, const double *x, int k) {
    double s = 0.0;
    if (k < 4) {
        for (int i = 0; i < m->n; i++) s += m->phi[ROW[k]][i] * x[i];
        return k < 3 ? 1000.0 * s : s;
    }
    for (int i = 0; i < m->n; i++) s += m->phi[2][i] * x[m->n + i];
    return 1000.0 * s;
}

/* dx/dt for the inputs u (kN, kN, kN, kN.m) */
static void modal_derivatives(const Modes *m, const double *x, const double *u, double *dx) {
    int n = m->n;
    double f[4];
    for (int k = 0; k < 4; k++) f[k] = 1000.0 * u[k];          /* kN -> N, kN.m -> N.m */
    for (int i = 0; i < n; i++) {
        double q = 0.0;
        for (int k = 0; k < 4; k++) q += m->phi[ROW[k]][i] * f[k];
        dx[i] = -2.0 * m->z[i] * m->w[i] * x[i] - m->w[i] * m->w[i] * x[n + i] + q;
        dx[n + i] = x[i];
    }
}
#endif

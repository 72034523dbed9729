"""C source of the compiled PKM kernel (internal; compiled at first use by ``_native``).

A port of :meth:`PKMDynamics._geometry`, :meth:`PKMDynamics._inertia`,
:meth:`PKMDynamics._closure` (:mod:`flexpkm.dynamics.pkm`) and :meth:`Reduced.evaluate`
(:mod:`flexpkm.dynamics._reduced`), statement by statement, for the evaluation of the
independent-coordinate equations at every integration step; the numpy code stays the
reference and the fallback.  Kept as a string so that the package ships source only.
"""

SOURCE = r"""/* flexpkm.dynamics compiled kernel: the assumed-mode PKM terms (Kane's form) and the
 * independent-coordinate evaluation of one right-hand side.  A line-by-line port of
 * PKMDynamics._geometry / _inertia / _closure and Reduced.evaluate (flexpkm/dynamics/pkm.py,
 * _reduced.py), which stay the reference and the fallback; tests compare the two.
 * C99, no allocation: every array is owned by the Python caller. */
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef int64_t i64;

/* largest sizes of the fixed local arrays (the caller checks them) */
#define MAXJ 16
#define MAXN 256

typedef struct {
    i64 n_ch, n_j, ne, n, n_jt, ne_tot, n_bodies, ix0, ie0;
    const i64 *kinds;      /* n_j: 1 revolute, 0 prismatic */
    const i64 *has_origin; /* n_j */
    const double *axes;    /* n_j x 3, local */
    const double *origins; /* n_ch x n_j x 3, local */
    const double *base;    /* n_ch x 3 x 3 */
    const double *tip_dir; /* 3 */
    const i64 *lidx;       /* n_ch x (n_j + ne): chain joints, then eta (pad: n) */
    const double *emask;   /* n_ch x ne */
    const i64 *dir_out;    /* n_ch x ne */
    const double *gram;    /* n_ch x (ne + 2) x (ne + 2) */
    const double *first;   /* n_ch x (ne + 2) */
    const double *tipv;    /* n_ch x ne */
    const double *bL;      /* n_ch x (ne + 2) */
    const double *length;  /* n_ch */
    const double *pts;     /* 3 x n_ch, platform points in the tool frame */
    const double *centre;  /* 3 */
    const double *J;       /* 3 x 3 */
    double mass, gravity;
    const i64 *body_of;      /* n_bodies */
    const double *body_mass; /* n_bodies */
    const double *body_off;  /* n_bodies x 3 */
    const double *K, *D;     /* ne_tot x ne_tot */
    const double *c_joint;   /* n_jt */
} model_t;

/* work space of one evaluation (pointers into a caller-owned buffer) */
typedef struct {
    double *p, *R, *Jp, *Jw;   /* per joint snapshot: n_j x n_ch x {3, 9, n_j*3, n_j*3} */
    double *off, *axis, *disp; /* n_j x n_ch x 3 */
    double *x, *Rp, *W, *Rs;   /* 6, 9, 9, n_ch x 3 */
    double *e1, *d, *eta, *P;  /* n_ch x 3, n_ch x ne x 3, n_ch x ne,
                                  n_ch x (ne+2) x (n_j+ne) x 3 */
    double *w, *ab, *alb;      /* per joint velocity snapshot: n_j x n_ch x 3 */
    double *beta, *GP;         /* (ne+2) x 3, (ne+2) x (n_j+ne) x 3 (one chain) */
} geo_t;

/* lay the work space out (ws != NULL) or only count it (ws == NULL); returns its size */
static i64 geo_layout(const model_t *m, geo_t *g, double *ws) {
    i64 c = m->n_ch, j = m->n_j, e = m->ne, nl = j + e, used = 0;
#define TAKE(f, size) (g->f = ws ? ws + used : NULL, used += (size))
    TAKE(p, j * c * 3);
    TAKE(R, j * c * 9);
    TAKE(Jp, j * c * j * 3);
    TAKE(Jw, j * c * j * 3);
    TAKE(off, j * c * 3);
    TAKE(axis, j * c * 3);
    TAKE(disp, j * c * 3);
    TAKE(x, 6);
    TAKE(Rp, 9);
    TAKE(W, 9);
    TAKE(Rs, c * 3);
    TAKE(e1, c * 3);
    TAKE(d, c * e * 3);
    TAKE(eta, c * e);
    TAKE(P, c * (e + 2) * nl * 3);
    TAKE(w, j * c * 3);
    TAKE(ab, j * c * 3);
    TAKE(alb, j * c * 3);
    TAKE(beta, (e + 2) * 3);
    TAKE(GP, (e + 2) * nl * 3);
#undef TAKE
    return used;
}

static inline void cross(const double *a, const double *b, double *o) {
    double o0 = a[1] * b[2] - a[2] * b[1];
    double o1 = a[2] * b[0] - a[0] * b[2];
    double o2 = a[0] * b[1] - a[1] * b[0];
    o[0] = o0;
    o[1] = o1;
    o[2] = o2;
}

static inline void matvec(const double *A, const double *v, double *o) {
    double o0 = A[0] * v[0] + A[1] * v[1] + A[2] * v[2];
    double o1 = A[3] * v[0] + A[4] * v[1] + A[5] * v[2];
    double o2 = A[6] * v[0] + A[7] * v[1] + A[8] * v[2];
    o[0] = o0;
    o[1] = o1;
    o[2] = o2;
}

static inline void matmul3(const double *A, const double *B, double *o) {
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            t[3 * i + k] = A[3 * i] * B[k] + A[3 * i + 1] * B[3 + k] + A[3 * i + 2] * B[6 + k];
    memcpy(o, t, sizeof t);
}

static inline double dot3(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* rotation about the unit axis by angle (Rodrigues), as pkm._rodrigues */
static void rodrigues(const double *ax, double angle, double *o) {
    double x = ax[0], y = ax[1], z = ax[2], c = cos(angle), s = sin(angle), t = 1.0 - c;
    o[0] = c + t * x * x;
    o[1] = t * x * y - s * z;
    o[2] = t * x * z + s * y;
    o[3] = t * x * y + s * z;
    o[4] = c + t * y * y;
    o[5] = t * y * z - s * x;
    o[6] = t * x * z - s * y;
    o[7] = t * y * z + s * x;
    o[8] = c + t * z * z;
}

/* positions, partial velocities and closures at q (n + 1 entries, q[n] = 0):
 * PKMDynamics._geometry.  phi: 3 n_ch; phi_q: 3 n_ch x n. */
static void geometry(const model_t *m, const double *q, geo_t *g, double *phi, double *phi_q) {
    const i64 C = m->n_ch, NJ = m->n_j, NE = m->ne, NL = NJ + NE, n = m->n;
    for (i64 c = 0; c < C; c++) {
        double R[9], p[3] = {0, 0, 0}, Jp[MAXJ * 3], Jw[MAXJ * 3];
        memcpy(R, m->base + 9 * c, sizeof R);
        memset(Jp, 0, sizeof(double) * 3 * NJ);
        memset(Jw, 0, sizeof(double) * 3 * NJ);
        for (i64 k = 0; k < NJ; k++) {
            double qk = q[m->lidx[c * NL + k]];
            double *off = g->off + (k * C + c) * 3, *axis = g->axis + (k * C + c) * 3;
            double *disp = g->disp + (k * C + c) * 3, t[3];
            if (m->has_origin[k]) {
                matvec(R, m->origins + (c * NJ + k) * 3, off);
                for (i64 s = 0; s < NJ; s++) {
                    cross(Jw + 3 * s, off, t);
                    for (int a = 0; a < 3; a++) Jp[3 * s + a] += t[a];
                }
                for (int a = 0; a < 3; a++) p[a] += off[a];
            } else {
                off[0] = off[1] = off[2] = 0.0;
            }
            matvec(R, m->axes + 3 * k, axis);
            if (m->kinds[k]) {
                double Rk[9];
                for (int a = 0; a < 3; a++) Jw[3 * k + a] = axis[a];
                rodrigues(m->axes + 3 * k, qk, Rk);
                matmul3(R, Rk, R);
                disp[0] = disp[1] = disp[2] = 0.0;
            } else {
                for (int a = 0; a < 3; a++) disp[a] = axis[a] * qk;
                for (i64 s = 0; s < NJ; s++) {
                    cross(Jw + 3 * s, disp, t);
                    for (int a = 0; a < 3; a++) Jp[3 * s + a] += t[a];
                }
                for (int a = 0; a < 3; a++) {
                    Jp[3 * k + a] = axis[a];
                    p[a] += disp[a];
                }
            }
            memcpy(g->p + (k * C + c) * 3, p, sizeof p);
            memcpy(g->R + (k * C + c) * 9, R, sizeof R);
            memcpy(g->Jp + (k * C + c) * NJ * 3, Jp, sizeof(double) * 3 * NJ);
            memcpy(g->Jw + (k * C + c) * NJ * 3, Jw, sizeof(double) * 3 * NJ);
        }
    }
    /* platform: x = q[ix], R = Rx(a) Ry(b) Rz(c), W maps the angle rates to omega */
    double *x = g->x;
    memcpy(x, q + m->ix0, 6 * sizeof(double));
    {
        double ca = cos(x[3]), sa = sin(x[3]), cb = cos(x[4]), sb = sin(x[4]);
        double cc = cos(x[5]), sc = sin(x[5]);
        double rx[9] = {1, 0, 0, 0, ca, -sa, 0, sa, ca};
        double ry[9] = {cb, 0, sb, 0, 1, 0, -sb, 0, cb};
        double rz[9] = {cc, -sc, 0, sc, cc, 0, 0, 0, 1};
        double W[9] = {1, 0, sb, 0, ca, -sa * cb, 0, sa, ca * cb};
        matmul3(rx, ry, g->Rp);
        matmul3(g->Rp, rz, g->Rp);
        memcpy(g->W, W, sizeof W);
    }
    for (i64 c = 0; c < C; c++) {
        double s[3] = {m->pts[c], m->pts[C + c], m->pts[2 * C + c]};
        matvec(g->Rp, s, g->Rs + 3 * c);
    }
    memset(phi_q, 0, sizeof(double) * 3 * C * n);
    const i64 L = NJ - 1;
    for (i64 c = 0; c < C; c++) {
        const double *pB = g->p + (L * C + c) * 3, *JpB = g->Jp + (L * C + c) * NJ * 3;
        const double *JwL = g->Jw + (L * C + c) * NJ * 3, *RL = g->R + (L * C + c) * 9;
        const double *e2 = g->axis + (L * C + c) * 3;
        double *e1 = g->e1 + 3 * c, e3[3];
        matvec(RL, m->tip_dir, e1);
        cross(e1, e2, e3);
        double *P = g->P + c * (NE + 2) * NL * 3;
        memset(P, 0, sizeof(double) * (NE + 2) * NL * 3);
        for (i64 s = 0; s < NJ; s++) {
            for (int a = 0; a < 3; a++) P[(0 * NL + s) * 3 + a] = JpB[3 * s + a];
            cross(JwL + 3 * s, e1, P + (1 * NL + s) * 3);
        }
        double S[3];
        for (int a = 0; a < 3; a++) S[a] = pB[a] + m->length[c] * e1[a];
        for (i64 k = 0; k < NE; k++) {
            double *dk = g->d + (c * NE + k) * 3;
            const double *src = m->dir_out[c * NE + k] ? e2 : e3;
            double mk = m->emask[c * NE + k];
            double ek = q[m->lidx[c * NL + NJ + k]] * mk;
            g->eta[c * NE + k] = ek;
            for (int a = 0; a < 3; a++) dk[a] = src[a];
            for (i64 s = 0; s < NJ; s++) {
                double t[3];
                cross(JwL + 3 * s, dk, t);
                for (int a = 0; a < 3; a++) P[((2 + k) * NL + s) * 3 + a] = ek * t[a];
            }
            for (int a = 0; a < 3; a++) P[((2 + k) * NL + NJ + k) * 3 + a] = dk[a] * mk;
            double tv = m->tipv[c * NE + k] * ek;
            for (int a = 0; a < 3; a++) S[a] += tv * dk[a];
        }
        for (int a = 0; a < 3; a++) phi[3 * c + a] = S[a] - (x[a] + g->Rs[3 * c + a]);
        /* closure Jacobian: the link end along the chain and eta columns, the platform point
           along the pose columns */
        for (i64 s = 0; s < NL; s++) {
            i64 col = m->lidx[c * NL + s];
            if (col >= n) continue;
            for (int a = 0; a < 3; a++) {
                double v = 0.0;
                for (i64 j = 0; j < NE + 2; j++)
                    v += m->bL[c * (NE + 2) + j] * P[(j * NL + s) * 3 + a];
                phi_q[(3 * c + a) * n + col] = v;
            }
        }
        for (int a = 0; a < 3; a++) phi_q[(3 * c + a) * n + m->ix0 + a] = -1.0;
        for (int b = 0; b < 3; b++) {
            double wa[3] = {g->W[b], g->W[3 + b], g->W[6 + b]}, t[3];
            cross(wa, g->Rs + 3 * c, t);
            for (int a = 0; a < 3; a++) phi_q[(3 * c + a) * n + m->ix0 + 3 + b] = -t[a];
        }
    }
}

/* mass matrix, inertia terms, applied forces, gamma and energies at the geometry with q':
 * PKMDynamics._inertia.  M: n x n; h, Q: n; gamma: 3 n_ch; energy: 3. */
static void inertia(const model_t *m, const double *q, const double *qd, geo_t *g, int bodies,
                    double *M, double *h, double *Q, double *gamma, double *energy) {
    const i64 C = m->n_ch, NJ = m->n_j, NE = m->ne, NL = NJ + NE, n = m->n, NB = NE + 2;
    const double grav = m->gravity;
    double Vg = 0.0;
    memset(M, 0, sizeof(double) * n * n);
    memset(h, 0, sizeof(double) * n);
    memset(Q, 0, sizeof(double) * n);
    for (i64 c = 0; c < C; c++) {
        double w[3] = {0, 0, 0}, ab[3] = {0, 0, 0}, alb[3] = {0, 0, 0}, t[3], u[3];
        for (i64 k = 0; k < NJ; k++) {
            double qdk = qd[m->lidx[c * NL + k]];
            const double *off = g->off + (k * C + c) * 3, *axis = g->axis + (k * C + c) * 3;
            if (m->has_origin[k]) {
                cross(alb, off, t);
                cross(w, off, u);
                double v[3];
                cross(w, u, v);
                for (int a = 0; a < 3; a++) ab[a] += t[a] + v[a];
            }
            if (m->kinds[k]) {
                cross(w, axis, t);
                for (int a = 0; a < 3; a++) {
                    alb[a] += t[a] * qdk;
                    w[a] += axis[a] * qdk;
                }
            } else {
                const double *disp = g->disp + (k * C + c) * 3;
                double wa[3], v[3];
                cross(w, axis, wa);
                cross(alb, disp, t);
                cross(w, disp, u);
                cross(w, u, v);
                for (int a = 0; a < 3; a++) ab[a] += t[a] + v[a] + 2.0 * wa[a] * qdk;
            }
            memcpy(g->w + (k * C + c) * 3, w, sizeof w);
            memcpy(g->ab + (k * C + c) * 3, ab, sizeof ab);
            memcpy(g->alb + (k * C + c) * 3, alb, sizeof alb);
        }
    }
    /* chain point bodies */
    for (i64 b = 0; bodies && b < m->n_bodies; b++) {
        i64 k = m->body_of[b];
        double mb = m->body_mass[b];
        for (i64 c = 0; c < C; c++) {
            const double *p1 = g->p + (k * C + c) * 3, *R1 = g->R + (k * C + c) * 9;
            const double *Jp1 = g->Jp + (k * C + c) * NJ * 3, *Jw1 = g->Jw + (k * C + c) * NJ * 3;
            const double *w1 = g->w + (k * C + c) * 3, *ab1 = g->ab + (k * C + c) * 3;
            const double *alb1 = g->alb + (k * C + c) * 3;
            double r[3], Jv[MAXJ * 3], beta[3], t[3], u[3], v[3];
            matvec(R1, m->body_off + 3 * b, r);
            for (i64 s = 0; s < NJ; s++) {
                cross(Jw1 + 3 * s, r, t);
                for (int a = 0; a < 3; a++) Jv[3 * s + a] = Jp1[3 * s + a] + t[a];
            }
            cross(alb1, r, t);
            cross(w1, r, u);
            cross(w1, u, v);
            for (int a = 0; a < 3; a++) beta[a] = ab1[a] + t[a] + v[a];
            for (i64 s = 0; s < NJ; s++) {
                i64 is = m->lidx[c * NL + s];
                for (i64 r2 = 0; r2 < NJ; r2++)
                    M[is * n + m->lidx[c * NL + r2]] += mb * dot3(Jv + 3 * s, Jv + 3 * r2);
                h[is] += mb * dot3(Jv + 3 * s, beta);
                Q[is] -= mb * grav * Jv[3 * s + 2];
            }
            Vg += mb * grav * (p1[2] + r[2]);
        }
    }
    /* links: M = sum_jl G_jl P_j^T P_l, h = sum_jl G_jl P_j^T beta_l (basis [1, x, phi]) */
    const i64 L = NJ - 1;
    for (i64 c = 0; c < C; c++) {
        const double *wL = g->w + (L * C + c) * 3, *abB = g->ab + (L * C + c) * 3;
        const double *albL = g->alb + (L * C + c) * 3, *e1 = g->e1 + 3 * c;
        const double *P = g->P + c * NB * NL * 3, *Gc = m->gram + c * NB * NB;
        const double *fc = m->first + c * NB;
        double *beta = g->beta, *GP = g->GP, t[3], u[3], v[3];
        for (int a = 0; a < 3; a++) beta[a] = abB[a];
        cross(albL, e1, t);
        cross(wL, e1, u);
        cross(wL, u, v);
        for (int a = 0; a < 3; a++) beta[3 + a] = t[a] + v[a];
        for (i64 k = 0; k < NE; k++) {
            const double *dk = g->d + (c * NE + k) * 3;
            double ek = g->eta[c * NE + k];
            double edk = qd[m->lidx[c * NL + NJ + k]] * m->emask[c * NE + k], wd[3];
            cross(wL, dk, wd);
            cross(albL, dk, t);
            cross(wL, wd, v);
            for (int a = 0; a < 3; a++)
                beta[(2 + k) * 3 + a] = ek * (t[a] + v[a]) + 2.0 * edk * wd[a];
        }
        for (i64 j = 0; j < NB; j++)
            for (i64 s = 0; s < NL; s++)
                for (int a = 0; a < 3; a++) {
                    double acc = 0.0;
                    for (i64 l = 0; l < NB; l++) acc += Gc[j * NB + l] * P[(l * NL + s) * 3 + a];
                    GP[(j * NL + s) * 3 + a] = acc;
                }
        for (i64 s = 0; s < NL; s++) {
            i64 is = m->lidx[c * NL + s];
            if (is >= n) continue;
            for (i64 r2 = 0; r2 < NL; r2++) {
                i64 ir = m->lidx[c * NL + r2];
                if (ir >= n) continue;
                double acc = 0.0;
                for (i64 j = 0; j < NB; j++)
                    acc += dot3(GP + (j * NL + s) * 3, P + (j * NL + r2) * 3);
                M[is * n + ir] += acc;
            }
            double hs = 0.0, qs = 0.0;
            for (i64 j = 0; j < NB; j++) {
                hs += dot3(GP + (j * NL + s) * 3, beta + 3 * j);
                qs += fc[j] * P[(j * NL + s) * 3 + 2];
            }
            h[is] += hs;
            Q[is] -= grav * qs;
        }
        const double *pB = g->p + (L * C + c) * 3;
        double vg = fc[0] * pB[2] + fc[1] * e1[2], ve = 0.0;
        for (i64 k = 0; k < NE; k++)
            ve += fc[2 + k] * g->eta[c * NE + k] * g->d[(c * NE + k) * 3 + 2];
        Vg += grav * (vg + ve);
        for (int a = 0; a < 3; a++) {
            double acc = 0.0;
            for (i64 j = 0; j < NB; j++) acc += m->bL[c * NB + j] * beta[3 * j + a];
            gamma[3 * c + a] = -acc;
        }
    }
    /* platform */
    {
        const double *x = g->x, *xd = qd + m->ix0, *W = g->W, *Rp = g->Rp;
        double ca = cos(x[3]), sa = sin(x[3]), cb = cos(x[4]), sb = sin(x[4]);
        const double *ad = xd + 3;
        double om[3], wdot[3], t[3], u[3], v[3], Rc[3], GC[18], betaC[3], Iw[9], tmp[9];
        matvec(W, ad, om);
        wdot[0] = cb * ad[1] * ad[2];
        wdot[1] = -sa * ad[0] * ad[1] + (sa * sb * ad[1] - ca * cb * ad[0]) * ad[2];
        wdot[2] = ca * ad[0] * ad[1] + (-sa * cb * ad[0] - ca * sb * ad[1]) * ad[2];
        for (i64 c = 0; c < C; c++) {
            const double *rs = g->Rs + 3 * c;
            cross(wdot, rs, t);
            cross(om, rs, u);
            cross(om, u, v);
            for (int a = 0; a < 3; a++) gamma[3 * c + a] += t[a] + v[a];
        }
        const double mp = m->mass;
        matvec(Rp, m->centre, Rc);
        memset(GC, 0, sizeof GC);
        for (int a = 0; a < 3; a++) GC[a * 6 + a] = 1.0;
        for (int b = 0; b < 3; b++) {
            double wb[3] = {W[b], W[3 + b], W[6 + b]};
            cross(wb, Rc, t);
            for (int a = 0; a < 3; a++) GC[a * 6 + 3 + b] = t[a];
        }
        cross(wdot, Rc, t);
        cross(om, Rc, u);
        cross(om, u, v);
        for (int a = 0; a < 3; a++) betaC[a] = t[a] + v[a];
        /* Iw = Rp J Rp^T */
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                tmp[3 * i + k] = Rp[3 * i] * m->J[k] + Rp[3 * i + 1] * m->J[3 + k] +
                                 Rp[3 * i + 2] * m->J[6 + k];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                Iw[3 * i + k] = tmp[3 * i] * Rp[3 * k] + tmp[3 * i + 1] * Rp[3 * k + 1] +
                                tmp[3 * i + 2] * Rp[3 * k + 2];
        double IwW[9];
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                IwW[3 * i + k] =
                    Iw[3 * i] * W[k] + Iw[3 * i + 1] * W[3 + k] + Iw[3 * i + 2] * W[6 + k];
        const i64 ix = m->ix0;
        for (int i = 0; i < 6; i++)
            for (int k = 0; k < 6; k++) {
                double acc =
                    mp * (GC[i] * GC[k] + GC[6 + i] * GC[6 + k] + GC[12 + i] * GC[12 + k]);
                if (i >= 3 && k >= 3)
                    acc += W[i - 3] * IwW[k - 3] + W[3 + i - 3] * IwW[3 + k - 3] +
                           W[6 + i - 3] * IwW[6 + k - 3];
                M[(ix + i) * n + ix + k] += acc;
            }
        double Iwd[3], Io[3], oIo[3], rot[3];
        matvec(Iw, wdot, Iwd);
        matvec(Iw, om, Io);
        cross(om, Io, oIo);
        for (int a = 0; a < 3; a++) rot[a] = Iwd[a] + oIo[a];
        for (int i = 0; i < 6; i++) {
            double acc = mp * (GC[i] * betaC[0] + GC[6 + i] * betaC[1] + GC[12 + i] * betaC[2]);
            if (i >= 3) acc += W[i - 3] * rot[0] + W[3 + i - 3] * rot[1] + W[6 + i - 3] * rot[2];
            h[ix + i] += acc;
            Q[ix + i] -= mp * grav * GC[12 + i];
        }
        Vg += mp * grav * (x[2] + Rc[2]);
    }
    /* elastic and damping forces, joint dampers */
    const i64 ie = m->ie0, E = m->ne_tot;
    double Eel = 0.0;
    for (i64 a = 0; a < E; a++) {
        double ka = 0.0, da = 0.0;
        for (i64 b = 0; b < E; b++) {
            ka += m->K[a * E + b] * q[ie + b];
            da += m->D[a * E + b] * qd[ie + b];
        }
        Q[ie + a] -= ka + da;
        Eel += q[ie + a] * ka;
    }
    for (i64 a = 0; a < m->n_jt; a++) Q[a] -= m->c_joint[a] * qd[a];
    for (i64 i = 0; i < n; i++)
        for (i64 k = i + 1; k < n; k++) {
            double s = 0.5 * (M[i * n + k] + M[k * n + i]);
            M[i * n + k] = s;
            M[k * n + i] = s;
        }
    double Ek = 0.0;
    for (i64 i = 0; i < n; i++) {
        double acc = 0.0;
        for (i64 k = 0; k < n; k++) acc += M[i * n + k] * qd[k];
        Ek += qd[i] * acc;
    }
    energy[0] = 0.5 * Ek;
    energy[1] = Vg;
    energy[2] = 0.5 * Eel;
}

/* LU with partial pivoting of A (n x n, row-major, overwritten); 1 if a pivot is exactly 0 */
static int lu_factor(double *A, i64 n, i64 *piv) {
    for (i64 k = 0; k < n; k++) {
        i64 p = k;
        double best = fabs(A[k * n + k]);
        for (i64 i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > best) {
                best = fabs(A[i * n + k]);
                p = i;
            }
        piv[k] = p;
        if (A[p * n + k] == 0.0) return 1;
        if (p != k)
            for (i64 j = 0; j < n; j++) {
                double t = A[k * n + j];
                A[k * n + j] = A[p * n + j];
                A[p * n + j] = t;
            }
        double inv = 1.0 / A[k * n + k];
        for (i64 i = k + 1; i < n; i++) {
            double f = A[i * n + k] * inv;
            A[i * n + k] = f;
            if (f != 0.0)
                for (i64 j = k + 1; j < n; j++) A[i * n + j] -= f * A[k * n + j];
        }
    }
    return 0;
}

/* solve with the factors for nrhs right-hand sides B (n x nrhs, row-major, overwritten);
 * the factorisation swapped whole rows, so every swap applies to B before L */
static void lu_solve(const double *A, i64 n, const i64 *piv, double *B, i64 nrhs) {
    for (i64 k = 0; k < n; k++) {
        i64 p = piv[k];
        if (p != k)
            for (i64 j = 0; j < nrhs; j++) {
                double t = B[k * nrhs + j];
                B[k * nrhs + j] = B[p * nrhs + j];
                B[p * nrhs + j] = t;
            }
    }
    for (i64 k = 0; k < n; k++) {
        for (i64 i = k + 1; i < n; i++) {
            double f = A[i * n + k];
            if (f != 0.0)
                for (i64 j = 0; j < nrhs; j++) B[i * nrhs + j] -= f * B[k * nrhs + j];
        }
    }
    for (i64 k = n - 1; k >= 0; k--) {
        double inv = 1.0 / A[k * n + k];
        for (i64 j = 0; j < nrhs; j++) {
            double s = B[k * nrhs + j];
            for (i64 i = k + 1; i < n; i++) s -= A[k * n + i] * B[i * nrhs + j];
            B[k * nrhs + j] = s * inv;
        }
    }
}

/* one evaluation of the reduced equations: Reduced.evaluate */
typedef struct {
    i64 nz, nd, nf, npr, max_iter;
    const i64 *zi, *dep, *fr, *pr; /* z in q; dependent in q; free and prescribed in z */
    double tol, singular;
    /* state kept between evaluations (warm start and tangent predictor) */
    double *warm, *z_prev, *Gd_prev; /* n + 1, nz, nd x nz */
    i64 has_prev;
    /* inputs */
    const double *z, *zd, *zdd_p, *fext; /* nz, nz, npr, n */
    /* outputs */
    double *q, *qd, *G, *M, *h, *Q, *phi, *phi_q, *gamma, *energy, *acc, *Pd_inv;
    double residual;
    double *work; /* flexpkm_work_size doubles */
} reduced_t;

typedef struct {
    double *A, *B, *step, *g0, *f, *MG, *Ar, *b, *dz;
} red_ws;

static i64 red_layout(const model_t *m, const reduced_t *r, red_ws *w, double *ws) {
    i64 n = m->n, nd = r->nd, nz = r->nz, nf = r->nf, used = 0;
#define TAKE(f, size) (w->f = ws ? ws + used : NULL, used += (size))
    TAKE(A, nd * nd);
    TAKE(B, nd * (nz + nd));
    TAKE(step, nd);
    TAKE(g0, n);
    TAKE(f, n);
    TAKE(MG, n * nf);
    TAKE(Ar, nf * nf);
    TAKE(b, nf);
    TAKE(dz, nz);
#undef TAKE
    return used;
}

/* sizes the caller checks: the structures as this compiler lays them out, the work space */
i64 flexpkm_sizeof_model(void) { return (i64)sizeof(model_t); }
i64 flexpkm_sizeof_reduced(void) { return (i64)sizeof(reduced_t); }
i64 flexpkm_work_size(const model_t *m, const reduced_t *r) {
    geo_t g;
    red_ws w;
    return geo_layout(m, &g, NULL) + red_layout(m, r, &w, NULL);
}

static void layout(const model_t *m, const reduced_t *r, geo_t *g, red_ws *w) {
    red_layout(m, r, w, r->work + geo_layout(m, g, r->work));
}

/* Newton on the closures for the dependent coordinates of q (in place): PKMDynamics._closure.
 * 0 converged, 1 singular Jacobian, 2 no convergence (residual in r->residual). */
static int closure(const model_t *m, reduced_t *r, double *q, geo_t *g, red_ws *w) {
    const i64 n = m->n, nc = 3 * m->n_ch, nd = r->nd;
    i64 piv[MAXN];
    double last = INFINITY, res = NAN;
    for (i64 it = 0; it < r->max_iter; it++) {
        geometry(m, q, g, r->phi, r->phi_q);
        res = 0.0;
        for (i64 i = 0; i < nc; i++) {
            double a = fabs(r->phi[i]);
            if (isnan(a)) {
                res = NAN;
                break;
            }
            if (a > res) res = a;
        }
        r->residual = res;
        if (res < r->tol || (res < 1e-12 && res > 0.5 * last)) return 0;
        if (!isfinite(res)) break;
        for (i64 i = 0; i < nc; i++) {
            for (i64 k = 0; k < nd; k++) w->A[i * nd + k] = r->phi_q[i * n + r->dep[k]];
            w->step[i] = r->phi[i];
        }
        if (lu_factor(w->A, nd, piv)) return 1;
        lu_solve(w->A, nd, piv, w->step, 1);
        for (i64 k = 0; k < nd; k++) q[r->dep[k]] -= w->step[k];
        last = res;
    }
    return 2;
}

/* status codes of the entry points: 0 ok; 1 singular closure Jacobian; 2 the closure did not
 * converge; 3 singular configuration (|Pd^-1| > singular); 4 singular matrix */
int flexpkm_closure(const model_t *m, reduced_t *r) {
    geo_t g;
    red_ws w;
    layout(m, r, &g, &w);
    return closure(m, r, r->q, &g, &w);
}

int flexpkm_evaluate(const model_t *m, reduced_t *r, i64 accel, i64 bodies) {
    const i64 n = m->n, nc = 3 * m->n_ch, nz = r->nz, nd = r->nd, nf = r->nf, nr = nz + nd;
    geo_t g;
    red_ws w;
    layout(m, r, &g, &w);
    double *q = r->q;
    i64 piv[MAXN];
    memcpy(q, r->warm, sizeof(double) * (n + 1));
    for (i64 k = 0; k < nz; k++) q[r->zi[k]] = r->z[k];
    if (r->has_prev) { /* tangent predictor: the closure then converges in one evaluation */
        for (i64 k = 0; k < nz; k++) w.dz[k] = r->z[k] - r->z_prev[k];
        for (i64 i = 0; i < nd; i++) {
            double s = 0.0;
            for (i64 k = 0; k < nz; k++) s += r->Gd_prev[i * nz + k] * w.dz[k];
            q[r->dep[i]] += s;
        }
    }
    int st = closure(m, r, q, &g, &w);
    if (st) return st;
    memcpy(r->warm, q, sizeof(double) * (n + 1));
    /* velocity map: Pd [Gd, Pd^-1] = [-Pz, I] */
    for (i64 i = 0; i < nc; i++) {
        for (i64 k = 0; k < nd; k++) w.A[i * nd + k] = r->phi_q[i * n + r->dep[k]];
        for (i64 k = 0; k < nz; k++) w.B[i * nr + k] = r->phi_q[i * n + r->zi[k]];
        for (i64 k = 0; k < nd; k++) w.B[i * nr + nz + k] = i == k ? 1.0 : 0.0;
    }
    if (lu_factor(w.A, nd, piv)) return 4;
    lu_solve(w.A, nd, piv, w.B, nr);
    double big = 0.0;
    int finite = 1;
    for (i64 i = 0; i < nd * nr; i++)
        if (!isfinite(w.B[i])) finite = 0;
    for (i64 i = 0; i < nd; i++)
        for (i64 k = 0; k < nd; k++) {
            double v = w.B[i * nr + nz + k];
            r->Pd_inv[i * nd + k] = v;
            if (fabs(v) > big) big = fabs(v);
        }
    if (!finite || big > r->singular) return 3;
    memset(r->G, 0, sizeof(double) * n * nz);
    for (i64 k = 0; k < nz; k++) r->G[r->zi[k] * nz + k] = 1.0;
    for (i64 i = 0; i < nd; i++)
        for (i64 k = 0; k < nz; k++) {
            double v = -w.B[i * nr + k];
            r->G[r->dep[i] * nz + k] = v;
            r->Gd_prev[i * nz + k] = v;
        }
    memcpy(r->z_prev, r->z, sizeof(double) * nz);
    r->has_prev = 1;
    for (i64 i = 0; i < n; i++) {
        double s = 0.0;
        for (i64 k = 0; k < nz; k++) s += r->G[i * nz + k] * r->zd[k];
        r->qd[i] = s;
    }
    r->qd[n] = 0.0;
    inertia(m, q, r->qd, &g, (int)bodies, r->M, r->h, r->Q, r->gamma, r->energy);
    if (!accel) return 0;
    /* f = Q + f_ext - h - M (g0 + G_p zdd_p),  (Gf^T M Gf) acc = Gf^T f */
    memset(w.g0, 0, sizeof(double) * n);
    for (i64 i = 0; i < nd; i++) {
        double s = 0.0;
        for (i64 k = 0; k < nd; k++) s += r->Pd_inv[i * nd + k] * r->gamma[k];
        w.g0[r->dep[i]] = s;
    }
    for (i64 k = 0; k < r->npr; k++) {
        i64 col = r->pr[k];
        for (i64 i = 0; i < n; i++) w.g0[i] += r->G[i * nz + col] * r->zdd_p[k];
    }
    for (i64 i = 0; i < n; i++) {
        double s = 0.0;
        for (i64 k = 0; k < n; k++) s += r->M[i * n + k] * w.g0[k];
        w.f[i] = r->Q[i] + r->fext[i] - r->h[i] - s;
    }
    for (i64 i = 0; i < n; i++)
        for (i64 a = 0; a < nf; a++) {
            double s = 0.0;
            for (i64 k = 0; k < n; k++) s += r->M[i * n + k] * r->G[k * nz + r->fr[a]];
            w.MG[i * nf + a] = s;
        }
    for (i64 a = 0; a < nf; a++) {
        for (i64 c = 0; c < nf; c++) {
            double s = 0.0;
            for (i64 i = 0; i < n; i++) s += r->G[i * nz + r->fr[a]] * w.MG[i * nf + c];
            w.Ar[a * nf + c] = s;
        }
        double s = 0.0;
        for (i64 i = 0; i < n; i++) s += r->G[i * nz + r->fr[a]] * w.f[i];
        w.b[a] = s;
    }
    if (lu_factor(w.Ar, nf, piv)) return 4;
    lu_solve(w.Ar, nf, piv, w.b, 1);
    memcpy(r->acc, w.b, sizeof(double) * nf);
    return 0;
}
"""

__all__ = ["SOURCE"]

/* test_frame.c - frames by successive rotations (model/frame.h) and the
 * vector algebra on expressions (sym/vec3.h): the 3-2-1 (yaw, pitch, roll)
 * and 3-1-3 (proper Euler) sequences against their closed-form direction
 * cosine matrices and the standard Euler-angle kinematic relations for the
 * body components of the angular velocity, at irregular states; and
 * Poisson's relation d(F.j)/dt = omega_F x F.j, which ties the DCM and the
 * angular velocity together for any chain. */
#include "../harness.h"
#include "model/frame.h"
#include "sym/vec3.h"

#include <math.h>
#include <stdlib.h>

enum { NQ = 3 };

typedef struct rig {
    lg_arena *a;
    lg_ex q[NQ], v[NQ];
    double *values;
} rig;

static void rig_init(rig *r)
{
    static const char *const qn[NQ] = {"a1", "a2", "a3"}, *const vn[NQ] = {"a1'", "a2'",
                                                                           "a3'"};
    r->a = lg_arena_new();
    for (int k = 0; k < NQ; k++) {
        r->q[k] = lg_sym(r->a, qn[k], LG_SYM_COORD, k);
        r->v[k] = lg_sym(r->a, vn[k], LG_SYM_VEL, k);
    }
    r->values = calloc(lg_sym_count(r->a) + 1, sizeof *r->values);
}

static void rig_set(rig *r, const double q[NQ], const double v[NQ])
{
    for (int k = 0; k < NQ; k++) {
        r->values[lg_sym_number(r->a, r->q[k])] = q[k];
        r->values[lg_sym_number(r->a, r->v[k])] = v[k];
    }
}

static void rig_free(rig *r)
{
    free(r->values);
    lg_arena_free(r->a);
}

static double ev(const rig *r, lg_ex e) { return lg_ex_eval(r->a, e, r->values); }

/* The chain N -> F1 -> F2 -> F3 turning about axes[0], axes[1], axes[2]
 * by the coordinates a1, a2, a3. */
static bool chain(rig *r, const int axes[3], lg_frame f[3])
{
    bool ok = true;
    for (int k = 0; k < 3; k++)
        ok = ok && lg_frame_rotate(r->a, k ? &f[k - 1] : NULL, axes[k], r->q[k], NQ, r->q,
                                   r->v, &f[k]);
    return ok;
}

static const double STATES[3][2][NQ] = {
    {{0.7321, -1.2093, 0.3089}, {0.4417, -2.1356, 1.7713}},
    {{-0.2718, 0.5772, -2.0317}, {-1.4142, 0.6931, -0.1234}},
    {{1.9045, 0.1618, 0.8415}, {3.0103, -0.4771, 2.2361}},
};

/* The DCM of f (R[i][j] = component i in N of unit vector j) against R,
 * and the body components omega . F.j against wb, both as projected from
 * N and as the frame's own recursion builds them (f->wb). */
static void check_frame(const rig *r, const lg_frame *f, double R[3][3], const double wb[3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) CHECK_NEAR(ev(r, f->axes[j][i]), R[i][j], 1e-14);
    for (int j = 0; j < 3; j++) {
        lg_ex wj = lg_vec3_dot(r->a, 3, f->w, f->axes[j]);
        CHECK_NEAR(ev(r, wj), wb[j], 1e-13);
        CHECK_NEAR(ev(r, f->wb[j]), wb[j], 1e-13);
    }
}

/* 3-2-1: yaw psi about z, pitch theta about the new y, roll phi about the
 * newest x; R = Rz(psi) Ry(theta) Rx(phi), and the body rates
 * p = phi' - psi' sin(theta), q = theta' cos(phi) + psi' cos(theta) sin(phi),
 * r = psi' cos(theta) cos(phi) - theta' sin(phi). */
TEST(yaw_pitch_roll)
{
    rig r;
    rig_init(&r);
    lg_frame f[3];
    CHECK(chain(&r, (const int[3]){2, 1, 0}, f));
    CHECK(!f[1].planar && f[0].planar);
    for (int s = 0; s < 3; s++) {
        rig_set(&r, STATES[s][0], STATES[s][1]);
        double ps = STATES[s][0][0], th = STATES[s][0][1], ph = STATES[s][0][2];
        double dps = STATES[s][1][0], dth = STATES[s][1][1], dph = STATES[s][1][2];
        double cps = cos(ps), sps = sin(ps), cth = cos(th), sth = sin(th), cph = cos(ph),
               sph = sin(ph);
        double R[3][3] = {
            {cth * cps, sph * sth * cps - cph * sps, cph * sth * cps + sph * sps},
            {cth * sps, sph * sth * sps + cph * cps, cph * sth * sps - sph * cps},
            {-sth, sph * cth, cph * cth},
        };
        double wb[3] = {dph - dps * sth, dth * cph + dps * cth * sph,
                        dps * cth * cph - dth * sph};
        check_frame(&r, &f[2], R, wb);
    }
    rig_free(&r);
}

/* 3-1-3: phi about z, theta about the new x, psi about the newest z;
 * R = Rz(phi) Rx(theta) Rz(psi), and the body rates
 * w1 = phi' sin(theta) sin(psi) + theta' cos(psi),
 * w2 = phi' sin(theta) cos(psi) - theta' sin(psi), w3 = phi' cos(theta) + psi'. */
TEST(proper_euler_313)
{
    rig r;
    rig_init(&r);
    lg_frame f[3];
    CHECK(chain(&r, (const int[3]){2, 0, 2}, f));
    for (int s = 0; s < 3; s++) {
        rig_set(&r, STATES[s][0], STATES[s][1]);
        double ph = STATES[s][0][0], th = STATES[s][0][1], ps = STATES[s][0][2];
        double dph = STATES[s][1][0], dth = STATES[s][1][1], dps = STATES[s][1][2];
        double cph = cos(ph), sph = sin(ph), cth = cos(th), sth = sin(th), cps = cos(ps),
               sps = sin(ps);
        double R[3][3] = {
            {cph * cps - sph * cth * sps, -cph * sps - sph * cth * cps, sph * sth},
            {sph * cps + cph * cth * sps, -sph * sps + cph * cth * cps, -cph * sth},
            {sth * sps, sth * cps, cth},
        };
        double wb[3] = {dph * sth * sps + dth * cps, dph * sth * cps - dth * sps,
                        dph * cth + dps};
        check_frame(&r, &f[2], R, wb);
    }
    rig_free(&r);
}

/* Poisson: d(F.j)/dt (symbolic, lg_vec3_total_dt) = omega x F.j, for every
 * frame of a chain with all three axes (1-2-3, and 2-3-1). */
TEST(poisson_relation)
{
    static const int sequences[2][3] = {{0, 1, 2}, {1, 2, 0}};
    for (int q = 0; q < 2; q++) {
        rig r;
        rig_init(&r);
        lg_frame f[3];
        CHECK(chain(&r, sequences[q], f));
        for (int s = 0; s < 3; s++) {
            rig_set(&r, STATES[s][0], STATES[s][1]);
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3; j++) {
                    lg_ex d[3], c[3];
                    CHECK(lg_vec3_total_dt(r.a, 3, f[k].axes[j], NQ, r.q, r.v, d));
                    CHECK(lg_vec3_cross(r.a, f[k].w, f[k].axes[j], c));
                    for (int i = 0; i < 3; i++) CHECK_NEAR(ev(&r, d[i]), ev(&r, c[i]), 1e-13);
                }
        }
        rig_free(&r);
    }
}

/* N itself, the vector helpers on numbers, and a planar chain's z axis. */
TEST(inertial_and_helpers)
{
    rig r;
    rig_init(&r);
    lg_frame n, f[3];
    CHECK(lg_frame_inertial(r.a, &n));
    for (int i = 0; i < 3; i++) {
        CHECK(lg_ex_is_zero(r.a, n.w[i]));
        for (int j = 0; j < 3; j++)
            CHECK(i == j ? lg_ex_is_one(r.a, n.axes[j][i]) : lg_ex_is_zero(r.a, n.axes[j][i]));
    }
    CHECK(chain(&r, (const int[3]){2, 2, 2}, f));
    CHECK(f[2].planar);
    rig_set(&r, STATES[0][0], STATES[0][1]);
    CHECK_NEAR(ev(&r, f[2].w[2]), STATES[0][1][0] + STATES[0][1][1] + STATES[0][1][2], 1e-15);
    CHECK(lg_ex_is_one(r.a, f[2].axes[2][2]) && lg_ex_is_zero(r.a, f[2].w[0]));
    lg_ex u[3] = {lg_ex_int(r.a, 3), lg_ex_int(r.a, 4), lg_ex_int(r.a, 12)};
    CHECK_NEAR(ev(&r, lg_vec3_norm(r.a, 3, u)), 13.0, 0);
    CHECK_NEAR(ev(&r, lg_vec3_norm(r.a, 2, u)), 5.0, 0);
    CHECK_STR(lg_frame_axis_name(1), "y");
    CHECK(lg_frame_axis_of("z", 1) == 2 && lg_frame_axis_of("w", 1) == -1 &&
          lg_frame_axis_of("xy", 2) == -1);
    rig_free(&r);
}

/* check's line: name, parent, axis and angle of each frame. */
TEST(frame_list)
{
    rig r;
    rig_init(&r);
    lg_frame f[3];
    CHECK(chain(&r, (const int[3]){2, 0, 2}, f));
    char *names[3] = {"A", "B", "C"};
    for (int k = 0; k < 3; k++) {
        f[k].name = names[k];
        f[k].parent = k - 1;
    }
    lg_strbuf b;
    lg_strbuf_init(&b);
    lg_frame_write_list(f, 0, r.a, &b);
    CHECK_STR(lg_strbuf_cstr(&b), "");
    lg_frame_write_list(f, 3, r.a, &b);
    CHECK_STR(lg_strbuf_cstr(&b), "frames (3): A = rotate(N, z, a1), B = rotate(A, x, a2), "
                                  "C = rotate(B, z, a3)\n");
    lg_strbuf_free(&b);
    rig_free(&r);
}

int main(void)
{
    RUN(yaw_pitch_roll);
    RUN(proper_euler_313);
    RUN(poisson_relation);
    RUN(inertial_and_helpers);
    RUN(frame_list);
    return harness_summary();
}

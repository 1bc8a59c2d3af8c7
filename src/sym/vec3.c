/* vec3.c - vector algebra on expressions (vec3.h). */
#include "sym/vec3.h"

lg_ex lg_vec3_dot(lg_arena *a, int dim, const lg_ex *u, const lg_ex *v)
{
    lg_ex terms[3];
    for (int i = 0; i < dim; i++) terms[i] = lg_ex_mul(a, u[i], v[i]);
    for (int i = 0; i < dim; i++)
        if (terms[i] == LG_EX_NONE) return LG_EX_NONE;
    return lg_ex_sum(a, (size_t)dim, terms);
}

bool lg_vec3_cross(lg_arena *a, const lg_ex u[3], const lg_ex v[3], lg_ex out[3])
{
    bool ok = true;
    for (int i = 0; i < 3; i++) {
        int j = (i + 1) % 3, k = (i + 2) % 3;
        out[i] = lg_ex_sub(a, lg_ex_mul(a, u[j], v[k]), lg_ex_mul(a, u[k], v[j]));
        ok = ok && out[i] != LG_EX_NONE;
    }
    return ok;
}

lg_ex lg_vec3_norm(lg_arena *a, int dim, const lg_ex *u)
{
    return lg_ex_sqrt(a, lg_vec3_dot(a, dim, u, u));
}

bool lg_vec3_combine(lg_arena *a, int dim, lg_ex s, const lg_ex *u, lg_ex r, const lg_ex *v,
                     lg_ex *out)
{
    bool ok = true;
    for (int i = 0; i < dim; i++) {
        out[i] = lg_ex_add(a, lg_ex_mul(a, s, u[i]), lg_ex_mul(a, r, v[i]));
        ok = ok && out[i] != LG_EX_NONE;
    }
    return ok;
}

bool lg_vec3_total_dt(lg_arena *a, int dim, const lg_ex *u, size_t n, const lg_ex *coords,
                      const lg_ex *vels, lg_ex *out)
{
    bool ok = true;
    for (int i = 0; i < dim; i++) {
        out[i] = lg_ex_total_dt(a, u[i], n, coords, vels);
        ok = ok && out[i] != LG_EX_NONE;
    }
    return ok;
}

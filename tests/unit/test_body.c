/* test_body.c - the rules for a rigid body's mass and inertia
 * (model/body.h): positive mass; a positive semi-definite tensor, tested
 * by all principal minors (a tensor whose leading minors pass but another
 * does not must fail); the triangle inequality as a separate verdict; the
 * slender rod's zero axial moment allowed; rotated tensors (R D R^T with
 * D a physical diagonal) pass whatever the rotation. */
#include "../harness.h"
#include "model/body.h"

#include <math.h>
#include <string.h>

static lg_body_fault examine(double m, const double In[6], int n)
{
    char why[400];
    lg_body_fault f = lg_body_examine(m, In, n, why, sizeof why);
    CHECK(f == LG_BODY_SOUND || strlen(why) > 10);
    return f;
}

TEST(mass_must_be_positive)
{
    const double In[6] = {1, 1, 1, 0, 0, 0};
    CHECK(examine(1, In, 3) == LG_BODY_SOUND);
    CHECK(examine(0, In, 3) == LG_BODY_MASS);
    CHECK(examine(-2, In, 3) == LG_BODY_MASS);
    CHECK(examine(NAN, In, 3) == LG_BODY_MASS);
}

TEST(principal_minors_not_only_leading)
{
    /* leading minors 0, 0, 0 pass; the (2,3) minor 0*(-1) - 0 and the
     * diagonal -1 do not */
    const double leading_only[6] = {0, 0, -1, 0, 0, 0};
    CHECK(examine(1, leading_only, 3) == LG_BODY_INDEFINITE);
    const double big_product[6] = {1, 1, 1, 2, 0, 0}; /* 1*1 - 2^2 < 0 */
    CHECK(examine(1, big_product, 6) == LG_BODY_INDEFINITE);
    /* every diagonal and 2 x 2 minor positive (1 - 0.81), the determinant
     * 0.19 - 2 * 0.9 * 1.71 < 0 */
    const double det_negative[6] = {1, 1, 1, 0.9, 0.9, -0.9};
    CHECK(examine(1, det_negative, 6) == LG_BODY_INDEFINITE);
    const double det_positive[6] = {1, 1, 1, 0.3, 0.3, -0.3};
    CHECK(examine(1, det_positive, 6) == LG_BODY_SOUND);
    const double nonfinite[6] = {1, INFINITY, 1, 0, 0, 0};
    CHECK(examine(1, nonfinite, 3) == LG_BODY_NONFINITE);
}

TEST(slender_rod_and_triangle)
{
    const double rod[6] = {1.0 / 12, 1.0 / 12, 0, 0, 0, 0};
    CHECK(examine(1, rod, 3) == LG_BODY_SOUND);
    const double impossible[6] = {1, 1, 5, 0, 0, 0}; /* 1 + 1 < 5 */
    CHECK(examine(1, impossible, 3) == LG_BODY_NOT_PHYSICAL);
    const double disk[6] = {0.25, 0.25, 0.5, 0, 0, 0}; /* I1 + I2 = I3 exactly */
    CHECK(examine(1, disk, 3) == LG_BODY_SOUND);
    const double planar[6] = {0, 0, 0.3, 0, 0, 0};
    CHECK(examine(1, planar, 1) == LG_BODY_SOUND);
    const double planar_negative[6] = {0, 0, -0.3, 0, 0, 0};
    CHECK(examine(1, planar_negative, 1) == LG_BODY_INDEFINITE);
}

/* R D R^T for a rotation about an oblique axis: a physical box's tensor in
 * axes that are not principal is sound; with one moment made negative it
 * is not. */
TEST(rotated_tensors)
{
    const double axis[3] = {1 / sqrt(3.0), 1 / sqrt(3.0), 1 / sqrt(3.0)};
    for (int sign = 1; sign >= -1; sign -= 2) {
        const double D[3] = {2, 3, 4 * sign};
        double c = cos(0.7), s = sin(0.7), R[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double cross = 0;
                if (i != j) {
                    int k = 3 - i - j;
                    double eps = ((j - i + 3) % 3 == 1) ? -1 : 1;
                    cross = eps * axis[k];
                }
                R[i][j] = (i == j ? c : 0) + (1 - c) * axis[i] * axis[j] + s * cross;
            }
        double T[3][3] = {{0}};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++) T[i][j] += R[i][k] * D[k] * R[j][k];
        const double In[6] = {T[0][0], T[1][1], T[2][2], T[0][1], T[1][2], T[2][0]};
        CHECK(examine(1, In, 6) == (sign > 0 ? LG_BODY_SOUND : LG_BODY_INDEFINITE));
    }
}

int main(void)
{
    RUN(mass_must_be_positive);
    RUN(principal_minors_not_only_leading);
    RUN(slender_rod_and_triangle);
    RUN(rotated_tensors);
    return harness_summary();
}

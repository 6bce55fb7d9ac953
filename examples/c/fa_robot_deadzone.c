/* fa_robot_deadzone.c: the law of robot-deadzone translated from its jaxpr (docs/export.md). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fa_robot_deadzone.h"

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "-ffast-math or -ffinite-math-only would remove the NaN and divergence checks"
/* build this file without them (-fno-fast-math); the rest of a program may use them */
#endif

#ifdef FA_REAL_FLOAT
#define FA_M(fn) fn##f  /* the float form of a <math.h> function */
#else
#define FA_M(fn) fn
#endif
#define FA_C(x) ((fa_real)(x))  /* a constant, rounded once */
#define FA_T(x) ((fa_time)(x))  /* a constant of the time and the reference (double) */
#if defined(__GNUC__)  /* a rule system's function: its temporaries in a frame of its own */
#define FA_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define FA_NOINLINE __declspec(noinline)
#else
#define FA_NOINLINE
#endif

static inline fa_real fa_max(fa_real a, fa_real b) { return (a != a || a > b) ? a : b; }
static inline fa_real fa_min(fa_real a, fa_real b) { return (a != a || a < b) ? a : b; }
static inline fa_real fa_sign(fa_real a) { return a > 0 ? FA_C(1.0) : a < 0 ? FA_C(-1.0) : a; }

static const fa_real fa_robot_deadzone_k0[3] = {
    FA_C(0.0), FA_C(1.0), FA_C(2.0)
};

/* The parameter-only part of the law, computed once per parameter update (its results in params->derived). */
static void fa_robot_deadzone_prepare(fa_robot_deadzone_params *params)
{
    /* tracking.py:45 (filter_coefficients.<locals>.<listcomp>) */
    fa_real v1 = FA_C(1.0);  /* 4 integer_pow */
    /* tracking.py:45 (filter_coefficients) */
    /* v2: written into params->derived.c1 */
    params->derived.c1[0] = params->controller_lam[0];
    params->derived.c1[1] = v1;
    /* tracking.py:45 (filter_coefficients.<locals>.<listcomp>) */
    fa_real v3 = FA_C(1.0);  /* 11 integer_pow */
    /* tracking.py:45 (filter_coefficients) */
    /* v4: written into params->derived.c2 */
    params->derived.c2[0] = params->controller_lam[1];
    params->derived.c2[1] = v3;
    /* controllers/base.py:194 (ControllerMixin._theta_laws.<locals>.<genexpr>) */
    fa_real v9 = (-params->controller_sigma[0]);  /* 23 neg */
    fa_real v10 = (v9 * params->controller_gamma1[0]);  /* 26 mul */
    fa_real v11 = (-params->controller_sigma[1]);  /* 31 neg */
    fa_real v12 = (v11 * params->controller_gamma1[1]);  /* 34 mul */
    /* the constants of the step (params->derived) */
    /* with fuzzy.py:101 (uniform_partition) */
    for (int i0 = 0; i0 < 4; ++i0) {
        params->derived.c0[i0] = (FA_C(2.0) / (params->controller_approximators_1_basis_hi[i0] -
                params->controller_approximators_1_basis_lo[i0]));
    }
    /* with fuzzy.py:101 (uniform_partition) */
    for (int i0 = 0; i0 < 5; ++i0) {
        params->derived.c3[i0] = (FA_C(2.0) / (params->controller_approximators_0_basis_hi[i0] -
                params->controller_approximators_0_basis_lo[i0]));
    }
    params->derived.c4 = v10;
    params->derived.c5 = v12;
}

/* A rule system's evaluation, the jit call rules_81 of the jaxpr (fuzzy.py:329 (GridBasis.evaluate)), equation by
        equation: in0[4], in1[4], in2[4], in3[4] -> out0[27], out1[27], out2[27] (the call's operands and results, in
        order; a constant operand is folded into the body). */
FA_NOINLINE static void fa_robot_deadzone_rules_81(const fa_real *in0, const fa_real *in1, const fa_real *in2, const
        fa_real *in3, fa_real *out0, fa_real *out1, fa_real *out2)
{
    /* fuzzy.py:102 (uniform_partition) */
    fa_real v5[4];  /* 2 mul */
    /* with fuzzy.py:101 (uniform_partition) */
    for (int i0 = 0; i0 < 4; ++i0) {
        v5[i0] = ((fa_min(in1[i0], fa_max(in2[i0], in0[i0])) - in2[i0]) * in3[i0]);
    }
    fa_real v6[12];  /* 4 sub */
    for (int i0 = 0; i0 < 4; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v6[i0 * 3 + i1] = (v5[i0] - fa_robot_deadzone_k0[i1]);
        }
    }
    fa_real v10[12];  /* 7 max */
    for (int i0 = 0; i0 < 12; ++i0) {
        v10[i0] = fa_max(FA_C(0.0), (FA_C(1.0) - FA_M(fabs)(v6[i0])));
    }
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_12[3];  /* 21 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_12[i0] = (v10[0] * v10[i0 + 3]);
    }
    fa_real strength_13[9];  /* 24 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_13[i0 * 3 + i1] = (strength_12[i0] * v10[i1 + 6]);
        }
    }
    /* strength_14: written into out0 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out0[i0 * 3 + i1] = (strength_13[i0] * v10[i1 + 9]);
        }
    }
    fa_real strength_16[3];  /* 35 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_16[i0] = (v10[1] * v10[i0 + 3]);
    }
    fa_real strength_17[9];  /* 38 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_17[i0 * 3 + i1] = (strength_16[i0] * v10[i1 + 6]);
        }
    }
    /* strength_18: written into out1 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out1[i0 * 3 + i1] = (strength_17[i0] * v10[i1 + 9]);
        }
    }
    fa_real strength_20[3];  /* 49 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_20[i0] = (v10[2] * v10[i0 + 3]);
    }
    fa_real strength_21[9];  /* 52 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_21[i0 * 3 + i1] = (strength_20[i0] * v10[i1 + 6]);
        }
    }
    /* strength_22: written into out2 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out2[i0 * 3 + i1] = (strength_21[i0] * v10[i1 + 9]);
        }
    }
}

/* A rule system's evaluation, the jit call rules_243 of the jaxpr (fuzzy.py:329 (GridBasis.evaluate)), equation by
        equation: in0[5], in1[5], in2[5], in3[5] -> out0[27], out1[27], out2[27], out3[27], out4[27], out5[27],
        out6[27], out7[27], out8[27] (the call's operands and results, in order; a constant operand is folded into the
        body). */
FA_NOINLINE static void fa_robot_deadzone_rules_243(const fa_real *in0, const fa_real *in1, const fa_real *in2, const
        fa_real *in3, fa_real *out0, fa_real *out1, fa_real *out2, fa_real *out3, fa_real *out4, fa_real *out5,
        fa_real *out6, fa_real *out7, fa_real *out8)
{
    /* fuzzy.py:102 (uniform_partition) */
    fa_real v5[5];  /* 2 mul */
    /* with fuzzy.py:101 (uniform_partition) */
    for (int i0 = 0; i0 < 5; ++i0) {
        v5[i0] = ((fa_min(in1[i0], fa_max(in2[i0], in0[i0])) - in2[i0]) * in3[i0]);
    }
    fa_real v6[15];  /* 4 sub */
    for (int i0 = 0; i0 < 5; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v6[i0 * 3 + i1] = (v5[i0] - fa_robot_deadzone_k0[i1]);
        }
    }
    fa_real v10[15];  /* 7 max */
    for (int i0 = 0; i0 < 15; ++i0) {
        v10[i0] = fa_max(FA_C(0.0), (FA_C(1.0) - FA_M(fabs)(v6[i0])));
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_11 = (v10[0] * v10[3]);  /* 22 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_13[3];  /* 26 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_13[i0] = (strength_11 * v10[i0 + 6]);
    }
    fa_real strength_14[9];  /* 29 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_14[i0 * 3 + i1] = (strength_13[i0] * v10[i1 + 9]);
        }
    }
    /* strength_15: written into out0 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out0[i0 * 3 + i1] = (strength_14[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_16 = (v10[0] * v10[4]);  /* 39 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_18[3];  /* 43 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_18[i0] = (strength_16 * v10[i0 + 6]);
    }
    fa_real strength_19[9];  /* 46 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_19[i0 * 3 + i1] = (strength_18[i0] * v10[i1 + 9]);
        }
    }
    /* strength_20: written into out1 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out1[i0 * 3 + i1] = (strength_19[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_21 = (v10[0] * v10[5]);  /* 56 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_23[3];  /* 60 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_23[i0] = (strength_21 * v10[i0 + 6]);
    }
    fa_real strength_24[9];  /* 63 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_24[i0 * 3 + i1] = (strength_23[i0] * v10[i1 + 9]);
        }
    }
    /* strength_25: written into out2 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out2[i0 * 3 + i1] = (strength_24[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_26 = (v10[1] * v10[3]);  /* 73 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_28[3];  /* 77 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_28[i0] = (strength_26 * v10[i0 + 6]);
    }
    fa_real strength_29[9];  /* 80 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_29[i0 * 3 + i1] = (strength_28[i0] * v10[i1 + 9]);
        }
    }
    /* strength_30: written into out3 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out3[i0 * 3 + i1] = (strength_29[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_31 = (v10[1] * v10[4]);  /* 90 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_33[3];  /* 94 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_33[i0] = (strength_31 * v10[i0 + 6]);
    }
    fa_real strength_34[9];  /* 97 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_34[i0 * 3 + i1] = (strength_33[i0] * v10[i1 + 9]);
        }
    }
    /* strength_35: written into out4 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out4[i0 * 3 + i1] = (strength_34[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_36 = (v10[1] * v10[5]);  /* 107 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_38[3];  /* 111 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_38[i0] = (strength_36 * v10[i0 + 6]);
    }
    fa_real strength_39[9];  /* 114 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_39[i0 * 3 + i1] = (strength_38[i0] * v10[i1 + 9]);
        }
    }
    /* strength_40: written into out5 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out5[i0 * 3 + i1] = (strength_39[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_41 = (v10[2] * v10[3]);  /* 124 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_43[3];  /* 128 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_43[i0] = (strength_41 * v10[i0 + 6]);
    }
    fa_real strength_44[9];  /* 131 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_44[i0 * 3 + i1] = (strength_43[i0] * v10[i1 + 9]);
        }
    }
    /* strength_45: written into out6 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out6[i0 * 3 + i1] = (strength_44[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_46 = (v10[2] * v10[4]);  /* 141 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_48[3];  /* 145 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_48[i0] = (strength_46 * v10[i0 + 6]);
    }
    fa_real strength_49[9];  /* 148 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_49[i0 * 3 + i1] = (strength_48[i0] * v10[i1 + 9]);
        }
    }
    /* strength_50: written into out7 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out7[i0 * 3 + i1] = (strength_49[i0] * v10[i1 + 12]);
        }
    }
    /* fuzzy.py:307 (GridBasis.strengths_by_chunk) */
    fa_real strength_51 = (v10[2] * v10[5]);  /* 158 mul */
    /* fuzzy.py:309 (GridBasis.strengths_by_chunk) */
    fa_real strength_53[3];  /* 162 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        strength_53[i0] = (strength_51 * v10[i0 + 6]);
    }
    fa_real strength_54[9];  /* 165 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            strength_54[i0 * 3 + i1] = (strength_53[i0] * v10[i1 + 9]);
        }
    }
    /* strength_55: written into out8 */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            out8[i0 * 3 + i1] = (strength_54[i0] * v10[i1 + 12]);
        }
    }
}

/* One sample of the law, input [x, xd], output [v, verdict] and the new state: the jaxpr of
   fuzzadapt.online.law.law_function, equation by equation (the numbers are the equations' places in
   it, nested calls as outer.inner; the comments above the code name the source lines); each rule
   system's evaluation is a call of its function above. */
static void fa_robot_deadzone_law(const fa_robot_deadzone_params *params, const fa_robot_deadzone_state *state, const
        fa_real *inp, fa_real *out, fa_robot_deadzone_state *next)
{
    (void)params;
    (void)state;
    (void)inp;
    (void)out;
    (void)next;
    /* controllers/base.py:143 (ControllerMixin.filtered_error) */
    fa_real v2[4];  /* 2 sub */
    for (int i0 = 0; i0 < 4; ++i0) {
        v2[i0] = (inp[i0 + 4] - inp[i0]);
    }
    /* tracking.py:63 (filtered_error) */
    fa_real v3 = FA_C(0.0);  /* 4 dot_general */
    for (int i0 = 0; i0 < 2; ++i0) {
        v3 += params->derived.c1[i0] * v2[i0];
    }
    fa_real v4 = FA_C(0.0);  /* 6 dot_general */
    for (int i0 = 0; i0 < 2; ++i0) {
        v4 += params->derived.c2[i0] * v2[i0 + 2];
    }
    /* tracking.py:64 (filtered_error) */
    fa_real v5[2];  /* 7 stack */
    v5[0] = v3;
    v5[1] = v4;
    /* nussbaum.py:30 (_n3) */
    fa_real v6 = (FA_C(1.5707963267948966) * state->zeta);  /* 8 mul */
    fa_real v7 = FA_M(cos)(v6);  /* 9 cos */
    fa_real v8 = (state->zeta * state->zeta);  /* 10 integer_pow */
    fa_real v9 = FA_M(exp)(v8);  /* 11 exp */
    fa_real v10 = (v7 * v9);  /* 12 mul */
    /* controllers/base.py:243 (SearchedDirection.searched) */
    fa_real gain_11 = (-v10);  /* 13 neg */
    /* controllers/robust.py:46 (RobustTerm.__call__) */
    fa_real v13[2];  /* 15 sign */
    for (int i0 = 0; i0 < 2; ++i0) {
        v13[i0] = fa_sign(v5[i0]);
    }
    /* controllers/approximator.py:71 (FuzzyApproximator._inputs) */
    fa_real v14[4];  /* 24 stack */
    v14[0] = inp[0];
    v14[1] = inp[1];
    v14[2] = inp[2];
    v14[3] = inp[3];
    /* fuzzy.py:329 (GridBasis.evaluate) */
    fa_real psi_15[27];  /* 25 rules_81 */
    fa_real psi_16[27];  /* 25 rules_81 */
    fa_real psi_17[27];  /* 25 rules_81 */
    fa_robot_deadzone_rules_81(v14, params->controller_approximators_1_basis_hi,
            params->controller_approximators_1_basis_lo, params->derived.c0, psi_15, psi_16, psi_17);
    /* controllers/approximator.py:121 (BasisValue.dot) */
    fa_real v23 = FA_C(0.0);  /* 31 reduce_sum */
    for (int i0 = 0; i0 < 27; ++i0) {
        v23 = v23 + (((state->theta_1_chunks_0[i0] * psi_15[i0]) + (state->theta_1_chunks_1[i0] * psi_16[i0])) +
                (state->theta_1_chunks_2[i0] * psi_17[i0]));
    }
    /* controllers/laws.py:42 (sequential_control) */
    fa_real b_24 = (state->k0[1] * v13[1]);  /* 36 mul */
    fa_real b_25 = (v23 + b_24);  /* 37 add */
    fa_real b_26 = (params->controller_k1[1] * v5[1]);  /* 40 mul */
    fa_real b_27 = (b_25 + b_26);  /* 41 add */
    /* controllers/laws.py:43 (sequential_control) */
    fa_real v_28 = (gain_11 * b_27);  /* 44 mul */
    /* controllers/approximator.py:71 (FuzzyApproximator._inputs) */
    fa_real v29[5];  /* 53 stack */
    v29[0] = inp[0];
    v29[1] = inp[1];
    v29[2] = inp[2];
    v29[3] = inp[3];
    v29[4] = v_28;
    /* fuzzy.py:329 (GridBasis.evaluate) */
    fa_real psi_30[27];  /* 54 rules_243 */
    fa_real psi_31[27];  /* 54 rules_243 */
    fa_real psi_32[27];  /* 54 rules_243 */
    fa_real psi_33[27];  /* 54 rules_243 */
    fa_real psi_34[27];  /* 54 rules_243 */
    fa_real psi_35[27];  /* 54 rules_243 */
    fa_real psi_36[27];  /* 54 rules_243 */
    fa_real psi_37[27];  /* 54 rules_243 */
    fa_real psi_38[27];  /* 54 rules_243 */
    fa_robot_deadzone_rules_243(v29, params->controller_approximators_0_basis_hi,
            params->controller_approximators_0_basis_lo, params->derived.c3, psi_30, psi_31, psi_32, psi_33, psi_34,
            psi_35, psi_36, psi_37, psi_38);
    /* controllers/approximator.py:121 (BasisValue.dot) */
    fa_real v56 = FA_C(0.0);  /* 72 reduce_sum */
    for (int i0 = 0; i0 < 27; ++i0) {
        v56 = v56 + (((((((((state->theta_0_chunks_0[i0] * psi_30[i0]) + (state->theta_0_chunks_1[i0] * psi_31[i0])) +
                (state->theta_0_chunks_2[i0] * psi_32[i0])) + (state->theta_0_chunks_3[i0] * psi_33[i0])) +
                (state->theta_0_chunks_4[i0] * psi_34[i0])) + (state->theta_0_chunks_5[i0] * psi_35[i0])) +
                (state->theta_0_chunks_6[i0] * psi_36[i0])) + (state->theta_0_chunks_7[i0] * psi_37[i0])) +
                (state->theta_0_chunks_8[i0] * psi_38[i0]));
    }
    /* controllers/laws.py:42 (sequential_control) */
    fa_real b_57 = (state->k0[0] * v13[0]);  /* 77 mul */
    fa_real b_58 = (v56 + b_57);  /* 78 add */
    fa_real b_59 = (params->controller_k1[0] * v5[0]);  /* 81 mul */
    fa_real b_60 = (b_58 + b_59);  /* 82 add */
    /* controllers/laws.py:43 (sequential_control) */
    fa_real v_61 = (gain_11 * b_60);  /* 85 mul */
    /* controllers/laws.py:46 (sequential_control) */
    fa_real v62[2];  /* 86 stack */
    v62[0] = v_61;
    v62[1] = v_28;
    fa_real v63[2];  /* 87 stack */
    v63[0] = b_60;
    v63[1] = b_27;
    /* controllers/modifications.py:278 (Modifications.active) */
    fa_real on_65[2];  /* 88 abs */
    for (int i0 = 0; i0 < 2; ++i0) {
        on_65[i0] = FA_M(fabs)(v5[i0]);
    }
    fa_real on_68[2];  /* 90 convert_element_type */
    for (int i0 = 0; i0 < 2; ++i0) {
        on_68[i0] = ((fa_real)((uint8_t)(on_65[i0] > params->controller_modifications_deadzone[i0])));
    }
    /* controllers/base.py:194 (ControllerMixin._theta_laws.<locals>.<genexpr>) */
    fa_real v69 = FA_M(fabs)(v5[0]);  /* 93 abs */
    fa_real v70 = (params->derived.c4 * v69);  /* 94 mul */
    fa_real v71 = (params->controller_gamma1[0] * v5[0]);  /* 97 mul */
    fa_real v108 = FA_M(fabs)(v5[1]);  /* 138 abs */
    fa_real v109 = (params->derived.c5 * v108);  /* 139 mul */
    fa_real v110 = (params->controller_gamma1[1] * v5[1]);  /* 142 mul */
    /* controllers/search.py:152 (NussbaumSearch.rate) */
    fa_real v132 = FA_C(0.0);  /* 171 reduce_sum */
    for (int i0 = 0; i0 < 2; ++i0) {
        v132 = v132 + (((on_68[i0] * ((fa_real)((uint8_t)(on_65[i0] >
                params->controller_modifications_zeta_deadzone)))) * v63[i0]) * v5[i0]);
    }
    fa_real v133 = (params->controller_modifications_zeta_gain * v132);  /* 172 mul */
    fa_real v134 = (params->controller_modifications_leak_zeta * state->zeta);  /* 173 mul */
    fa_real v135 = (v133 - v134);  /* 174 sub */
    /* controllers/update.py:67 (_euler.<locals>.one.<locals>.<lambda>) */
    /* v138: written into next->k0 */
    /* with controllers/base.py:187 (ControllerMixin.sequential) */
    for (int i0 = 0; i0 < 2; ++i0) {
        next->k0[i0] = (state->k0[i0] + (params->dt * (((on_68[i0] * params->controller_gamma0[i0]) * on_65[i0]) -
                (params->controller_modifications_leak_k0[i0] * state->k0[i0]))));
    }
    /* v141: written into next->theta_0_chunks_0 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_0[i0] = (state->theta_0_chunks_0[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_0[i0]) + (v71 * psi_30[i0])))));
    }
    /* v144: written into next->theta_0_chunks_1 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_1[i0] = (state->theta_0_chunks_1[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_1[i0]) + (v71 * psi_31[i0])))));
    }
    /* v147: written into next->theta_0_chunks_2 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_2[i0] = (state->theta_0_chunks_2[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_2[i0]) + (v71 * psi_32[i0])))));
    }
    /* v150: written into next->theta_0_chunks_3 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_3[i0] = (state->theta_0_chunks_3[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_3[i0]) + (v71 * psi_33[i0])))));
    }
    /* v153: written into next->theta_0_chunks_4 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_4[i0] = (state->theta_0_chunks_4[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_4[i0]) + (v71 * psi_34[i0])))));
    }
    /* v156: written into next->theta_0_chunks_5 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_5[i0] = (state->theta_0_chunks_5[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_5[i0]) + (v71 * psi_35[i0])))));
    }
    /* v159: written into next->theta_0_chunks_6 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_6[i0] = (state->theta_0_chunks_6[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_6[i0]) + (v71 * psi_36[i0])))));
    }
    /* v162: written into next->theta_0_chunks_7 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_7[i0] = (state->theta_0_chunks_7[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_7[i0]) + (v71 * psi_37[i0])))));
    }
    /* v165: written into next->theta_0_chunks_8 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_0_chunks_8[i0] = (state->theta_0_chunks_8[i0] + (params->dt * (on_68[0] * ((v70 *
                state->theta_0_chunks_8[i0]) + (v71 * psi_38[i0])))));
    }
    /* v168: written into next->theta_1_chunks_0 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_1_chunks_0[i0] = (state->theta_1_chunks_0[i0] + (params->dt * (on_68[1] * ((v109 *
                state->theta_1_chunks_0[i0]) + (v110 * psi_15[i0])))));
    }
    /* v171: written into next->theta_1_chunks_1 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_1_chunks_1[i0] = (state->theta_1_chunks_1[i0] + (params->dt * (on_68[1] * ((v109 *
                state->theta_1_chunks_1[i0]) + (v110 * psi_16[i0])))));
    }
    /* v174: written into next->theta_1_chunks_2 */
    /* with controllers/approximator.py:130 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next->theta_1_chunks_2[i0] = (state->theta_1_chunks_2[i0] + (params->dt * (on_68[1] * ((v109 *
                state->theta_1_chunks_2[i0]) + (v110 * psi_17[i0])))));
    }
    fa_real v175 = (params->dt * v135);  /* 201 mul */
    fa_real v176 = (state->zeta + v175);  /* 202 add */
    /* simulation/divergence.py:92 (_within) */
    uint8_t v177 = (isfinite(state->zeta) != 0);  /* 204 is_finite */
    fa_real v178 = FA_M(fabs)(state->zeta);  /* 205 abs */
    uint8_t v179 = (v178 <= params->limits_zeta);  /* 206 le */
    uint8_t v180 = (v177 & v179);  /* 207 and */
    /* simulation/divergence.py:126 (_first) */
    uint8_t bad_181 = (!v180);  /* 208 not */
    /* simulation/divergence.py:127 (_first) */
    int64_t j_182 = 0;  /* 209 argmax */
    uint8_t best183 = bad_181;
    int64_t at184 = 0;
    if (bad_181 > best183) { best183 = bad_181; at184 = 0; }
    j_182 = at184;
    /* simulation/divergence.py:128 (_first) */
    /* simulation/divergence.py:129 (_first) */
    uint8_t verdict_188 = 0;  /* 215 reduce_or */
    verdict_188 = (verdict_188 | bad_181);
    /* simulation/divergence.py:157 (first_of.<locals>.<genexpr>) */
    int64_t v189 = (verdict_188 ? 3 : 0);  /* 216.0 select_n */
    int64_t v190 = 0;  /* 217.0 select_n */
    int64_t v191 = (verdict_188 ? j_182 : 0);  /* 218.0 select_n */
    fa_real v192 = (verdict_188 ? state->zeta : FA_C(NAN));  /* 219.0 select_n */
    uint8_t v193 = 1;  /* 220.0 select_n */
    /* simulation/divergence.py:126 (_first) */
    uint8_t bad_199[2];  /* 226 not */
    /* with simulation/divergence.py:92 (_within) */
    for (int i0 = 0; i0 < 2; ++i0) {
        bad_199[i0] = ((uint8_t)(!((uint8_t)(((uint8_t)(isfinite(v62[i0]) != 0)) & ((uint8_t)(FA_M(fabs)(v62[i0]) <=
                params->limits_control))))));
    }
    /* simulation/divergence.py:127 (_first) */
    int64_t j_200 = 0;  /* 227 argmax */
    uint8_t best201 = bad_199[0];
    int64_t at202 = 0;
    for (int i0 = 0; i0 < 2; ++i0) {
        if (bad_199[i0] > best201) { best201 = bad_199[i0]; at202 = i0; }
    }
    j_200 = at202;
    /* simulation/divergence.py:128 (_first) */
    uint8_t failed_203 = (j_200 < 0);  /* 228 lt */
    int64_t failed_204 = (j_200 + 2);  /* 229 add */
    int64_t failed_205 = (failed_203 ? failed_204 : j_200);  /* 230 select_n */
    int64_t s206 = failed_205 < 0 ? 0 : failed_205 > 1 ? 1 : (int64_t)failed_205;
    /* simulation/divergence.py:129 (_first) */
    uint8_t verdict_207 = 0;  /* 233 reduce_or */
    for (int i0 = 0; i0 < 2; ++i0) {
        verdict_207 = (verdict_207 | bad_199[i0]);
    }
    /* simulation/divergence.py:157 (first_of.<locals>.<genexpr>) */
    int64_t v208 = (verdict_207 ? 2 : v189);  /* 234.0 select_n */
    int64_t v209 = (verdict_207 ? 0 : v190);  /* 235.0 select_n */
    int64_t v210 = (verdict_207 ? j_200 : v191);  /* 236.0 select_n */
    fa_real v211 = (verdict_207 ? v62[s206] : v192);  /* 237.0 select_n */
    uint8_t v212 = (verdict_207 ? 0 : v193);  /* 238.0 select_n */
    /* simulation/divergence.py:126 (_first) */
    uint8_t bad_218[4];  /* 244 not */
    /* with simulation/divergence.py:92 (_within) */
    for (int i0 = 0; i0 < 4; ++i0) {
        bad_218[i0] = ((uint8_t)(!((uint8_t)(((uint8_t)(isfinite(inp[i0]) != 0)) & ((uint8_t)(FA_M(fabs)(inp[i0]) <=
                params->limits_state))))));
    }
    /* simulation/divergence.py:127 (_first) */
    int64_t j_219 = 0;  /* 245 argmax */
    uint8_t best220 = bad_218[0];
    int64_t at221 = 0;
    for (int i0 = 0; i0 < 4; ++i0) {
        if (bad_218[i0] > best220) { best220 = bad_218[i0]; at221 = i0; }
    }
    j_219 = at221;
    /* simulation/divergence.py:128 (_first) */
    uint8_t failed_222 = (j_219 < 0);  /* 246 lt */
    int64_t failed_223 = (j_219 + 4);  /* 247 add */
    int64_t failed_224 = (failed_222 ? failed_223 : j_219);  /* 248 select_n */
    int64_t s225 = failed_224 < 0 ? 0 : failed_224 > 3 ? 3 : (int64_t)failed_224;
    /* simulation/divergence.py:129 (_first) */
    uint8_t verdict_226 = 0;  /* 251 reduce_or */
    for (int i0 = 0; i0 < 4; ++i0) {
        verdict_226 = (verdict_226 | bad_218[i0]);
    }
    /* simulation/divergence.py:157 (first_of.<locals>.<genexpr>) */
    int64_t v227 = (verdict_226 ? 1 : v208);  /* 252.0 select_n */
    int64_t v228 = (verdict_226 ? 0 : v209);  /* 253.0 select_n */
    int64_t v229 = (verdict_226 ? j_219 : v210);  /* 254.0 select_n */
    fa_real v230 = (verdict_226 ? inp[s225] : v211);  /* 255.0 select_n */
    uint8_t v231 = (verdict_226 ? 0 : v212);  /* 256.0 select_n */
    /* simulation/divergence.py:99 (_leaves_finite) */
    int64_t acc232 = (~0);  /* 260 reduce_and (of is_finite of the concatenation, part by part) */
    for (int i0 = 0; i0 < 2; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->k0[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_0[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_1[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_2[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_3[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_4[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_5[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_6[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_7[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_0_chunks_8[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_1_chunks_0[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_1_chunks_1[i0]) != 0))));
    }
    for (int i0 = 0; i0 < 27; ++i0) {
        acc232 = (acc232 & ((int64_t)((uint8_t)(isfinite(next->theta_1_chunks_2[i0]) != 0))));
    }
    uint8_t v246 = (isfinite(v176) != 0);  /* 260 reduce_and (of is_finite of the concatenation, part by part) */
    acc232 = (acc232 & ((int64_t)v246));
    uint8_t v247 = (acc232 != 0);  /* 260 reduce_and (of is_finite of the concatenation, part by part) */
    /* simulation/divergence.py:157 (first_of.<locals>.<genexpr>) */
    int64_t v248 = (v247 ? 0 : 4);  /* 261.0 select_n */
    int64_t v249 = 0;  /* 262.0 select_n */
    fa_real v250 = FA_C(NAN);  /* 264.0 select_n */
    uint8_t v251 = 1;  /* 265.0 select_n */
    /* simulation/divergence.py:74 (Verdict.ok) */
    uint8_t v252 = (v227 == 0);  /* 271 eq */
    /* simulation/divergence.py:156 (first_of) */
    uint8_t use_first_253 = (!v252);  /* 272 not */
    /* simulation/divergence.py:157 (first_of.<locals>.<genexpr>) */
    int64_t v254 = (use_first_253 ? v227 : v248);  /* 273.0 select_n */
    int64_t v255 = (use_first_253 ? v228 : v249);  /* 274.0 select_n */
    int64_t v256 = (use_first_253 ? v229 : v249);  /* 275.1 select_n */
    fa_real v257 = (use_first_253 ? v230 : v250);  /* 276.0 select_n */
    uint8_t v258 = (use_first_253 ? v231 : v251);  /* 277.0 select_n */
    /* online/law.py:135 (law_function.<locals>.law.<locals>.<listcomp>) */
    fa_real flat_259 = ((fa_real)v254);  /* 278 convert_element_type */
    fa_real flat_260 = ((fa_real)v255);  /* 279 convert_element_type */
    fa_real flat_261 = ((fa_real)v256);  /* 280 convert_element_type */
    fa_real flat_262 = ((fa_real)v258);  /* 281 convert_element_type */
    /* online/law.py:135 (law_function.<locals>.law) */
    fa_real flat_263[5];  /* 282 stack */
    flat_263[0] = flat_259;
    flat_263[1] = flat_260;
    flat_263[2] = flat_261;
    flat_263[3] = v257;
    flat_263[4] = flat_262;
    /* online/law.py:136 (law_function.<locals>.law) */
    /* v264: written into out */
    for (int i0 = 0; i0 < 2; ++i0) {
        out[i0] = v62[i0];
    }
    for (int i0 = 0; i0 < 5; ++i0) {
        out[i0 + 2] = flat_263[i0];
    }
    /* the results */
    next->zeta = v176;
}

/* The desired state xd(t): the reference and its derivatives (fuzzadapt.reference.desired_at), in double. */
static void fa_robot_deadzone_desired_law(const fa_robot_deadzone_params *params, const fa_time *inp, fa_time *xd)
{
    (void)params;
    (void)inp;
    (void)xd;
    /* reference.py:33 (Sinusoid.__call__) */
    fa_time v3[2];  /* 2 add */
    for (int i0 = 0; i0 < 2; ++i0) {
        v3[i0] = ((params->reference_omega[i0] * inp[0]) + params->reference_phase[i0]);
    }
    fa_time v5[2];  /* 3 sin */
    for (int i0 = 0; i0 < 2; ++i0) {
        v5[i0] = sin(v3[i0]);
    }
    /* reference.py:69 (derivatives) */
    fa_time v15[6];  /* 33 stack */
    /* with reference.py:33 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0] = (params->reference_offset[i0] + (params->reference_amplitude[i0] * v5[i0]));
    }
    /* with reference.py:33 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0 + 2] = (params->reference_amplitude[i0] * (params->reference_omega[i0] * cos(v3[i0])));
    }
    /* with reference.py:33 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0 + 4] = (params->reference_amplitude[i0] * (params->reference_omega[i0] * (-(params->reference_omega[i0]
                * v5[i0]))));
    }
    /* reference.py:75 (desired_state) */
    /* xd_16: written into xd */
    for (int i0 = 0; i0 < 2; ++i0) {
        xd[i0] = v15[i0 * 2];
    }
    for (int i0 = 0; i0 < 2; ++i0) {
        xd[i0 + 2] = v15[i0 * 2 + 1];
    }
    /* the result */
}

const char *fa_robot_deadzone_params_check(const fa_robot_deadzone_params *params)
{
    const char *why = NULL;
    int i;
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_lam[i]) && params->controller_lam[i] > FA_C(0.0)))
            why = "controller.lam: every entry must be finite and > 0 (the filtered error's and the robust term's "
                    "gains, eqs. (9), (38))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_k1[i]) && params->controller_k1[i] > FA_C(0.0)))
            why = "controller.k1: every entry must be finite and > 0 (the filtered error's and the robust term's "
                    "gains, eqs. (9), (38))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_gamma1[i]) && params->controller_gamma1[i] > FA_C(0.0)))
            why = "controller.gamma1: every entry must be finite and > 0 (an adaptation gain, eqs. (40), (41), "
                    "(65)-(68))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_gamma0[i]) && params->controller_gamma0[i] > FA_C(0.0)))
            why = "controller.gamma0: every entry must be finite and > 0 (an adaptation gain, eqs. (40), (41), "
                    "(65)-(68))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_sigma[i]) && params->controller_sigma[i] >= FA_C(0.0)))
            why = "controller.sigma: every entry must be finite and >= 0 (a leakage of the adaptive laws, eqs. (40), "
                    "(66))";
    for (i = 0; why == NULL && i < 5; ++i)
        if (!(isfinite(params->controller_approximators_0_basis_lo[i])))
            why = "controller.approximators[0].basis.lo: every entry must be finite";
    for (i = 0; why == NULL && i < 5; ++i)
        if (!(isfinite(params->controller_approximators_0_basis_hi[i])))
            why = "controller.approximators[0].basis.hi: every entry must be finite";
    for (i = 0; why == NULL && i < 4; ++i)
        if (!(isfinite(params->controller_approximators_1_basis_lo[i])))
            why = "controller.approximators[1].basis.lo: every entry must be finite";
    for (i = 0; why == NULL && i < 4; ++i)
        if (!(isfinite(params->controller_approximators_1_basis_hi[i])))
            why = "controller.approximators[1].basis.hi: every entry must be finite";
    if (why == NULL && !(isfinite(params->controller_robust_width) && params->controller_robust_width > FA_C(0.0)))
        why = "controller.robust.width: must be finite and > 0 (the width of the smooth robust term, Remark 3)";
    if (why == NULL && !(isfinite(params->controller_zeta0)))
        why = "controller.zeta0: must be finite";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_modifications_deadzone[i]) && params->controller_modifications_deadzone[i]
                >= FA_C(0.0)))
            why = "controller.modifications.deadzone: every entry must be finite and >= 0 (a dead band or leakage "
                    "(Ioannou & Sun 8.5))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_modifications_leak_k0[i]) && params->controller_modifications_leak_k0[i] >=
                FA_C(0.0)))
            why = "controller.modifications.leak_k0: every entry must be finite and >= 0 (a dead band or leakage "
                    "(Ioannou & Sun 8.5))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->controller_modifications_leak_k2[i]) && params->controller_modifications_leak_k2[i] >=
                FA_C(0.0)))
            why = "controller.modifications.leak_k2: every entry must be finite and >= 0 (a dead band or leakage "
                    "(Ioannou & Sun 8.5))";
    if (why == NULL && !(isfinite(params->controller_modifications_leak_zeta) &&
            params->controller_modifications_leak_zeta >= FA_C(0.0)))
        why = "controller.modifications.leak_zeta: must be finite and >= 0 (a dead band or leakage (Ioannou & Sun "
                "8.5))";
    if (why == NULL && !(isfinite(params->controller_modifications_zeta_gain) &&
            params->controller_modifications_zeta_gain > FA_C(0.0)))
        why = "controller.modifications.zeta_gain: must be finite and > 0 (a gain or limit of the modifications)";
    if (why == NULL && !(isfinite(params->controller_modifications_zeta_deadzone) &&
            params->controller_modifications_zeta_deadzone >= FA_C(0.0)))
        why = "controller.modifications.zeta_deadzone: must be finite and >= 0 (a dead band or leakage (Ioannou & Sun "
                "8.5))";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->reference_amplitude[i])))
            why = "reference.amplitude: every entry must be finite";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->reference_omega[i]) && params->reference_omega[i] >= FA_C(0.0)))
            why = "reference.omega: every entry must be finite and >= 0 (the reference's angular frequency)";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->reference_phase[i])))
            why = "reference.phase: every entry must be finite";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(isfinite(params->reference_offset[i])))
            why = "reference.offset: every entry must be finite";
    if (why == NULL && !(isfinite(params->dt) && params->dt > FA_C(0.0)))
        why = "dt: must be finite and > 0 (the sample period)";
    if (why == NULL && !(!isnan(params->limits_state) && params->limits_state > FA_C(0.0)))
        why = "limits.state: must be > 0 (infinite: no limit)";
    if (why == NULL && !(!isnan(params->limits_control) && params->limits_control > FA_C(0.0)))
        why = "limits.control: must be > 0 (infinite: no limit)";
    if (why == NULL && !(!isnan(params->limits_zeta) && params->limits_zeta > FA_C(0.0)))
        why = "limits.zeta: must be > 0 (infinite: no limit)";
    for (i = 0; why == NULL && i < 2; ++i)
        if (!(!isnan(params->limits_v_max[i]) && params->limits_v_max[i] > FA_C(0.0)))
            why = "limits.v_max: every entry must be > 0 (infinite: no limit)";
    for (i = 0; why == NULL && i < 5; ++i)
        if (!(params->controller_approximators_0_basis_lo[i] < params->controller_approximators_0_basis_hi[i]))
            why = "controller.approximators[0].basis: every interval must be non-empty, lo < hi (the fuzzy sets, eq. "
                    "(34))";
    for (i = 0; why == NULL && i < 4; ++i)
        if (!(params->controller_approximators_1_basis_lo[i] < params->controller_approximators_1_basis_hi[i]))
            why = "controller.approximators[1].basis: every interval must be non-empty, lo < hi (the fuzzy sets, eq. "
                    "(34))";
    (void)i;
    return why;
}

int fa_robot_deadzone_params_update(fa_robot_deadzone_params *params)
{
    int status = FA_ROBOT_DEADZONE_PARAMS;
    params->ready = 0u;
    if (fa_robot_deadzone_params_check(params) == NULL) {
        fa_robot_deadzone_prepare(params);
        params->ready = FA_ROBOT_DEADZONE_PARAMS_READY;
        status = FA_ROBOT_DEADZONE_OK;
    }
    return status;
}

static fa_real fa_saturate(fa_real v, fa_real limit) { return v > limit ? limit : v < -limit ? -limit : v; }

int fa_robot_deadzone_step_yd_verdict(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, const
        fa_real *x, const fa_real *xd, fa_real *v,
    fa_robot_deadzone_verdict *verdict)
{
    fa_real inp[8];  /* [x, xd] */
    fa_real out[7];  /* [v, verdict] */
    fa_robot_deadzone_state next;
    int status = FA_ROBOT_DEADZONE_PARAMS, i;
    if (params->ready == FA_ROBOT_DEADZONE_PARAMS_READY) {
        for (i = 0; i < 4; ++i)
            inp[i] = x[i];
        for (i = 0; i < 4; ++i)
            inp[4 + i] = xd[i];
        fa_robot_deadzone_law(params, state, inp, out, &next);
        status = (int)out[2];
    }
    if (verdict != NULL) {
        verdict->cause = status;
        verdict->signal = status == FA_ROBOT_DEADZONE_PARAMS ? 0 : (int)out[3];
        verdict->index = status == FA_ROBOT_DEADZONE_PARAMS ? 0 : (int64_t)out[4];
        verdict->value = status == FA_ROBOT_DEADZONE_PARAMS ? FA_C(0.0) : out[5];
        verdict->scalar = status == FA_ROBOT_DEADZONE_PARAMS ? 1 : (int)out[6];
    }
    if (status == FA_ROBOT_DEADZONE_OK) {  /* refused: the state and v as they were */
        for (i = 0; i < 2; ++i)
            v[i] = fa_saturate(out[i], params->limits_v_max[i]);
        *state = next;
    }
    return status;
}

int fa_robot_deadzone_step_yd(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, const fa_real
        *x, const fa_real *xd, fa_real *v)
{
    return fa_robot_deadzone_step_yd_verdict(state, params, x, xd, v, NULL);
}

void fa_robot_deadzone_desired_time(const fa_robot_deadzone_params *params, fa_time t, fa_real *xd)
{
    fa_time inp[1];
    fa_time at[4];
    int i;
    inp[0] = t;
    fa_robot_deadzone_desired_law(params, inp, at);
    for (i = 0; i < 4; ++i)
        xd[i] = (fa_real)at[i];
}

void fa_robot_deadzone_desired(const fa_robot_deadzone_params *params, int64_t k, fa_real *xd)
{
    fa_robot_deadzone_desired_time(params, (fa_time)k * (fa_time)params->dt, xd);
}

int fa_robot_deadzone_step_time(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, fa_time t,
        const fa_real *x, fa_real *v, fa_robot_deadzone_verdict *verdict)
{
    fa_real xd[4];
    fa_robot_deadzone_desired_time(params, t, xd);
    return fa_robot_deadzone_step_yd_verdict(state, params, x, xd, v, verdict);
}

int fa_robot_deadzone_step_verdict(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, int64_t k,
        const fa_real *x, fa_real *v, fa_robot_deadzone_verdict *verdict)
{
    return fa_robot_deadzone_step_time(state, params, (fa_time)k * (fa_time)params->dt, x, v, verdict);
}

int fa_robot_deadzone_step(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, int64_t k, const
        fa_real *x, fa_real *v)
{
    return fa_robot_deadzone_step_verdict(state, params, k, x, v, NULL);
}

static uint32_t fa_crc32(const uint8_t *data, uint32_t size)
{
    uint32_t crc = 0xFFFFFFFFu, k;
    int bit;
    for (k = 0; k < size; ++k) {
        crc ^= data[k];
        for (bit = 0; bit < 8; ++bit)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xFFFFFFFFu;
}

static uint32_t fa_put_u32(uint8_t *blob, uint32_t at, uint32_t value)
{
    int b;
    for (b = 0; b < 4; ++b)
        blob[at + (uint32_t)b] = (uint8_t)(value >> (8 * b));
    return at + 4u;
}

static uint32_t fa_get_u32(const uint8_t *blob, uint32_t at)
{
    uint32_t value = 0u;
    int b;
    for (b = 3; b >= 0; --b)
        value = (value << 8) | blob[at + (uint32_t)b];
    return value;
}

static uint32_t fa_put_f64(uint8_t *blob, uint32_t at, double value)
{
    uint64_t bits;
    int b;
    memcpy(&bits, &value, sizeof bits);  /* the IEEE-754 bits, written little-endian */
    for (b = 0; b < 8; ++b)
        blob[at + (uint32_t)b] = (uint8_t)(bits >> (8 * b));
    return at + 8u;
}

static double fa_get_f64(const uint8_t *blob, uint32_t *at)  /* the double at *at; *at moves past it */
{
    uint64_t bits = 0u;
    double value;
    int b;
    for (b = 7; b >= 0; --b)
        bits = (bits << 8) | blob[*at + (uint32_t)b];
    *at += 8u;
    memcpy(&value, &bits, sizeof value);
    return value;
}

static int fa_finite_f64(double value) { return isfinite(value) != 0; }

uint32_t fa_robot_deadzone_state_save(const fa_robot_deadzone_state *state, uint8_t *blob)
{
    uint32_t at = 0u;
    int i;
    at = fa_put_u32(blob, at, FA_ROBOT_DEADZONE_BLOB_MAGIC);
    at = fa_put_u32(blob, at, FA_ROBOT_DEADZONE_BLOB_VERSION);
    at = fa_put_u32(blob, at, FA_ROBOT_DEADZONE_STRUCTURE_HASH);
    at = fa_put_u32(blob, at, 327u);
    for (i = 0; i < 2; ++i)
        at = fa_put_f64(blob, at, (double)state->k0[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_0[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_1[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_2[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_3[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_4[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_5[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_6[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_7[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_0_chunks_8[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_1_chunks_0[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_1_chunks_1[i]);
    for (i = 0; i < 27; ++i)
        at = fa_put_f64(blob, at, (double)state->theta_1_chunks_2[i]);
    at = fa_put_f64(blob, at, (double)state->zeta);
    at = fa_put_u32(blob, at, fa_crc32(blob, at));
    (void)i;
    (void)state;
    return at;
}

int fa_robot_deadzone_state_load(fa_robot_deadzone_state *state, const uint8_t *blob, uint32_t size)
{
    int ok = blob != NULL && size == FA_ROBOT_DEADZONE_STATE_BLOB_BYTES;
    uint32_t at;
    int i;
    ok = ok && fa_get_u32(blob, 0u) == FA_ROBOT_DEADZONE_BLOB_MAGIC && fa_get_u32(blob, 4u) ==
            FA_ROBOT_DEADZONE_BLOB_VERSION;
    ok = ok && fa_get_u32(blob, 8u) == FA_ROBOT_DEADZONE_STRUCTURE_HASH && fa_get_u32(blob, 12u) == 327u;
    ok = ok && fa_get_u32(blob, size - 4u) == fa_crc32(blob, size - 4u);
    at = 16u;  /* every entry finite: checked before the state is written */
    for (i = 0; i < 2; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    for (i = 0; i < 27; ++i)
        ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    ok = ok && fa_finite_f64(fa_get_f64(blob, &at));
    if (ok) {
        at = 16u;
        for (i = 0; i < 2; ++i)
            state->k0[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_0[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_1[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_2[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_3[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_4[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_5[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_6[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_7[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_0_chunks_8[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_1_chunks_0[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_1_chunks_1[i] = (fa_real)fa_get_f64(blob, &at);
        for (i = 0; i < 27; ++i)
            state->theta_1_chunks_2[i] = (fa_real)fa_get_f64(blob, &at);
        state->zeta = (fa_real)fa_get_f64(blob, &at);
    }
    (void)i;
    (void)at;
    (void)state;
    return ok ? FA_ROBOT_DEADZONE_OK : FA_ROBOT_DEADZONE_BLOB;
}

const char *fa_robot_deadzone_status_name(int status)
{
    static const char *const names[] = {"ok", "state", "control", "signal", "controller", "params", "blob"};
    return status >= 0 && status < 7 ? names[status] : "unknown";
}

const char *fa_robot_deadzone_signal_name(int signal)
{
    static const char *const names[] = {"zeta"};
    return signal >= 0 && signal < 1 ? names[signal] : "unknown";
}

/* --- the scenario's values --- */

int fa_robot_deadzone_params_default(fa_robot_deadzone_params *params)
{
    int i;
    for (i = 0; i < 2; ++i)
        params->controller_lam[i] = FA_C(2.0);
    for (i = 0; i < 2; ++i)
        params->controller_k1[i] = FA_C(2.0);
    for (i = 0; i < 2; ++i)
        params->controller_gamma1[i] = FA_C(400.0);
    for (i = 0; i < 2; ++i)
        params->controller_gamma0[i] = FA_C(5.0);
    for (i = 0; i < 2; ++i)
        params->controller_sigma[i] = FA_C(0.05);
    params->controller_approximators_0_basis_lo[0] = FA_C((-2.0));
    params->controller_approximators_0_basis_lo[1] = FA_C((-2.0));
    params->controller_approximators_0_basis_lo[2] = FA_C((-2.0));
    params->controller_approximators_0_basis_lo[3] = FA_C((-2.0));
    params->controller_approximators_0_basis_lo[4] = FA_C((-25.0));
    params->controller_approximators_0_basis_hi[0] = FA_C(2.0);
    params->controller_approximators_0_basis_hi[1] = FA_C(2.0);
    params->controller_approximators_0_basis_hi[2] = FA_C(2.0);
    params->controller_approximators_0_basis_hi[3] = FA_C(2.0);
    params->controller_approximators_0_basis_hi[4] = FA_C(25.0);
    for (i = 0; i < 4; ++i)
        params->controller_approximators_1_basis_lo[i] = FA_C((-2.0));
    for (i = 0; i < 4; ++i)
        params->controller_approximators_1_basis_hi[i] = FA_C(2.0);
    params->controller_robust_width = FA_C(0.01);
    params->controller_zeta0 = FA_C(0.0);
    for (i = 0; i < 2; ++i)
        params->controller_modifications_deadzone[i] = FA_C(0.0);
    for (i = 0; i < 2; ++i)
        params->controller_modifications_leak_k0[i] = FA_C(0.0);
    for (i = 0; i < 2; ++i)
        params->controller_modifications_leak_k2[i] = FA_C(0.0);
    params->controller_modifications_leak_zeta = FA_C(0.0);
    params->controller_modifications_zeta_gain = FA_C(1.0);
    params->controller_modifications_zeta_deadzone = FA_C(0.0);
    for (i = 0; i < 2; ++i)
        params->reference_amplitude[i] = FA_T(1.0);
    for (i = 0; i < 2; ++i)
        params->reference_omega[i] = FA_T(1.0);
    for (i = 0; i < 2; ++i)
        params->reference_phase[i] = FA_T(0.0);
    for (i = 0; i < 2; ++i)
        params->reference_offset[i] = FA_T(0.0);
    params->dt = FA_T(0.0001);
    params->limits_state = FA_C(1000000.0);
    params->limits_control = FA_C(1000000000.0);
    params->limits_zeta = FA_C(25.0);
    for (i = 0; i < 2; ++i)
        params->limits_v_max[i] = FA_C(INFINITY);
    (void)i;
    return fa_robot_deadzone_params_update(params);
}

void fa_robot_deadzone_init(fa_robot_deadzone_state *state)
{
    int i;
    for (i = 0; i < 2; ++i)
        state->k0[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_0[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_1[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_2[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_3[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_4[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_5[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_6[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_7[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_0_chunks_8[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_1_chunks_0[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_1_chunks_1[i] = FA_C(0.0);
    for (i = 0; i < 27; ++i)
        state->theta_1_chunks_2[i] = FA_C(0.0);
    state->zeta = FA_C(0.0);
    (void)i;
    (void)state;
}

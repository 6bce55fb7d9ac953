/* fa_robot_deadzone.c: the law of CONTROLLER translated from its jaxpr (docs/export.md). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fa_robot_deadzone.h"

#ifdef FA_REAL_FLOAT
#define FA_M(fn) fn##f  /* the float form of a <math.h> function */
#else
#define FA_M(fn) fn
#endif
#define FA_C(x) ((fa_real)(x))  /* a constant, rounded once */

static inline fa_real fa_max(fa_real a, fa_real b) { return (a != a || a > b) ? a : b; }
static inline fa_real fa_min(fa_real a, fa_real b) { return (a != a || a < b) ? a : b; }
static inline fa_real fa_sign(fa_real a) { return a > 0 ? FA_C(1.0) : a < 0 ? FA_C(-1.0) : a; }

static const fa_real fa_robot_deadzone_k0[3] = {
    FA_C(0.0), FA_C(1.0), FA_C(2.0)
};

/* One sample of the law, input [x, xd], output [v, verdict] and the new state: the jaxpr of
   fuzzadapt.online.law.law_function, equation by equation (the numbers are the equations' places in
   it, nested calls as outer.inner; the comments above the code name the source lines). */
static void fa_robot_deadzone_law(const fa_real *p_f64, const fa_real *s_f64, const fa_real *inp, fa_real *out, fa_real *next_f64)
{
    (void)p_f64;
    (void)s_f64;
    (void)inp;
    (void)out;
    (void)next_f64;
    /* controllers/base.py:104 (ControllerMixin.filtered_error) */
    fa_real v2[4];  /* 45 sub */
    for (int i0 = 0; i0 < 4; ++i0) {
        v2[i0] = (inp[i0 + 4] - inp[i0]);
    }
    /* tracking.py:44 (filter_coefficients.<locals>.<listcomp>) */
    fa_real v3 = FA_C(1.0);  /* 50 integer_pow */
    /* tracking.py:44 (filter_coefficients) */
    fa_real v4[2];  /* 52 stack */
    v4[0] = p_f64[0];
    v4[1] = v3;
    /* tracking.py:62 (filtered_error) */
    fa_real v5 = FA_C(0.0);  /* 54 dot_general */
    for (int i0 = 0; i0 < 2; ++i0) {
        v5 += v4[i0] * v2[i0];
    }
    /* tracking.py:44 (filter_coefficients.<locals>.<listcomp>) */
    fa_real v6 = FA_C(1.0);  /* 59 integer_pow */
    /* tracking.py:44 (filter_coefficients) */
    fa_real v7[2];  /* 61 stack */
    v7[0] = p_f64[1];
    v7[1] = v6;
    /* tracking.py:62 (filtered_error) */
    fa_real v8 = FA_C(0.0);  /* 63 dot_general */
    for (int i0 = 0; i0 < 2; ++i0) {
        v8 += v7[i0] * v2[i0 + 2];
    }
    /* tracking.py:63 (filtered_error) */
    fa_real v9[2];  /* 64 stack */
    v9[0] = v5;
    v9[1] = v8;
    /* nussbaum.py:30 (_n3) */
    fa_real v10 = (FA_C(1.5707963267948966) * s_f64[326]);  /* 65 mul */
    fa_real v11 = FA_M(cos)(v10);  /* 66 cos */
    fa_real v12 = (s_f64[326] * s_f64[326]);  /* 67 integer_pow */
    fa_real v13 = FA_M(exp)(v12);  /* 68 exp */
    fa_real v14 = (v11 * v13);  /* 69 mul */
    /* controllers/nussbaum_controller.py:71 (NussbaumController.__call__) */
    fa_real v15 = (-v14);  /* 70 neg */
    /* controllers/robust.py:45 (RobustTerm.__call__) */
    fa_real v17[2];  /* 73 sign */
    for (int i0 = 0; i0 < 2; ++i0) {
        v17[i0] = fa_sign(v9[i0]);
    }
    /* controllers/approximator.py:66 (FuzzyApproximator._inputs) */
    fa_real v18[4];  /* 82 stack */
    v18[0] = inp[0];
    v18[1] = inp[1];
    v18[2] = inp[2];
    v18[3] = inp[3];
    /* fuzzy.py:89 (uniform_partition) */
    fa_real v25[4];  /* 87 mul */
    /* with fuzzy.py:88 (uniform_partition) */
    for (int i0 = 0; i0 < 4; ++i0) {
        v25[i0] = ((fa_min(p_f64[i0 + 24], fa_max(p_f64[i0 + 20], v18[i0])) - p_f64[i0 + 20]) * (FA_C(2.0) / (p_f64[i0 + 24] - p_f64[i0 + 20])));
    }
    fa_real v26[12];  /* 91 sub */
    for (int i0 = 0; i0 < 4; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v26[i0 * 3 + i1] = (v25[i0] - fa_robot_deadzone_k0[i1]);
        }
    }
    fa_real v30[12];  /* 94 max */
    for (int i0 = 0; i0 < 12; ++i0) {
        v30[i0] = fa_max(FA_C(0.0), (FA_C(1.0) - FA_M(fabs)(v26[i0])));
    }
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v32[3];  /* 108 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v32[i0] = (v30[0] * v30[i0 + 3]);
    }
    fa_real v33[9];  /* 111 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v33[i0 * 3 + i1] = (v32[i0] * v30[i1 + 6]);
        }
    }
    fa_real v34[27];  /* 115 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v34[i0 * 3 + i1] = (v33[i0] * v30[i1 + 9]);
        }
    }
    fa_real v36[3];  /* 122 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v36[i0] = (v30[1] * v30[i0 + 3]);
    }
    fa_real v37[9];  /* 125 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v37[i0 * 3 + i1] = (v36[i0] * v30[i1 + 6]);
        }
    }
    fa_real v38[27];  /* 129 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v38[i0 * 3 + i1] = (v37[i0] * v30[i1 + 9]);
        }
    }
    fa_real v40[3];  /* 136 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v40[i0] = (v30[2] * v30[i0 + 3]);
    }
    fa_real v41[9];  /* 139 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v41[i0 * 3 + i1] = (v40[i0] * v30[i1 + 6]);
        }
    }
    fa_real v42[27];  /* 143 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v42[i0 * 3 + i1] = (v41[i0] * v30[i1 + 9]);
        }
    }
    /* controllers/approximator.py:116 (BasisValue.dot) */
    fa_real v48 = FA_C(0.0);  /* 150 reduce_sum */
    for (int i0 = 0; i0 < 27; ++i0) {
        v48 = v48 + (((s_f64[i0 + 245] * v34[i0]) + (s_f64[i0 + 272] * v38[i0])) + (s_f64[i0 + 299] * v42[i0]));
    }
    /* controllers/laws.py:38 (sequential_control) */
    fa_real v49 = (s_f64[1] * v17[1]);  /* 155 mul */
    fa_real v50 = (v48 + v49);  /* 156 add */
    fa_real v51 = (p_f64[3] * v9[1]);  /* 161 mul */
    fa_real v52 = (v50 + v51);  /* 162 add */
    /* controllers/laws.py:39 (sequential_control) */
    fa_real v53 = (v15 * v52);  /* 165 mul */
    /* controllers/approximator.py:66 (FuzzyApproximator._inputs) */
    fa_real v54[5];  /* 174 stack */
    v54[0] = inp[0];
    v54[1] = inp[1];
    v54[2] = inp[2];
    v54[3] = inp[3];
    v54[4] = v53;
    /* fuzzy.py:89 (uniform_partition) */
    fa_real v61[5];  /* 179 mul */
    /* with fuzzy.py:88 (uniform_partition) */
    for (int i0 = 0; i0 < 5; ++i0) {
        v61[i0] = ((fa_min(p_f64[i0 + 15], fa_max(p_f64[i0 + 10], v54[i0])) - p_f64[i0 + 10]) * (FA_C(2.0) / (p_f64[i0 + 15] - p_f64[i0 + 10])));
    }
    fa_real v62[15];  /* 183 sub */
    for (int i0 = 0; i0 < 5; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v62[i0 * 3 + i1] = (v61[i0] - fa_robot_deadzone_k0[i1]);
        }
    }
    fa_real v66[15];  /* 186 max */
    for (int i0 = 0; i0 < 15; ++i0) {
        v66[i0] = fa_max(FA_C(0.0), (FA_C(1.0) - FA_M(fabs)(v62[i0])));
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v67 = (v66[0] * v66[3]);  /* 201 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v69[3];  /* 205 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v69[i0] = (v67 * v66[i0 + 6]);
    }
    fa_real v70[9];  /* 208 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v70[i0 * 3 + i1] = (v69[i0] * v66[i1 + 9]);
        }
    }
    fa_real v71[27];  /* 212 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v71[i0 * 3 + i1] = (v70[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v72 = (v66[0] * v66[4]);  /* 218 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v74[3];  /* 222 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v74[i0] = (v72 * v66[i0 + 6]);
    }
    fa_real v75[9];  /* 225 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v75[i0 * 3 + i1] = (v74[i0] * v66[i1 + 9]);
        }
    }
    fa_real v76[27];  /* 229 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v76[i0 * 3 + i1] = (v75[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v77 = (v66[0] * v66[5]);  /* 235 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v79[3];  /* 239 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v79[i0] = (v77 * v66[i0 + 6]);
    }
    fa_real v80[9];  /* 242 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v80[i0 * 3 + i1] = (v79[i0] * v66[i1 + 9]);
        }
    }
    fa_real v81[27];  /* 246 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v81[i0 * 3 + i1] = (v80[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v82 = (v66[1] * v66[3]);  /* 252 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v84[3];  /* 256 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v84[i0] = (v82 * v66[i0 + 6]);
    }
    fa_real v85[9];  /* 259 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v85[i0 * 3 + i1] = (v84[i0] * v66[i1 + 9]);
        }
    }
    fa_real v86[27];  /* 263 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v86[i0 * 3 + i1] = (v85[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v87 = (v66[1] * v66[4]);  /* 269 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v89[3];  /* 273 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v89[i0] = (v87 * v66[i0 + 6]);
    }
    fa_real v90[9];  /* 276 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v90[i0 * 3 + i1] = (v89[i0] * v66[i1 + 9]);
        }
    }
    fa_real v91[27];  /* 280 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v91[i0 * 3 + i1] = (v90[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v92 = (v66[1] * v66[5]);  /* 286 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v94[3];  /* 290 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v94[i0] = (v92 * v66[i0 + 6]);
    }
    fa_real v95[9];  /* 293 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v95[i0 * 3 + i1] = (v94[i0] * v66[i1 + 9]);
        }
    }
    fa_real v96[27];  /* 297 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v96[i0 * 3 + i1] = (v95[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v97 = (v66[2] * v66[3]);  /* 303 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v99[3];  /* 307 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v99[i0] = (v97 * v66[i0 + 6]);
    }
    fa_real v100[9];  /* 310 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v100[i0 * 3 + i1] = (v99[i0] * v66[i1 + 9]);
        }
    }
    fa_real v101[27];  /* 314 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v101[i0 * 3 + i1] = (v100[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v102 = (v66[2] * v66[4]);  /* 320 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v104[3];  /* 324 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v104[i0] = (v102 * v66[i0 + 6]);
    }
    fa_real v105[9];  /* 327 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v105[i0 * 3 + i1] = (v104[i0] * v66[i1 + 9]);
        }
    }
    fa_real v106[27];  /* 331 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v106[i0 * 3 + i1] = (v105[i0] * v66[i1 + 12]);
        }
    }
    /* fuzzy.py:294 (GridBasis.strengths_by_chunk) */
    fa_real v107 = (v66[2] * v66[5]);  /* 337 mul */
    /* fuzzy.py:296 (GridBasis.strengths_by_chunk) */
    fa_real v109[3];  /* 341 reshape */
    for (int i0 = 0; i0 < 3; ++i0) {
        v109[i0] = (v107 * v66[i0 + 6]);
    }
    fa_real v110[9];  /* 344 mul */
    for (int i0 = 0; i0 < 3; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v110[i0 * 3 + i1] = (v109[i0] * v66[i1 + 9]);
        }
    }
    fa_real v111[27];  /* 348 mul */
    for (int i0 = 0; i0 < 9; ++i0) {
        for (int i1 = 0; i1 < 3; ++i1) {
            v111[i0 * 3 + i1] = (v110[i0] * v66[i1 + 12]);
        }
    }
    /* controllers/approximator.py:116 (BasisValue.dot) */
    fa_real v129 = FA_C(0.0);  /* 367 reduce_sum */
    for (int i0 = 0; i0 < 27; ++i0) {
        v129 = v129 + (((((((((s_f64[i0 + 2] * v71[i0]) + (s_f64[i0 + 29] * v76[i0])) + (s_f64[i0 + 56] * v81[i0])) + (s_f64[i0 + 83] * v86[i0])) + (s_f64[i0 + 110] * v91[i0])) + (s_f64[i0 + 137] * v96[i0])) + (s_f64[i0 + 164] * v101[i0])) + (s_f64[i0 + 191] * v106[i0])) + (s_f64[i0 + 218] * v111[i0]));
    }
    /* controllers/laws.py:38 (sequential_control) */
    fa_real v130 = (s_f64[0] * v17[0]);  /* 372 mul */
    fa_real v131 = (v129 + v130);  /* 373 add */
    fa_real v132 = (p_f64[2] * v9[0]);  /* 378 mul */
    fa_real v133 = (v131 + v132);  /* 379 add */
    /* controllers/laws.py:39 (sequential_control) */
    fa_real v134 = (v15 * v133);  /* 382 mul */
    /* controllers/laws.py:42 (sequential_control) */
    fa_real v135[2];  /* 383 stack */
    v135[0] = v134;
    v135[1] = v53;
    fa_real v136[2];  /* 384 stack */
    v136[0] = v133;
    v136[1] = v52;
    /* controllers/modifications.py:315 (Modifications.active) */
    fa_real v138[2];  /* 386 abs */
    for (int i0 = 0; i0 < 2; ++i0) {
        v138[i0] = FA_M(fabs)(v9[i0]);
    }
    fa_real v141[2];  /* 388 convert_element_type */
    for (int i0 = 0; i0 < 2; ++i0) {
        v141[i0] = ((fa_real)((uint8_t)(v138[i0] > p_f64[i0 + 30])));
    }
    /* controllers/base.py:138 (ControllerMixin._theta_laws.<locals>.<genexpr>) */
    fa_real v142 = (-p_f64[8]);  /* 394 neg */
    fa_real v143 = (v142 * p_f64[4]);  /* 397 mul */
    fa_real v144 = FA_M(fabs)(v9[0]);  /* 400 abs */
    fa_real v145 = (v143 * v144);  /* 401 mul */
    fa_real v146 = (p_f64[4] * v9[0]);  /* 406 mul */
    fa_real v183 = (-p_f64[9]);  /* 447 neg */
    fa_real v184 = (v183 * p_f64[5]);  /* 450 mul */
    fa_real v185 = FA_M(fabs)(v9[1]);  /* 453 abs */
    fa_real v186 = (v184 * v185);  /* 454 mul */
    fa_real v187 = (p_f64[5] * v9[1]);  /* 459 mul */
    /* controllers/modifications.py:297 (Modifications.zeta_rate) */
    fa_real v209 = FA_C(0.0);  /* 485 reduce_sum */
    for (int i0 = 0; i0 < 2; ++i0) {
        v209 = v209 + (((v141[i0] * ((fa_real)((uint8_t)(v138[i0] > p_f64[38])))) * v136[i0]) * v9[i0]);
    }
    fa_real v210 = (p_f64[37] * v209);  /* 486 mul */
    fa_real v211 = (p_f64[36] * s_f64[326]);  /* 487 mul */
    fa_real v212 = (v210 - v211);  /* 488 sub */
    /* controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>) */
    fa_real v239 = (p_f64[47] * v212);  /* 515 mul */
    fa_real v240 = (s_f64[326] + v239);  /* 516 add */
    /* simulation/divergence.py:91 (_within) */
    uint8_t v241 = (isfinite(s_f64[326]) != 0);  /* 570 is_finite */
    fa_real v242 = FA_M(fabs)(s_f64[326]);  /* 571 abs */
    uint8_t v243 = (v242 <= FA_C(25.0));  /* 572 le */
    uint8_t v244 = (v241 & v243);  /* 573 and */
    /* simulation/divergence.py:125 (_first) */
    uint8_t v245 = (!v244);  /* 574 not */
    /* simulation/divergence.py:126 (_first) */
    int64_t v246 = 0;  /* 575 argmax */
    uint8_t best247 = v245;
    int64_t at248 = 0;
    for (int i0 = 0; i0 < 1; ++i0) {
        if (v245 > best247) { best247 = v245; at248 = i0; }
    }
    v246 = at248;
    /* simulation/divergence.py:127 (_first) */
    /* simulation/divergence.py:128 (_first) */
    uint8_t v252 = 0;  /* 581 reduce_or */
    v252 = (v252 | v245);
    /* simulation/divergence.py:156 (first_of.<locals>.<genexpr>) */
    int64_t v253 = (v252 ? 3 : 0);  /* 582.0 select_n */
    int64_t v254 = (v252 ? 0 : 0);  /* 583.0 select_n */
    int64_t v255 = (v252 ? v246 : 0);  /* 584.1 select_n */
    fa_real v256 = (v252 ? s_f64[326] : FA_C(NAN));  /* 585.0 select_n */
    uint8_t v257 = (v252 ? 1 : 1);  /* 586.0 select_n */
    /* simulation/divergence.py:125 (_first) */
    uint8_t v263[2];  /* 592 not */
    /* with simulation/divergence.py:91 (_within) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v263[i0] = ((uint8_t)(!((uint8_t)(((uint8_t)(isfinite(v135[i0]) != 0)) & ((uint8_t)(FA_M(fabs)(v135[i0]) <= FA_C(1000000000.0)))))));
    }
    /* simulation/divergence.py:126 (_first) */
    int64_t v264 = 0;  /* 593 argmax */
    uint8_t best265 = v263[0];
    int64_t at266 = 0;
    for (int i0 = 0; i0 < 2; ++i0) {
        if (v263[i0] > best265) { best265 = v263[i0]; at266 = i0; }
    }
    v264 = at266;
    /* simulation/divergence.py:127 (_first) */
    uint8_t v267 = (v264 < 0);  /* 594 lt */
    int64_t v268 = (v264 + 2);  /* 595 add */
    int64_t v269 = (v267 ? v268 : v264);  /* 596 select_n */
    int64_t s270 = v269 < 0 ? 0 : v269 > 1 ? 1 : (int64_t)v269;
    /* simulation/divergence.py:128 (_first) */
    uint8_t v271 = 0;  /* 599 reduce_or */
    for (int i0 = 0; i0 < 2; ++i0) {
        v271 = (v271 | v263[i0]);
    }
    /* simulation/divergence.py:156 (first_of.<locals>.<genexpr>) */
    int64_t v272 = (v271 ? 2 : v253);  /* 600.0 select_n */
    int64_t v273 = (v271 ? 0 : v254);  /* 601.0 select_n */
    int64_t v274 = (v271 ? v264 : v255);  /* 602.0 select_n */
    fa_real v275 = (v271 ? v135[s270] : v256);  /* 603.0 select_n */
    uint8_t v276 = (v271 ? 0 : v257);  /* 604.0 select_n */
    /* simulation/divergence.py:125 (_first) */
    uint8_t v282[4];  /* 610 not */
    /* with simulation/divergence.py:91 (_within) */
    for (int i0 = 0; i0 < 4; ++i0) {
        v282[i0] = ((uint8_t)(!((uint8_t)(((uint8_t)(isfinite(inp[i0]) != 0)) & ((uint8_t)(FA_M(fabs)(inp[i0]) <= FA_C(1000000.0)))))));
    }
    /* simulation/divergence.py:126 (_first) */
    int64_t v283 = 0;  /* 611 argmax */
    uint8_t best284 = v282[0];
    int64_t at285 = 0;
    for (int i0 = 0; i0 < 4; ++i0) {
        if (v282[i0] > best284) { best284 = v282[i0]; at285 = i0; }
    }
    v283 = at285;
    /* simulation/divergence.py:127 (_first) */
    uint8_t v286 = (v283 < 0);  /* 612 lt */
    int64_t v287 = (v283 + 4);  /* 613 add */
    int64_t v288 = (v286 ? v287 : v283);  /* 614 select_n */
    int64_t s289 = v288 < 0 ? 0 : v288 > 3 ? 3 : (int64_t)v288;
    /* simulation/divergence.py:128 (_first) */
    uint8_t v290 = 0;  /* 617 reduce_or */
    for (int i0 = 0; i0 < 4; ++i0) {
        v290 = (v290 | v282[i0]);
    }
    /* simulation/divergence.py:156 (first_of.<locals>.<genexpr>) */
    int64_t v291 = (v290 ? 1 : v272);  /* 618.0 select_n */
    int64_t v292 = (v290 ? 0 : v273);  /* 619.0 select_n */
    int64_t v293 = (v290 ? v283 : v274);  /* 620.0 select_n */
    fa_real v294 = (v290 ? inp[s289] : v275);  /* 621.0 select_n */
    uint8_t v295 = (v290 ? 0 : v276);  /* 622.0 select_n */
    /* simulation/divergence.py:98 (_leaves_finite) */
    /* v296: written into next_f64 */  /* 624 concatenate */
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/nussbaum_controller.py:81 (NussbaumController.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        next_f64[i0] = (s_f64[i0] + (p_f64[47] * (((v141[i0] * p_f64[i0 + 6]) * v138[i0]) - (p_f64[i0 + 32] * s_f64[i0]))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 2] = (s_f64[i0 + 2] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 2]) + (v146 * v71[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 29] = (s_f64[i0 + 29] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 29]) + (v146 * v76[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 56] = (s_f64[i0 + 56] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 56]) + (v146 * v81[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 83] = (s_f64[i0 + 83] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 83]) + (v146 * v86[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 110] = (s_f64[i0 + 110] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 110]) + (v146 * v91[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 137] = (s_f64[i0 + 137] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 137]) + (v146 * v96[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 164] = (s_f64[i0 + 164] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 164]) + (v146 * v101[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 191] = (s_f64[i0 + 191] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 191]) + (v146 * v106[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 218] = (s_f64[i0 + 218] + (p_f64[47] * (v141[0] * ((v145 * s_f64[i0 + 218]) + (v146 * v111[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 245] = (s_f64[i0 + 245] + (p_f64[47] * (v141[1] * ((v186 * s_f64[i0 + 245]) + (v187 * v34[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 272] = (s_f64[i0 + 272] + (p_f64[47] * (v141[1] * ((v186 * s_f64[i0 + 272]) + (v187 * v38[i0])))));
    }
    /* with controllers/base.py:116 (ControllerMixin.advance.<locals>.<lambda>); controllers/approximator.py:121 (BasisValue.law.<locals>.<genexpr>) */
    for (int i0 = 0; i0 < 27; ++i0) {
        next_f64[i0 + 299] = (s_f64[i0 + 299] + (p_f64[47] * (v141[1] * ((v186 * s_f64[i0 + 299]) + (v187 * v42[i0])))));
    }
    next_f64[326] = v240;
    uint8_t v298 = 1;  /* 626 reduce_and */
    for (int i0 = 0; i0 < 327; ++i0) {
        v298 = (v298 & ((uint8_t)(isfinite(next_f64[i0]) != 0)));
    }
    /* simulation/divergence.py:156 (first_of.<locals>.<genexpr>) */
    int64_t v299 = (v298 ? 0 : 4);  /* 627.0 select_n */
    int64_t v300 = (v298 ? 0 : 0);  /* 628.0 select_n */
    fa_real v301 = (v298 ? FA_C(NAN) : FA_C(NAN));  /* 630.0 select_n */
    uint8_t v302 = (v298 ? 1 : 1);  /* 631.0 select_n */
    int64_t v303 = (0 ? 0 : v299);  /* 634.0 select_n */
    int64_t v304 = (0 ? 0 : v300);  /* 635.0 select_n */
    fa_real v305 = (0 ? FA_C(NAN) : v301);  /* 637.0 select_n */
    uint8_t v306 = (0 ? 1 : v302);  /* 638.0 select_n */
    /* simulation/divergence.py:73 (Verdict.ok) */
    uint8_t v307 = (v291 == 0);  /* 639 eq */
    /* simulation/divergence.py:155 (first_of) */
    uint8_t v308 = (!v307);  /* 640 not */
    /* simulation/divergence.py:156 (first_of.<locals>.<genexpr>) */
    int64_t v309 = (v308 ? v291 : v303);  /* 641.0 select_n */
    int64_t v310 = (v308 ? v292 : v304);  /* 642.0 select_n */
    int64_t v311 = (v308 ? v293 : v304);  /* 643.1 select_n */
    fa_real v312 = (v308 ? v294 : v305);  /* 644.0 select_n */
    uint8_t v313 = (v308 ? v295 : v306);  /* 645.0 select_n */
    /* online/law.py:133 (law_function.<locals>.law.<locals>.<listcomp>) */
    fa_real v314 = ((fa_real)v309);  /* 646 convert_element_type */
    fa_real v315 = ((fa_real)v310);  /* 647 convert_element_type */
    fa_real v316 = ((fa_real)v311);  /* 648 convert_element_type */
    fa_real v317 = ((fa_real)v313);  /* 649 convert_element_type */
    /* online/law.py:133 (law_function.<locals>.law) */
    fa_real v318[5];  /* 650 stack */
    v318[0] = v314;
    v318[1] = v315;
    v318[2] = v316;
    v318[3] = v312;
    v318[4] = v317;
    /* online/law.py:134 (law_function.<locals>.law) */
    /* v319: written into out */  /* 651 concatenate */
    for (int i0 = 0; i0 < 2; ++i0) {
        out[i0] = v135[i0];
    }
    for (int i0 = 0; i0 < 5; ++i0) {
        out[i0 + 2] = v318[i0];
    }
    /* the results */
}

/* The desired state xd(t): the reference and its derivatives (fuzzadapt.reference.desired_at). */
static void fa_robot_deadzone_desired_law(const fa_real *p_f64, const fa_real *inp, fa_real *xd)
{
    (void)p_f64;
    (void)inp;
    (void)xd;
    /* reference.py:29 (Sinusoid.__call__) */
    fa_real v3[2];  /* 30 add */
    for (int i0 = 0; i0 < 2; ++i0) {
        v3[i0] = ((p_f64[i0 + 41] * inp[0]) + p_f64[i0 + 43]);
    }
    fa_real v5[2];  /* 31 sin */
    for (int i0 = 0; i0 < 2; ++i0) {
        v5[i0] = FA_M(sin)(v3[i0]);
    }
    /* reference.py:54 (derivatives) */
    fa_real v15[6];  /* 61 stack */
    /* with reference.py:29 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0] = (p_f64[i0 + 45] + (p_f64[i0 + 39] * v5[i0]));
    }
    /* with reference.py:29 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0 + 2] = (p_f64[i0 + 39] * (p_f64[i0 + 41] * FA_M(cos)(v3[i0])));
    }
    /* with reference.py:29 (Sinusoid.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        v15[i0 + 4] = (p_f64[i0 + 39] * (p_f64[i0 + 41] * (-(p_f64[i0 + 41] * v5[i0]))));
    }
    /* reference.py:60 (desired_state) */
    /* v16: written into xd */  /* 66 concatenate */
    for (int i0 = 0; i0 < 2; ++i0) {
        xd[i0] = v15[i0 * 2];
    }
    for (int i0 = 0; i0 < 2; ++i0) {
        xd[i0 + 2] = v15[i0 * 2 + 1];
    }
    /* the results */
}

int fa_robot_deadzone_step_yd_verdict(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, const fa_real *x, const fa_real *xd, fa_real *v,
                            fa_robot_deadzone_verdict *verdict)
{
    fa_real inp[8];
    fa_real out[7];
    fa_robot_deadzone_state next;
    int status;
    memcpy(inp, x, 4 * sizeof *inp);  /* the state x */
    memcpy(inp + 4, xd, 4 * sizeof *inp);
    fa_robot_deadzone_law(params->f64, state->f64, inp, out, next.f64);
    status = (int)out[2];
    if (verdict != NULL) {
        verdict->cause = status;
        verdict->signal = (int)out[3];
        verdict->index = (int64_t)out[4];
        verdict->value = out[5];
        verdict->scalar = (int)out[6];
    }
    if (status != FA_ROBOT_DEADZONE_OK)
        return status;  /* refused: the state and v as they were */
    memcpy(v, out, 2 * sizeof *v);
    *state = next;
    return FA_ROBOT_DEADZONE_OK;
}

int fa_robot_deadzone_step_yd(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, const fa_real *x, const fa_real *xd, fa_real *v)
{
    return fa_robot_deadzone_step_yd_verdict(state, params, x, xd, v, NULL);
}

void fa_robot_deadzone_desired(const fa_robot_deadzone_params *params, fa_real t, fa_real *xd)
{
    fa_real inp[1];
    inp[0] = t;
    fa_robot_deadzone_desired_law(params->f64, inp, xd);
}

int fa_robot_deadzone_step_verdict(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, fa_real t, const fa_real *x, fa_real *v, fa_robot_deadzone_verdict *verdict)
{
    fa_real xd[4];
    fa_robot_deadzone_desired(params, t, xd);
    return fa_robot_deadzone_step_yd_verdict(state, params, x, xd, v, verdict);
}

int fa_robot_deadzone_step(fa_robot_deadzone_state *state, const fa_robot_deadzone_params *params, fa_real t, const fa_real *x, fa_real *v)
{
    return fa_robot_deadzone_step_verdict(state, params, t, x, v, NULL);
}

const char *fa_robot_deadzone_status_name(int status)
{
    static const char *const names[] = {"ok", "state", "control", "signal", "controller"};
    return status >= 0 && status < 5 ? names[status] : "unknown";
}

const char *fa_robot_deadzone_signal_name(int signal)
{
    static const char *const names[] = {"zeta"};
    return signal >= 0 && signal < 1 ? names[signal] : "unknown";
}
/* --- the scenario's values --- */
static const fa_real fa_robot_deadzone_default_f64[48] = {
    FA_C(2.0), FA_C(2.0), FA_C(2.0), FA_C(2.0), FA_C(400.0), FA_C(400.0),
    FA_C(5.0), FA_C(5.0), FA_C(0.05), FA_C(0.05), FA_C((-2.0)), FA_C((-2.0)),
    FA_C((-2.0)), FA_C((-2.0)), FA_C((-25.0)), FA_C(2.0), FA_C(2.0), FA_C(2.0),
    FA_C(2.0), FA_C(25.0), FA_C((-2.0)), FA_C((-2.0)), FA_C((-2.0)), FA_C((-2.0)),
    FA_C(2.0), FA_C(2.0), FA_C(2.0), FA_C(2.0), FA_C(0.01), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(1.0), FA_C(0.0), FA_C(1.0), FA_C(1.0), FA_C(1.0),
    FA_C(1.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0001)
};
static const fa_real fa_robot_deadzone_init_f64[327] = {
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0), FA_C(0.0),
    FA_C(0.0), FA_C(0.0), FA_C(0.0)
};

void fa_robot_deadzone_params_default(fa_robot_deadzone_params *params)
{
    memcpy(params->f64, fa_robot_deadzone_default_f64, sizeof params->f64);
    (void)params;
}

void fa_robot_deadzone_init(fa_robot_deadzone_state *state)
{
    memcpy(state->f64, fa_robot_deadzone_init_f64, sizeof state->f64);
    (void)state;
}


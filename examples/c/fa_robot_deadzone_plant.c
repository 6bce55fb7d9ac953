/* fa_robot_deadzone_plant.c: the plant side of `robot-deadzone` translated from its jaxpr (docs/export.md). */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fa_robot_deadzone_plant.h"

#ifdef FA_REAL_FLOAT
#define FA_M(fn) fn##f
#else
#define FA_M(fn) fn
#endif
#define FA_C(x) ((fa_real)(x))

/* One sample period of the plant side: u = actuator(v), then classical RK4 of the plant over dt with u
   held (fuzzadapt.export.plant.plant_step, from fuzzadapt.simulation.step), equation by equation. */
static void fa_robot_deadzone_plant_law(const fa_real *p_f64, const fa_real *s_f64, const fa_real *v, fa_real *u, fa_real *next_f64)
{
    (void)p_f64;
    (void)s_f64;
    (void)v;
    (void)u;
    (void)next_f64;
    /* actuators.py:73 (DeadZone.__call__) */
    /* v9: written into u */
    /* with actuators.py:72 (DeadZone.__call__) */
    for (int i0 = 0; i0 < 2; ++i0) {
        u[i0] = (((uint8_t)(v[i0] <= p_f64[i0 + 6])) ? (p_f64[i0 + 10] * (v[i0] - p_f64[i0 + 6])) : (((uint8_t)(v[i0] >= p_f64[i0 + 4])) ? (p_f64[i0 + 8] * (v[i0] - p_f64[i0 + 4])) : FA_C(0.0)));
    }
    /* plants/robot.py:70 (TwoLinkRobot._entries) */
    fa_real c_10 = FA_M(cos)(s_f64[2]);  /* 24 cos */
    fa_real c_11 = FA_M(sin)(s_f64[2]);  /* 27 sin */
    /* plants/robot.py:71 (TwoLinkRobot._entries) */
    fa_real m11_12 = (FA_C(2.0) * p_f64[2]);  /* 28 mul */
    fa_real m11_13 = (m11_12 * c_10);  /* 29 mul */
    fa_real m11_14 = (p_f64[0] + m11_13);  /* 30 add */
    fa_real m11_15 = (FA_C(2.0) * p_f64[3]);  /* 31 mul */
    fa_real m11_16 = (m11_15 * c_11);  /* 32 mul */
    fa_real m11_17 = (m11_14 + m11_16);  /* 33 add */
    /* plants/robot.py:72 (TwoLinkRobot._entries) */
    fa_real m12_18 = (p_f64[2] * c_10);  /* 34 mul */
    fa_real m12_19 = (p_f64[1] + m12_18);  /* 35 add */
    fa_real m12_20 = (p_f64[3] * c_11);  /* 36 mul */
    fa_real m12_21 = (m12_19 + m12_20);  /* 37 add */
    /* plants/robot.py:73 (TwoLinkRobot._entries) */
    fa_real v22 = (p_f64[2] * c_11);  /* 38 mul */
    fa_real v23 = (p_f64[3] * c_10);  /* 39 mul */
    fa_real v24 = (v22 - v23);  /* 40 sub */
    /* plants/robot.py:90 (TwoLinkRobot._terms) */
    fa_real torque1_25 = (-v24);  /* 45 neg */
    fa_real torque1_26 = (torque1_25 * s_f64[3]);  /* 46 mul */
    fa_real torque1_27 = (torque1_26 * s_f64[1]);  /* 47 mul */
    fa_real torque1_28 = (s_f64[1] + s_f64[3]);  /* 48 add */
    fa_real torque1_29 = (v24 * torque1_28);  /* 49 mul */
    fa_real torque1_30 = (torque1_29 * s_f64[3]);  /* 50 mul */
    fa_real torque1_31 = (torque1_27 - torque1_30);  /* 51 sub */
    /* plants/robot.py:91 (TwoLinkRobot._terms) */
    fa_real torque2_32 = (v24 * s_f64[1]);  /* 52 mul */
    fa_real torque2_33 = (torque2_32 * s_f64[1]);  /* 53 mul */
    /* plants/robot.py:92 (TwoLinkRobot._terms) */
    fa_real v34 = (m11_17 * p_f64[1]);  /* 54 mul */
    fa_real v35 = (m12_21 * m12_21);  /* 55 mul */
    fa_real v36 = (v34 - v35);  /* 56 sub */
    /* plants/robot.py:109 (TwoLinkRobot.highest_derivative) */
    fa_real w1_37 = (u[0] - torque1_31);  /* 60 sub */
    /* plants/robot.py:110 (TwoLinkRobot.highest_derivative) */
    fa_real w2_38 = (u[1] - torque2_33);  /* 64 sub */
    /* plants/robot.py:111 (TwoLinkRobot.highest_derivative) */
    fa_real v39 = (p_f64[1] * w1_37);  /* 65 mul */
    fa_real v40 = (m12_21 * w2_38);  /* 66 mul */
    fa_real v41 = (v39 - v40);  /* 67 sub */
    fa_real v42 = (-m12_21);  /* 68 neg */
    fa_real v43 = (v42 * w1_37);  /* 69 mul */
    fa_real v44 = (m11_17 * w2_38);  /* 70 mul */
    fa_real v45 = (v43 + v44);  /* 71 add */
    fa_real v46[2];  /* 72 stack */
    v46[0] = v41;
    v46[1] = v45;
    fa_real v48[2];  /* 73 div */
    for (int i0 = 0; i0 < 2; ++i0) {
        v48[i0] = (v46[i0] / v36);
    }
    /* plants/base.py:116 (chain_derivative) */
    fa_real v49[4];  /* 82 concatenate */
    v49[0] = s_f64[1];
    v49[1] = v48[0];
    v49[2] = s_f64[3];
    v49[3] = v48[1];
    /* simulation/step.py:33 (rk4) */
    fa_real k2_50 = (FA_C(0.5) * p_f64[12]);  /* 83 mul */
    fa_real k2_53[4];  /* 85 add */
    for (int i0 = 0; i0 < 4; ++i0) {
        k2_53[i0] = (s_f64[i0] + (k2_50 * v49[i0]));
    }
    /* plants/robot.py:70 (TwoLinkRobot._entries) */
    fa_real c_54 = FA_M(cos)(k2_53[2]);  /* 88 cos */
    fa_real c_55 = FA_M(sin)(k2_53[2]);  /* 91 sin */
    /* plants/robot.py:71 (TwoLinkRobot._entries) */
    fa_real m11_56 = (m11_12 * c_54);  /* 93 mul */
    fa_real m11_57 = (p_f64[0] + m11_56);  /* 94 add */
    fa_real m11_58 = (m11_15 * c_55);  /* 96 mul */
    fa_real m11_59 = (m11_57 + m11_58);  /* 97 add */
    /* plants/robot.py:72 (TwoLinkRobot._entries) */
    fa_real m12_60 = (p_f64[2] * c_54);  /* 98 mul */
    fa_real m12_61 = (p_f64[1] + m12_60);  /* 99 add */
    fa_real m12_62 = (p_f64[3] * c_55);  /* 100 mul */
    fa_real m12_63 = (m12_61 + m12_62);  /* 101 add */
    /* plants/robot.py:73 (TwoLinkRobot._entries) */
    fa_real v64 = (p_f64[2] * c_55);  /* 102 mul */
    fa_real v65 = (p_f64[3] * c_54);  /* 103 mul */
    fa_real v66 = (v64 - v65);  /* 104 sub */
    /* plants/robot.py:90 (TwoLinkRobot._terms) */
    fa_real torque1_67 = (-v66);  /* 109 neg */
    fa_real torque1_68 = (torque1_67 * k2_53[3]);  /* 110 mul */
    fa_real torque1_69 = (torque1_68 * k2_53[1]);  /* 111 mul */
    fa_real torque1_70 = (k2_53[1] + k2_53[3]);  /* 112 add */
    fa_real torque1_71 = (v66 * torque1_70);  /* 113 mul */
    fa_real torque1_72 = (torque1_71 * k2_53[3]);  /* 114 mul */
    fa_real torque1_73 = (torque1_69 - torque1_72);  /* 115 sub */
    /* plants/robot.py:91 (TwoLinkRobot._terms) */
    fa_real torque2_74 = (v66 * k2_53[1]);  /* 116 mul */
    fa_real torque2_75 = (torque2_74 * k2_53[1]);  /* 117 mul */
    /* plants/robot.py:92 (TwoLinkRobot._terms) */
    fa_real v76 = (m11_59 * p_f64[1]);  /* 118 mul */
    fa_real v77 = (m12_63 * m12_63);  /* 119 mul */
    fa_real v78 = (v76 - v77);  /* 120 sub */
    /* plants/robot.py:109 (TwoLinkRobot.highest_derivative) */
    fa_real w1_79 = (u[0] - torque1_73);  /* 124 sub */
    /* plants/robot.py:110 (TwoLinkRobot.highest_derivative) */
    fa_real w2_80 = (u[1] - torque2_75);  /* 128 sub */
    /* plants/robot.py:111 (TwoLinkRobot.highest_derivative) */
    fa_real v81 = (p_f64[1] * w1_79);  /* 129 mul */
    fa_real v82 = (m12_63 * w2_80);  /* 130 mul */
    fa_real v83 = (v81 - v82);  /* 131 sub */
    fa_real v84 = (-m12_63);  /* 132 neg */
    fa_real v85 = (v84 * w1_79);  /* 133 mul */
    fa_real v86 = (m11_59 * w2_80);  /* 134 mul */
    fa_real v87 = (v85 + v86);  /* 135 add */
    fa_real v88[2];  /* 136 stack */
    v88[0] = v83;
    v88[1] = v87;
    fa_real v90[2];  /* 137 div */
    for (int i0 = 0; i0 < 2; ++i0) {
        v90[i0] = (v88[i0] / v78);
    }
    /* plants/base.py:116 (chain_derivative) */
    fa_real v91[4];  /* 146 concatenate */
    v91[0] = k2_53[1];
    v91[1] = v90[0];
    v91[2] = k2_53[3];
    v91[3] = v90[1];
    /* simulation/step.py:34 (rk4) */
    fa_real k3_94[4];  /* 149 add */
    for (int i0 = 0; i0 < 4; ++i0) {
        k3_94[i0] = (s_f64[i0] + (k2_50 * v91[i0]));
    }
    /* plants/robot.py:70 (TwoLinkRobot._entries) */
    fa_real c_95 = FA_M(cos)(k3_94[2]);  /* 152 cos */
    fa_real c_96 = FA_M(sin)(k3_94[2]);  /* 155 sin */
    /* plants/robot.py:71 (TwoLinkRobot._entries) */
    fa_real m11_97 = (m11_12 * c_95);  /* 157 mul */
    fa_real m11_98 = (p_f64[0] + m11_97);  /* 158 add */
    fa_real m11_99 = (m11_15 * c_96);  /* 160 mul */
    fa_real m11_100 = (m11_98 + m11_99);  /* 161 add */
    /* plants/robot.py:72 (TwoLinkRobot._entries) */
    fa_real m12_101 = (p_f64[2] * c_95);  /* 162 mul */
    fa_real m12_102 = (p_f64[1] + m12_101);  /* 163 add */
    fa_real m12_103 = (p_f64[3] * c_96);  /* 164 mul */
    fa_real m12_104 = (m12_102 + m12_103);  /* 165 add */
    /* plants/robot.py:73 (TwoLinkRobot._entries) */
    fa_real v105 = (p_f64[2] * c_96);  /* 166 mul */
    fa_real v106 = (p_f64[3] * c_95);  /* 167 mul */
    fa_real v107 = (v105 - v106);  /* 168 sub */
    /* plants/robot.py:90 (TwoLinkRobot._terms) */
    fa_real torque1_108 = (-v107);  /* 173 neg */
    fa_real torque1_109 = (torque1_108 * k3_94[3]);  /* 174 mul */
    fa_real torque1_110 = (torque1_109 * k3_94[1]);  /* 175 mul */
    fa_real torque1_111 = (k3_94[1] + k3_94[3]);  /* 176 add */
    fa_real torque1_112 = (v107 * torque1_111);  /* 177 mul */
    fa_real torque1_113 = (torque1_112 * k3_94[3]);  /* 178 mul */
    fa_real torque1_114 = (torque1_110 - torque1_113);  /* 179 sub */
    /* plants/robot.py:91 (TwoLinkRobot._terms) */
    fa_real torque2_115 = (v107 * k3_94[1]);  /* 180 mul */
    fa_real torque2_116 = (torque2_115 * k3_94[1]);  /* 181 mul */
    /* plants/robot.py:92 (TwoLinkRobot._terms) */
    fa_real v117 = (m11_100 * p_f64[1]);  /* 182 mul */
    fa_real v118 = (m12_104 * m12_104);  /* 183 mul */
    fa_real v119 = (v117 - v118);  /* 184 sub */
    /* plants/robot.py:109 (TwoLinkRobot.highest_derivative) */
    fa_real w1_120 = (u[0] - torque1_114);  /* 188 sub */
    /* plants/robot.py:110 (TwoLinkRobot.highest_derivative) */
    fa_real w2_121 = (u[1] - torque2_116);  /* 192 sub */
    /* plants/robot.py:111 (TwoLinkRobot.highest_derivative) */
    fa_real v122 = (p_f64[1] * w1_120);  /* 193 mul */
    fa_real v123 = (m12_104 * w2_121);  /* 194 mul */
    fa_real v124 = (v122 - v123);  /* 195 sub */
    fa_real v125 = (-m12_104);  /* 196 neg */
    fa_real v126 = (v125 * w1_120);  /* 197 mul */
    fa_real v127 = (m11_100 * w2_121);  /* 198 mul */
    fa_real v128 = (v126 + v127);  /* 199 add */
    fa_real v129[2];  /* 200 stack */
    v129[0] = v124;
    v129[1] = v128;
    fa_real v131[2];  /* 201 div */
    for (int i0 = 0; i0 < 2; ++i0) {
        v131[i0] = (v129[i0] / v119);
    }
    /* plants/base.py:116 (chain_derivative) */
    fa_real v132[4];  /* 210 concatenate */
    v132[0] = k3_94[1];
    v132[1] = v131[0];
    v132[2] = k3_94[3];
    v132[3] = v131[1];
    /* simulation/step.py:35 (rk4) */
    fa_real k4_135[4];  /* 212 add */
    for (int i0 = 0; i0 < 4; ++i0) {
        k4_135[i0] = (s_f64[i0] + (p_f64[12] * v132[i0]));
    }
    /* plants/robot.py:70 (TwoLinkRobot._entries) */
    fa_real c_136 = FA_M(cos)(k4_135[2]);  /* 215 cos */
    fa_real c_137 = FA_M(sin)(k4_135[2]);  /* 218 sin */
    /* plants/robot.py:71 (TwoLinkRobot._entries) */
    fa_real m11_138 = (m11_12 * c_136);  /* 220 mul */
    fa_real m11_139 = (p_f64[0] + m11_138);  /* 221 add */
    fa_real m11_140 = (m11_15 * c_137);  /* 223 mul */
    fa_real m11_141 = (m11_139 + m11_140);  /* 224 add */
    /* plants/robot.py:72 (TwoLinkRobot._entries) */
    fa_real m12_142 = (p_f64[2] * c_136);  /* 225 mul */
    fa_real m12_143 = (p_f64[1] + m12_142);  /* 226 add */
    fa_real m12_144 = (p_f64[3] * c_137);  /* 227 mul */
    fa_real m12_145 = (m12_143 + m12_144);  /* 228 add */
    /* plants/robot.py:73 (TwoLinkRobot._entries) */
    fa_real v146 = (p_f64[2] * c_137);  /* 229 mul */
    fa_real v147 = (p_f64[3] * c_136);  /* 230 mul */
    fa_real v148 = (v146 - v147);  /* 231 sub */
    /* plants/robot.py:90 (TwoLinkRobot._terms) */
    fa_real torque1_149 = (-v148);  /* 236 neg */
    fa_real torque1_150 = (torque1_149 * k4_135[3]);  /* 237 mul */
    fa_real torque1_151 = (torque1_150 * k4_135[1]);  /* 238 mul */
    fa_real torque1_152 = (k4_135[1] + k4_135[3]);  /* 239 add */
    fa_real torque1_153 = (v148 * torque1_152);  /* 240 mul */
    fa_real torque1_154 = (torque1_153 * k4_135[3]);  /* 241 mul */
    fa_real torque1_155 = (torque1_151 - torque1_154);  /* 242 sub */
    /* plants/robot.py:91 (TwoLinkRobot._terms) */
    fa_real torque2_156 = (v148 * k4_135[1]);  /* 243 mul */
    fa_real torque2_157 = (torque2_156 * k4_135[1]);  /* 244 mul */
    /* plants/robot.py:92 (TwoLinkRobot._terms) */
    fa_real v158 = (m11_141 * p_f64[1]);  /* 245 mul */
    fa_real v159 = (m12_145 * m12_145);  /* 246 mul */
    fa_real v160 = (v158 - v159);  /* 247 sub */
    /* plants/robot.py:109 (TwoLinkRobot.highest_derivative) */
    fa_real w1_161 = (u[0] - torque1_155);  /* 251 sub */
    /* plants/robot.py:110 (TwoLinkRobot.highest_derivative) */
    fa_real w2_162 = (u[1] - torque2_157);  /* 255 sub */
    /* plants/robot.py:111 (TwoLinkRobot.highest_derivative) */
    fa_real v163 = (p_f64[1] * w1_161);  /* 256 mul */
    fa_real v164 = (m12_145 * w2_162);  /* 257 mul */
    fa_real v165 = (v163 - v164);  /* 258 sub */
    fa_real v166 = (-m12_145);  /* 259 neg */
    fa_real v167 = (v166 * w1_161);  /* 260 mul */
    fa_real v168 = (m11_141 * w2_162);  /* 261 mul */
    fa_real v169 = (v167 + v168);  /* 262 add */
    fa_real v170[2];  /* 263 stack */
    v170[0] = v165;
    v170[1] = v169;
    fa_real v172[2];  /* 264 div */
    for (int i0 = 0; i0 < 2; ++i0) {
        v172[i0] = (v170[i0] / v160);
    }
    /* plants/base.py:116 (chain_derivative) */
    fa_real v173[4];  /* 273 concatenate */
    v173[0] = k4_135[1];
    v173[1] = v172[0];
    v173[2] = k4_135[3];
    v173[3] = v172[1];
    /* simulation/step.py:36 (rk4) */
    fa_real v174 = (p_f64[12] / FA_C(6.0));  /* 274 div */
    /* the results */
    for (int i0 = 0; i0 < 4; ++i0) {
        next_f64[i0] = (s_f64[i0] + (v174 * (((v49[i0] + (FA_C(2.0) * v91[i0])) + (FA_C(2.0) * v132[i0])) + v173[i0])));
    }
}

static const fa_real fa_robot_deadzone_plant_default_f64[13] = {
    FA_C(3.34), FA_C(0.97), FA_C(1.0392304845413265), FA_C(0.5999999999999999), FA_C(3.0), FA_C(3.0),
    FA_C((-2.25)), FA_C((-2.25)), FA_C(2.0), FA_C(2.0), FA_C(2.0), FA_C(2.0),
    FA_C(0.0001)
};
static const fa_real fa_robot_deadzone_plant_init_f64[4] = {
    FA_C(0.5), FA_C(0.0), FA_C(0.5), FA_C(0.0)
};

void fa_robot_deadzone_plant_params_default(fa_robot_deadzone_plant_params *params)
{
    memcpy(params->f64, fa_robot_deadzone_plant_default_f64, sizeof params->f64);
}

void fa_robot_deadzone_plant_init(fa_robot_deadzone_plant_state *state)
{
    memcpy(state->f64, fa_robot_deadzone_plant_init_f64, sizeof state->f64);
}

void fa_robot_deadzone_plant_step(fa_robot_deadzone_plant_state *state, const fa_robot_deadzone_plant_params *params, const fa_real *v, fa_real *u)
{
    fa_robot_deadzone_plant_state next;
    fa_robot_deadzone_plant_law(params->f64, state->f64, v, u, next.f64);
    *state = next;
}

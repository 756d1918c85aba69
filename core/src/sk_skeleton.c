/*
 * sk_skeleton.c - model validation, scaling, lookup and forward kinematics.
 *
 * Segments are ordered parent-before-child (checked by sk_model_validate),
 * so forward kinematics is one bounded loop over the segment array.
 */
#include "skeltrack/sk_skeleton.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

static bool name_ok(const char *name)
{
    const void *nul = memchr(name, 0, SK_NAME_LEN);
    return (nul != NULL) && (name[0] != '\0');
}

static bool limits_ok(const sk_segment_t *s)
{
    return sk_vec3_isfinite(s->lim_lo_rad) && sk_vec3_isfinite(s->lim_hi_rad) &&
           (s->lim_lo_rad.x <= s->lim_hi_rad.x) && (s->lim_lo_rad.y <= s->lim_hi_rad.y) &&
           (s->lim_lo_rad.z <= s->lim_hi_rad.z);
}

static bool segment_ok(const sk_model_t *m, uint32_t i)
{
    const sk_role_t last_role = SK_ROLE_OTHER;
    const sk_segment_t *s = &m->seg[i];
    bool ok = name_ok(s->name) && limits_ok(s) && sk_vec3_isfinite(s->offset_m) &&
              sk_vec3_isfinite(s->end_m) && (s->radius_m > 0.0f) && (s->radius_m < 10.0f) &&
              (s->role <= (uint8_t)last_role) && (s->side >= -1) && (s->side <= 1) &&
              (s->limb_level <= 3U);
    if (ok) {
        if (i == 0U) {
            ok = (s->parent == -1);
        } else {
            ok = (s->parent >= 0) && ((uint32_t)s->parent < i);
        }
    }
    return ok;
}

sk_status_t sk_model_validate(const sk_model_t *m)
{
    const sk_body_t last_body = SK_BODY_QUADRUPED;
    sk_status_t st = SK_OK;
    uint32_t i;
    uint32_t j;
    if (m == NULL) {
        st = SK_E_ARG;
    } else if ((m->n_segments == 0U) || (m->n_segments > SK_MAX_SEGMENTS) || (m->n_joints == 0U) ||
               (m->n_joints > SK_MAX_JOINTS)) {
        st = SK_E_CAPACITY;
    } else if (!name_ok(m->name) || !(m->height_m > 0.0f) || !(m->height_m < 100.0f) ||
               (m->body > (uint32_t)last_body)) {
        st = SK_E_FORMAT;
    } else {
        /* counts and header fine: check segments and joints below */
    }
    /* st first: it guards m == NULL and bad counts before m is read */
    for (i = 0U; (st == SK_OK) && (i < m->n_segments); i++) {
        if (!segment_ok(m, i)) {
            st = SK_E_FORMAT;
        }
        for (j = 0U; (j < i) && (st == SK_OK); j++) {
            if (strncmp(m->seg[i].name, m->seg[j].name, SK_NAME_LEN) == 0) {
                st = SK_E_FORMAT;
            }
        }
    }
    for (i = 0U; (st == SK_OK) && (i < m->n_joints); i++) {
        const sk_joint_t *jt = &m->joint[i];
        if (!name_ok(jt->name) || (jt->segment < 0) || ((uint32_t)jt->segment >= m->n_segments) ||
            !sk_vec3_isfinite(jt->local_m)) {
            st = SK_E_FORMAT;
        }
        for (j = 0U; (j < i) && (st == SK_OK); j++) {
            if (strncmp(jt->name, m->joint[j].name, SK_NAME_LEN) == 0) {
                st = SK_E_FORMAT;
            }
        }
    }
    return st;
}

sk_status_t sk_model_scale(const sk_model_t *in, float height_m, sk_model_t *out)
{
    sk_status_t st;
    if ((in == NULL) || (out == NULL) || !(height_m > 0.01f) || !(height_m <= 10.0f)) {
        st = SK_E_ARG;
    } else {
        st = sk_model_validate(in);
    }
    if (st == SK_OK) {
        float k = height_m / in->height_m; /* validated: in->height_m > 0 */
        uint32_t i;
        if (out != in) {
            *out = *in;
        }
        for (i = 0U; i < out->n_segments; i++) {
            out->seg[i].offset_m = sk_vec3_scale(out->seg[i].offset_m, k);
            out->seg[i].end_m = sk_vec3_scale(out->seg[i].end_m, k);
            out->seg[i].radius_m *= k;
        }
        for (i = 0U; i < out->n_joints; i++) {
            out->joint[i].local_m = sk_vec3_scale(out->joint[i].local_m, k);
        }
        out->height_m = height_m;
    }
    return st;
}

int32_t sk_model_find_segment(const sk_model_t *m, const char *name)
{
    int32_t r = -1;
    if ((m != NULL) && (name != NULL)) {
        uint32_t i;
        for (i = 0U; (i < m->n_segments) && (i < SK_MAX_SEGMENTS) && (r < 0); i++) {
            if (strncmp(m->seg[i].name, name, SK_NAME_LEN) == 0) {
                r = (int32_t)i;
            }
        }
    }
    return r;
}

int32_t sk_model_find_joint(const sk_model_t *m, const char *name)
{
    int32_t r = -1;
    if ((m != NULL) && (name != NULL)) {
        uint32_t i;
        for (i = 0U; (i < m->n_joints) && (i < SK_MAX_JOINTS) && (r < 0); i++) {
            if (strncmp(m->joint[i].name, name, SK_NAME_LEN) == 0) {
                r = (int32_t)i;
            }
        }
    }
    return r;
}

void sk_pose_rest(const sk_model_t *m, sk_pose_t *pose)
{
    if ((m != NULL) && (pose != NULL)) {
        uint32_t i;
        pose->root_m = m->seg[0].offset_m;
        for (i = 0U; i < SK_MAX_SEGMENTS; i++) {
            pose->q[i] = sk_quat_identity();
        }
    }
}

sk_status_t sk_fk(const sk_model_t *m, const sk_pose_t *pose, sk_frames_t *out)
{
    sk_status_t st = SK_OK;
    uint32_t i;
    uint32_t n = 0U;
    if ((m == NULL) || (pose == NULL) || (out == NULL)) {
        st = SK_E_ARG;
    } else if ((m->n_segments == 0U) || (m->n_segments > SK_MAX_SEGMENTS)) {
        st = SK_E_CAPACITY;
    } else {
        n = m->n_segments;
    }
    /* n stays 0 on the errors above, so the loop is skipped */
    for (i = 0U; i < n; i++) {
        sk_quat_t q;
        if (sk_quat_normalize(pose->q[i], &q) != SK_OK) {
            st = (isfinite(pose->q[i].w + pose->q[i].x + pose->q[i].y + pose->q[i].z) == 0) ? SK_E_NONFINITE
                                                                                              : SK_E_SINGULAR;
        }
        if (i == 0U) {
            out->rot[0] = q;
            out->pos_m[0] = pose->root_m;
            if (!sk_vec3_isfinite(pose->root_m)) {
                out->pos_m[0] = m->seg[0].offset_m;
                st = SK_E_NONFINITE;
            }
        } else {
            /* validated models have 0 <= parent < i; guard anyway */
            int32_t p = m->seg[i].parent;
            uint32_t pi = ((p >= 0) && ((uint32_t)p < i)) ? (uint32_t)p : 0U;
            out->rot[i] = sk_quat_mul(out->rot[pi], q);
            (void)sk_quat_normalize(out->rot[i], &out->rot[i]);
            out->pos_m[i] = sk_vec3_add(out->pos_m[pi], sk_mat3_mulv(out->rmat[pi], m->seg[i].offset_m));
        }
        out->rmat[i] = sk_quat_to_mat3(out->rot[i]);
    }
    return st;
}

sk_vec3_t sk_frames_point(const sk_frames_t *f, uint32_t seg, sk_vec3_t local_m)
{
    uint32_t s = (seg < SK_MAX_SEGMENTS) ? seg : 0U;
    return sk_vec3_add(f->pos_m[s], sk_mat3_mulv(f->rmat[s], local_m));
}

void sk_frames_bone(const sk_model_t *m, const sk_frames_t *f, uint32_t seg, sk_vec3_t *base,
                    sk_vec3_t *end)
{
    uint32_t s = (seg < SK_MAX_SEGMENTS) ? seg : 0U;
    if (base != NULL) {
        *base = f->pos_m[s];
    }
    if (end != NULL) {
        *end = sk_frames_point(f, s, m->seg[s].end_m);
    }
}

sk_status_t sk_fk_joints(const sk_model_t *m, const sk_frames_t *f, sk_vec3_t *joints_m)
{
    sk_status_t st = SK_OK;
    if ((m == NULL) || (f == NULL) || (joints_m == NULL)) {
        st = SK_E_ARG;
    } else {
        uint32_t i;
        for (i = 0U; (i < m->n_joints) && (i < SK_MAX_JOINTS); i++) {
            int32_t s = m->joint[i].segment;
            uint32_t su = ((s >= 0) && ((uint32_t)s < m->n_segments)) ? (uint32_t)s : 0U;
            joints_m[i] = sk_frames_point(f, su, m->joint[i].local_m);
        }
    }
    return st;
}

static float clamp_axis(float *v, float lo, float hi)
{
    float out = 0.0f;
    if ((lo > -SK_LIMIT_FREE_RAD) || (hi < SK_LIMIT_FREE_RAD)) {
        if (*v < lo) {
            out = lo - *v;
            *v = lo;
        } else if (*v > hi) {
            out = *v - hi;
            *v = hi;
        } else {
            /* inside */
        }
    }
    return out;
}

float sk_model_clamp_rotvec(const sk_model_t *m, uint32_t seg, sk_vec3_t *rv)
{
    float out = 0.0f;
    if ((m != NULL) && (rv != NULL) && (seg < m->n_segments) && (seg < SK_MAX_SEGMENTS)) {
        const sk_segment_t *s = &m->seg[seg];
        out += clamp_axis(&rv->x, s->lim_lo_rad.x, s->lim_hi_rad.x);
        out += clamp_axis(&rv->y, s->lim_lo_rad.y, s->lim_hi_rad.y);
        out += clamp_axis(&rv->z, s->lim_lo_rad.z, s->lim_hi_rad.z);
    }
    return out;
}

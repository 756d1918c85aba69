/*
 * cmd_models.c - `skeltrack models [NAME|FILE]`: the built-in skeleton
 * models (one line each), or one model in full: every segment with its
 * parent, bone length, radius, joint limits and role, and every joint with
 * its world position in the rest pose. --write FILE writes it as a model
 * file (docs/model-format.md), its bones scaled by role with --scale.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "modelfile.h"
#include "skeltrack/sk_skeleton.h"

static void models_help(FILE *f)
{
    fprintf(f,
            "usage: skeltrack models [NAME|FILE] [--write OUT.model [--scale ROLE=F]...]\n"
            "\n"
            "Without an argument: one line per built-in model,\n"
            "  model: NAME body=biped|quadruped segments=N dof=3+3N joints=J height_m=H\n"
            "With a built-in NAME or a model FILE: the model in full,\n"
            "  model/body/height_m/segments/dof/joints lines, then\n"
            "  segment: I NAME parent=P length_m=L radius_m=R lim_lo_deg=X,Y,Z\n"
            "           lim_hi_deg=X,Y,Z role=ROLE side=left|right|mid level=K\n"
            "  joint: I NAME segment=S x=X y=Y z=Z   (world, rest pose, metres, z up)\n"
            "--write OUT.model writes the model as a model file (docs/model-format.md) instead;\n"
            "--scale ROLE=F (repeatable; ROLE trunk neck head forelimb hindlimb tail other)\n"
            "scales the bones of that role by F in (0.2, 5) first: bone ends, the joints on\n"
            "them and the bases of their children; the rest pose's lowest point stays where\n"
            "it was; radii, limits and the reference height are kept (docs/model-format.md).\n"
            "Exit status: 0 ok, 1 unknown model, bad model file or write error, 2 usage.\n");
}

static const char *role_name(unsigned role)
{
    static const char *const names[] = {"trunk", "neck", "head", "forelimb",
                                        "hindlimb", "tail", "other"};
    return role < sizeof names / sizeof names[0] ? names[role] : "unknown";
}

static const char *body_name(unsigned body)
{
    return body == (unsigned)SK_BODY_QUADRUPED ? "quadruped" : "biped";
}

static double deg(float rad)
{
    return (double)rad * 180.0 / 3.14159265358979323846;
}

/* Print-ready value: tiny magnitudes become +0 so "-0.000" never appears. */
static double clean(float v)
{
    return fabs((double)v) < 0.0005 ? 0.0 : (double)v;
}

static void print_list(void)
{
    uint32_t i, n = sk_model_builtin_count();
    printf("models: %u\n", (unsigned)n);
    for (i = 0; i < n; i++) {
        const sk_model_t *m = sk_model_builtin_at(i);
        if (m == NULL) {
            continue;
        }
        printf("model: %s body=%s segments=%u dof=%u joints=%u height_m=%.3f\n", m->name,
               body_name(m->body), (unsigned)m->n_segments, 3U + 3U * (unsigned)m->n_segments,
               (unsigned)m->n_joints, (double)m->height_m);
    }
}

static int print_model(const char *what, const sk_model_t *m)
{
    static sk_pose_t pose;
    static sk_frames_t fr;
    static sk_vec3_t joints[SK_MAX_JOINTS];
    uint32_t i;
    sk_status_t st;

    if (m->n_segments < 1U || m->n_segments > SK_MAX_SEGMENTS || m->n_joints > SK_MAX_JOINTS) {
        cli_error("%s: model counts out of range", what);
        return 1;
    }
    sk_pose_rest(m, &pose);
    st = sk_fk(m, &pose, &fr);
    if (st != SK_OK) {
        cli_error("%s: forward kinematics failed (status %d)", what, (int)st);
        return 1;
    }
    st = sk_fk_joints(m, &fr, joints);
    if (st != SK_OK) {
        cli_error("%s: joint positions failed (status %d)", what, (int)st);
        return 1;
    }
    printf("model: %s\n", m->name);
    printf("body: %s\n", body_name(m->body));
    printf("height_m: %.3f\n", (double)m->height_m);
    printf("segments: %u\n", (unsigned)m->n_segments);
    printf("dof: %u\n", 3U + 3U * (unsigned)m->n_segments);
    printf("joints: %u\n", (unsigned)m->n_joints);
    for (i = 0; i < m->n_segments; i++) {
        const sk_segment_t *s = &m->seg[i];
        double len = sqrt((double)s->end_m.x * s->end_m.x + (double)s->end_m.y * s->end_m.y +
                          (double)s->end_m.z * s->end_m.z);
        const char *parent = (s->parent >= 0 && (uint32_t)s->parent < m->n_segments)
                                 ? m->seg[s->parent].name
                                 : "-";
        printf("segment: %u %s parent=%s length_m=%.3f radius_m=%.3f", (unsigned)i, s->name,
               parent, len, (double)s->radius_m);
        printf(" lim_lo_deg=%.0f,%.0f,%.0f lim_hi_deg=%.0f,%.0f,%.0f", deg(s->lim_lo_rad.x),
               deg(s->lim_lo_rad.y), deg(s->lim_lo_rad.z), deg(s->lim_hi_rad.x),
               deg(s->lim_hi_rad.y), deg(s->lim_hi_rad.z));
        printf(" role=%s side=%s level=%u\n", role_name(s->role),
               s->side > 0 ? "left" : (s->side < 0 ? "right" : "mid"), (unsigned)s->limb_level);
    }
    for (i = 0; i < m->n_joints; i++) {
        const sk_joint_t *j = &m->joint[i];
        const char *seg = (j->segment >= 0 && (uint32_t)j->segment < m->n_segments)
                              ? m->seg[j->segment].name
                              : "?";
        printf("joint: %u %s segment=%s x=%.3f y=%.3f z=%.3f\n", (unsigned)i, j->name, seg,
               clean(joints[i].x), clean(joints[i].y), clean(joints[i].z));
    }
    return 0;
}

/* "ROLE=F" into factor[role]; 0 ok, -1 bad. */
static int parse_scale(const char *arg, float factor[SK_ROLE_OTHER + 1])
{
    const char *eq = strchr(arg, '=');
    char *end = NULL;
    double v;
    size_t n;
    int r;
    if (eq == NULL) {
        return -1;
    }
    n = (size_t)(eq - arg);
    v = strtod(eq + 1, &end);
    if (end == eq + 1 || *end != 0 || !(v > 0.2 && v < 5.0)) {
        return -1;
    }
    for (r = 0; r <= (int)SK_ROLE_OTHER; r++) {
        if (strlen(role_name((unsigned)r)) == n && strncmp(arg, role_name((unsigned)r), n) == 0) {
            factor[r] = (float)v;
            return 0;
        }
    }
    return -1;
}

int cmd_models(int argc, char **argv)
{
    static sk_model_t model;
    const char *what = NULL;
    const char *out = NULL;
    float factor[SK_ROLE_OTHER + 1] = {1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f};
    int n_scale = 0;
    char err[256];
    int i;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            models_help(stdout);
            return 0;
        } else if (strcmp(argv[i], "--write") == 0) {
            if (i + 1 >= argc) {
                cli_error("models: --write needs a file name");
                return 2;
            }
            out = argv[++i];
        } else if (strcmp(argv[i], "--scale") == 0) {
            if (i + 1 >= argc || parse_scale(argv[i + 1], factor) != 0) {
                cli_error("models: --scale needs ROLE=F, ROLE one of trunk neck head forelimb hindlimb "
                          "tail other and F in (0.2, 5)");
                return 2;
            }
            i++;
            n_scale++;
        } else if (argv[i][0] == '-' && argv[i][1] != 0) {
            cli_error("models: unknown option '%s' (try skeltrack models --help)", argv[i]);
            return 2;
        } else if (what == NULL) {
            what = argv[i];
        } else {
            cli_error("models: more than one model given ('%s')", argv[i]);
            return 2;
        }
    }
    if (n_scale > 0 && out == NULL) {
        cli_error("models: --scale applies to --write only");
        return 2;
    }
    if (what == NULL) {
        if (out != NULL) {
            cli_error("models: --write needs a model NAME or FILE");
            return 2;
        }
        print_list();
        return 0;
    }
    err[0] = 0;
    if (model_load_any(what, &model, err, sizeof err) != 0) {
        cli_error("%s: %s", what, err[0] != 0 ? err : "unknown model");
        return 1;
    }
    if (out != NULL) {
        if (n_scale > 0 && model_scale_roles(&model, factor, err, sizeof err) != 0) {
            cli_error("%s: %s", what, err);
            return 1;
        }
        if (modelfile_write(out, &model, err, sizeof err) != 0) {
            cli_error("%s: %s", out, err[0] != 0 ? err : "write failed");
            return 1;
        }
        return 0;
    }
    return print_model(what, &model);
}

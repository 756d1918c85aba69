/*
 * cli.h - the subcommands of build/skeltrack. Each lives in its own
 * sim/cmd_<name>.c and returns the process exit status (0 ok, 1 bad input or
 * failure with a one-line reason already printed on stderr, 2 usage).
 */
#ifndef SKELTRACK_SIM_CLI_H
#define SKELTRACK_SIM_CLI_H

int cmd_info(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_models(int argc, char **argv);
int cmd_synth(int argc, char **argv);
int cmd_track(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_serve(int argc, char **argv);
int cmd_replay(int argc, char **argv);
int cmd_evalinit(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_view(int argc, char **argv);

/* Print "skeltrack: <msg>\n" on stderr (one line; msg has no newline). */
void cli_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
/* Inside an argv loop with locals i, a (the option) and v (argv[i + 1] or
 * NULL): take the option's value or fail with a one-line usage error. */
#define CLI_NEEDV(cmd)                                       \
    do {                                                     \
        if (!v) {                                            \
            cli_error("%s: %s needs a value", (cmd), a);     \
            return 2;                                        \
        }                                                    \
        i++;                                                 \
    } while (0)

#endif
    ;

/* Inside an argv loop with locals i, a (the option) and v (argv[i + 1] or
 * NULL): take the option's value or fail with a one-line usage error. */
#define CLI_NEEDV(cmd)                                       \
    do {                                                     \
        if (!v) {                                            \
            cli_error("%s: %s needs a value", (cmd), a);     \
            return 2;                                        \
        }                                                    \
        i++;                                                 \
    } while (0)

#endif

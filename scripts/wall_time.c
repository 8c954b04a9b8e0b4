/* Whole-process wall time of `flexarm run`, several binaries interleaved run by run.
 *
 *   cc -O2 -o /tmp/wall_time scripts/wall_time.c
 *   /tmp/wall_time ROUNDS PREP BIN1 OUT1 [BIN2 OUT2 ...] > times.txt
 *   python3 scripts/wall_time_stats.py times.txt NAME1 NAME2 ...
 *
 * Each round runs every BINi once, in turn, as
 * `BINi run scenarios/joint_inversion.toml --out OUTi --force` (stdout and stderr to /dev/null,
 * from the current directory), timed from posix_spawn to wait4 with CLOCK_MONOTONIC, and prints
 * one line per run: the binary's index, the wall time and the CPU time (user + system of all
 * its threads, from wait4's rusage), both in microseconds. Give each binary its own OUTi, so
 * that each replaces its own previous output. With PREP = 1, BIN1 is first run untimed into
 * OUTi before each timed run: when BIN1 syncs its files (as flexarm before commit fsync-cut
 * did), the directory that the timed run replaces is then on disk, not just in the page cache.
 */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

static double now_us(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e6 + t.tv_nsec / 1e3;
}

static int run(char *bin, char *out, posix_spawn_file_actions_t *fa, double *cpu) {
    char *argv[] = {bin, "run", "scenarios/joint_inversion.toml", "--out", out, "--force", NULL};
    pid_t pid;
    if (posix_spawn(&pid, bin, fa, NULL, argv, environ) != 0) {
        perror("posix_spawn");
        return -1;
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "%s failed\n", bin);
        return -1;
    }
    *cpu = ru.ru_utime.tv_sec * 1e6 + ru.ru_utime.tv_usec + ru.ru_stime.tv_sec * 1e6 +
           ru.ru_stime.tv_usec;
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 5 || (argc - 3) % 2 != 0) {
        fprintf(stderr, "usage: %s ROUNDS PREP BIN1 OUT1 [BIN2 OUT2 ...]\n", argv[0]);
        return 2;
    }
    int rounds = atoi(argv[1]), prep = atoi(argv[2]), n = (argc - 3) / 2;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    for (int r = 0; r < rounds; r++) {
        for (int b = 0; b < n; b++) {
            char *bin = argv[3 + 2 * b], *out = argv[4 + 2 * b];
            double cpu;
            if (prep && run(argv[3], out, &fa, &cpu) != 0) return 1;
            double t0 = now_us();
            if (run(bin, out, &fa, &cpu) != 0) return 1;
            double t1 = now_us();
            printf("%d %.0f %.0f\n", b, t1 - t0, cpu);
            fflush(stdout);
        }
    }
    return 0;
}

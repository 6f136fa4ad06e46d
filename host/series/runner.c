/* runner.c - fork/exec of the jobs, N at a time, resumable (see runner.h). */
#include "runner.h"
#include <dirent.h>     /* opendir, readdir */
#include <errno.h>      /* errno, EINTR */
#include <fcntl.h>      /* open */
#include <stdio.h>      /* snprintf, rename */
#include <stdlib.h>     /* calloc, free */
#include <string.h>     /* strerror */
#include <sys/stat.h>   /* stat, mkdir */
#include <sys/types.h>  /* pid_t */
#include <sys/wait.h>   /* waitpid */
#include <unistd.h>     /* fork, execv, dup2, readlink */
#include "host/common/outfile.h" /* make_dirs */

int runner_self_exe(char *buf, size_t n)
{
    const ssize_t len = readlink("/proc/self/exe", buf, n - 1);
    if (len <= 0 || (size_t)len >= n - 1)
        return -1;
    buf[len] = '\0';
    return 0;
}

bool runner_job_done(const char *dir)
{
    struct stat st;
    return stat(dir, &st) == 0 && S_ISDIR(st.st_mode);
}

/* What a stopped run left in DIR.part (its files, its vtk/ snapshots): gone
 * before the rerun, so that a finished directory holds one run's files only. */
static void clear_part(const char *part, int depth)
{
    DIR *d = opendir(part);
    if (d == NULL)
        return;
    for (struct dirent *e; (e = readdir(d)) != NULL;) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char path[4400];
        snprintf(path, sizeof path, "%s/%s", part, e->d_name);
        struct stat st;
        if (lstat(path, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode) && depth == 0) {
            clear_part(path, 1);
            rmdir(path);
        } else if (!S_ISDIR(st.st_mode)) {
            unlink(path);
        }
    }
    closedir(d);
}

/* The child: its output into DIR.part/run.log, then the program. */
static pid_t start(const char *exe, const runner_job_t *job, char *err, size_t err_len)
{
    char part[4200], log[4300];
    snprintf(part, sizeof part, "%s.part", job->dir);
    snprintf(log, sizeof log, "%s/run.log", part);
    clear_part(part, 0);
    if (make_dirs(part) != 0) {
        snprintf(err, err_len, "%.400s: %s", part, strerror(errno));
        return -1;
    }
    const int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        snprintf(err, err_len, "%.400s: %s", log, strerror(errno));
        return -1;
    }
    const pid_t pid = fork();
    if (pid == 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        const int devnull = open("/dev/null", O_RDONLY);
        if (devnull >= 0)
            dup2(devnull, STDIN_FILENO);
        /* argv[0] of the child is the program, then the job's arguments */
        size_t n = 0;
        while (job->argv[n])
            n++;
        char **argv = calloc(n + 2, sizeof *argv);
        if (argv != NULL) {
            argv[0] = (char *)exe;
            for (size_t i = 0; i < n; i++)
                argv[i + 1] = job->argv[i];
            execv(exe, argv);
        }
        _exit(127);
    }
    close(fd);
    if (pid < 0)
        snprintf(err, err_len, "fork: %s", strerror(errno));
    return pid;
}

/* A child ended: its directory renamed into place, or the failure kept. */
static void finish(const runner_job_t *job, int status, runner_result_t *res)
{
    char part[4200];
    snprintf(part, sizeof part, "%s.part", job->dir);
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (ok && rename(part, job->dir) == 0) {
        res->ran++;
        return;
    }
    res->failed++;
    if (res->first_failure[0] == '\0') {
        if (ok)
            snprintf(res->first_failure, sizeof res->first_failure, "%.400s: rename: %s", part, strerror(errno));
        else if (WIFEXITED(status))
            snprintf(res->first_failure, sizeof res->first_failure,
                     "%.200s: tensile run exited %d (its output: %.200s/run.log)", job->dir, WEXITSTATUS(status), part);
        else
            snprintf(res->first_failure, sizeof res->first_failure, "%.400s: tensile run killed by signal %d",
                     job->dir, WTERMSIG(status));
    }
}

int runner_run(const char *exe, const runner_job_t *jobs, size_t n, int parallel,
               void (*progress)(void *ctx, size_t finished, size_t total), void *ctx, int (*stop)(void),
               runner_result_t *res)
{
    memset(res, 0, sizeof *res);
    if (parallel < 1)
        parallel = 1;
    pid_t *pids = calloc((size_t)parallel, sizeof *pids);
    size_t *which = calloc((size_t)parallel, sizeof *which);
    if (pids == NULL || which == NULL) {
        free(pids);
        free(which);
        snprintf(res->first_failure, sizeof res->first_failure, "out of memory");
        return -1;
    }
    size_t next = 0, finished = 0, todo = 0;
    for (size_t i = 0; i < n; i++)
        if (runner_job_done(jobs[i].dir))
            res->done_before++;
    todo = n - res->done_before;
    int running = 0;
    for (;;) {
        /* fill the free slots */
        while (running < parallel && next < n && !(stop && stop())) {
            if (runner_job_done(jobs[next].dir)) {
                next++;
                continue;
            }
            char err[512];
            const pid_t pid = start(exe, &jobs[next], err, sizeof err);
            if (pid < 0) {
                res->failed++;
                if (res->first_failure[0] == '\0')
                    snprintf(res->first_failure, sizeof res->first_failure, "%s", err);
                next++;
                continue;
            }
            for (int s = 0; s < parallel; s++)
                if (pids[s] == 0) {
                    pids[s] = pid;
                    which[s] = next;
                    break;
                }
            running++;
            next++;
        }
        if (running == 0)
            break;
        int status;
        const pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) {
            if (errno == EINTR)
                continue;
            break;
        }
        for (int s = 0; s < parallel; s++)
            if (pids[s] == pid) {
                finish(&jobs[which[s]], status, res);
                pids[s] = 0;
                running--;
                finished++;
                if (progress)
                    progress(ctx, finished, todo);
            }
    }
    free(pids);
    free(which);
    const bool all = res->failed == 0 && res->done_before + res->ran == n;
    if (!all && res->first_failure[0] == '\0')
        snprintf(res->first_failure, sizeof res->first_failure, "stopped: %zu of %zu specimens not run",
                 n - res->done_before - res->ran - res->failed, n);
    return all ? 0 : -1;
}

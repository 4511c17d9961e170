"""What the bench scripts share: the machine they ran on, the source revision, timed runs, the
shared meshes that need --allow-self-intersections."""
import os
import platform
import subprocess
import time

# Shared meshes (by stem) that intersect themselves and are accepted with
# --allow-self-intersections: venus's 44 triangle pairs are local folds (docs/validation.md).
SELF_INTERSECTING = {"venus"}


def machine_description():
    """CPU model, logical cores, OS and kernel, for the tables' header."""
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}"


def source_revision(repo_dir):
    """`git describe --always --dirty` of repo_dir, or "unknown" outside a git checkout."""
    try:
        proc = subprocess.run(["git", "-C", repo_dir, "describe", "--always", "--dirty"],
                              capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return proc.stdout.strip() if proc.returncode == 0 and proc.stdout.strip() else "unknown"


class TimedRun:
    """One child process: exit code, wall seconds, CPU seconds (user + system) and max RSS."""

    def __init__(self, returncode, wall_s, cpu_s, max_rss_bytes, log):
        self.returncode = returncode
        self.wall_s = wall_s
        self.cpu_s = cpu_s
        self.max_rss_bytes = max_rss_bytes
        self.log = log  # stdout and stderr together


def run_timed(cmd, log_path):
    """Runs cmd with stdout and stderr to log_path and returns a TimedRun.

    The rusage comes from os.wait4() on this one child: getrusage(RUSAGE_CHILDREN) would give
    the largest RSS of every child waited for so far, not this run's. Linux reports ru_maxrss
    in KiB.
    """
    with open(log_path, "w") as log:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here; Popen must not wait again
    with open(log_path) as log:
        text = log.read()
    return TimedRun(proc.returncode, wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024, text)

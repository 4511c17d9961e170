#!/usr/bin/env python3
"""The same medial points through the library (the Python module) and through the CLI.

Issue 19 asks for the library within 10 % of the CLI without the CLI's restart (item 33 of
docs/performance.md: `medial` restarts itself once with glibc's malloc tunables, huge pages
among them, which a library cannot do to its host process). Per model, `--repeat` rounds
alternate three runs, each a fresh process:

- cli: `medial points` as shipped (restart included); its time is the report's stages
  read .. sheets (`times_s.total`), i.e. without start, restart, writing and exit;
- cli untuned: the same with GLIBC_TUNABLES=glibc.malloc.hugetlb=0, which skips the restart
  and runs on glibc's defaults, as a library's host does;
- library: `medial.points(path, ...)` timed around the call in a fresh Python (reading the
  mesh included, importing the module not): the first call of the process, then a second
  call in the same process ("library again", as a batch or a Dask worker runs).

Prints medians and the ratios to the CLI.

    bench/library_vs_cli.py --medial build/medial --python-path build/python
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_common import SELF_INTERSECTING, machine_description, source_revision

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MODELS = ["three_hole_torus.off", "pear.obj", "max_planck_head.obj", "venus.off"]

LIBRARY_RUN = """
import sys, time
import medial
path, resolution, threads, allow = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
for _ in range(2):
    t0 = time.perf_counter()
    p = medial.points(path, resolution=resolution, threads=threads, allow_self_intersections=allow)
    print(time.perf_counter() - t0, len(p))
"""


def stem(mesh):
    return os.path.splitext(os.path.basename(mesh))[0]


def cli_seconds(medial, mesh, args, work, untuned):
    report = os.path.join(work, "r.json")
    cmd = [medial, "points", mesh, "-o", os.path.join(work, "p.ply"), "--resolution", str(args.resolution),
           "--threads", str(args.threads), "--report", report, "-q"]
    if stem(mesh) in SELF_INTERSECTING:
        cmd.append("--allow-self-intersections")
    env = dict(os.environ)
    if untuned:
        env["GLIBC_TUNABLES"] = "glibc.malloc.hugetlb=0"
    subprocess.run(cmd, check=True, env=env)
    with open(report) as f:
        r = json.load(f)
    return r["times_s"]["total"], r["points"]["found"]


def library_seconds(mesh, args):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.abspath(args.python_path) + os.pathsep + env.get("PYTHONPATH", "")
    allow = "1" if stem(mesh) in SELF_INTERSECTING else "0"
    out = subprocess.run([args.python, "-c", LIBRARY_RUN, mesh, str(args.resolution), str(args.threads), allow],
                         check=True, env=env, capture_output=True, text=True).stdout.split()
    return float(out[0]), float(out[2]), int(out[1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--medial", default=os.path.join(ROOT, "build", "medial"))
    ap.add_argument("--python-path", default=os.path.join(ROOT, "build", "python"),
                    help="the folder holding the medial package (default: build/python)")
    ap.add_argument("--python", default="/usr/bin/python3")
    ap.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "data", "meshes"))
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    if not os.path.isdir(args.meshes):
        print(f"bench/library_vs_cli.py: skipped: the shared models folder {args.meshes} does not exist")
        return 0
    print(f"# {machine_description()}; {source_revision(ROOT)}; resolution {args.resolution}, "
          f"{args.threads} threads, medians of {args.repeat} alternating rounds")
    print("| model | points | cli s | cli untuned s | library s | library again s | library / cli | "
          "library / cli untuned | library again / cli |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        for model in args.models.split(","):
            mesh = os.path.join(args.meshes, model)
            if not os.path.exists(mesh):
                continue
            times = {"cli": [], "untuned": [], "library": [], "again": []}
            counts = set()
            for _ in range(args.repeat):
                s, n = cli_seconds(args.medial, mesh, args, work, untuned=False)
                times["cli"].append(s)
                counts.add(n)
                s, n = cli_seconds(args.medial, mesh, args, work, untuned=True)
                times["untuned"].append(s)
                counts.add(n)
                s, again, n = library_seconds(mesh, args)
                times["library"].append(s)
                times["again"].append(again)
                counts.add(n)
            if len(counts) != 1:
                print(f"bench/library_vs_cli.py: {model}: the runs found different point counts {sorted(counts)}",
                      file=sys.stderr)
                return 1
            m = {k: statistics.median(v) for k, v in times.items()}
            print(f"| {model} | {counts.pop():,} | {m['cli']:.2f} | {m['untuned']:.2f} | {m['library']:.2f} | "
                  f"{m['again']:.2f} | {m['library'] / m['cli']:.2f} | {m['library'] / m['untuned']:.2f} | "
                  f"{m['again'] / m['cli']:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

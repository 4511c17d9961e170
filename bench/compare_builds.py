#!/usr/bin/env python3
"""Two builds of `medial` side by side: the bytes they write and their speed, in one run.

For a refactoring that must change neither (docs/performance.md, "Comparing two builds"):

  md5s     every output of a fixed set of commands (validate --json, points in PLY and VTP
           with both samplers, check, spheres with the medial mesh, the union mesh and
           simplification, curvature by both estimators with --points, view) on each model,
           run by each build into its own folder; the md5 of each file, and whether the
           builds agree. Reports are compared with their timings, memory and version removed
           (what is left: parameters and counts; paths name the output folder as OUT).
  timings  `medial points --resolution R --threads T` on each model, the two builds
           alternated --repeat times (a slow period of the machine then hits both): the median
           wall of each and the median of the pairs' ratios new / old.

Usage:
  python3 bench/compare_builds.py --old /work/baseline/bin/medial --new build/medial
  python3 bench/compare_builds.py --old A --new B --no-timings --resolution 96
Exit 0 when every output agrees, 1 when one differs (the timings never fail the run).
Models: data/spot.obj and, when ../shared/data/meshes (--meshes) exists, the Table 1 models.
"""
import argparse
import hashlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_common import SELF_INTERSECTING

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared" / "data" / "meshes"
TABLE1 = ["three_hole_torus", "pear", "max_planck_head", "venus"]
# Keys of a report that differ from run to run by nature, not by what was computed.
VOLATILE = {"times_s", "peak_memory_bytes", "available_memory_bytes", "version", "elapsed_s",
            "wall_s", "seconds", "date", "threads_used", "command_line", "output", "outputs",
            "input", "points_file", "mesh_file", "limit_bytes", "peak_bytes"}


def models(shared):
    found = {"spot": ROOT / "data" / "spot.obj"}
    for name in TABLE1:
        for ext in ("obj", "off", "ply", "stl"):
            path = shared / f"{name}.{ext}"
            if path.exists():
                found[name] = path
                break
    return found


def commands(mesh, res, out):
    """(name, argv after the binary, files it writes) for one model."""
    allow = ["--allow-self-intersections"] if mesh.stem in SELF_INTERSECTING else []
    r = ["--resolution", str(res), "--threads", "2", "-q", *allow]
    p = out / "points.ply"
    return [
        ("validate", ["validate", str(mesh), "--json"], []),
        ("points", ["points", str(mesh), *r, "-o", str(p), "--report", str(out / "points.json")],
         [p, out / "points.json"]),
        ("points-vtp", ["points", str(mesh), *r, "-o", str(out / "points.vtp")], [out / "points.vtp"]),
        ("points-sphere", ["points", str(mesh), *r, "--sampler", "sphere", "-o", str(out / "sphere.ply")],
         [out / "sphere.ply"]),
        ("check", ["check", str(p), str(mesh), "-q", "--threads", "2", *allow, "--report", str(out / "check.json")],
         [out / "check.json"]),
        ("spheres", ["spheres", str(mesh), *r, "--simplify", "-o", str(out / "spheres.txt"), "--ma",
                     str(out / "spheres.ma"), "--union-mesh", str(out / "union.ply"), "--report",
                     str(out / "spheres.json")],
         [out / "spheres.txt", out / "spheres.ma", out / "union.ply", out / "spheres.json"]),
        ("curvature", ["curvature", str(mesh), *r, "-o", str(out / "curvature.ply"), "--points",
                       str(out / "curvature_points.ply"), "--report", str(out / "curvature.json")],
         [out / "curvature.ply", out / "curvature_points.ply", out / "curvature.json"]),
        ("curvature-vtp", ["curvature", str(mesh), *r, "-o", str(out / "curvature.vtp")],
         [out / "curvature.vtp"]),
        ("rusinkiewicz", ["curvature", str(mesh), *r, "--method", "rusinkiewicz", "-o",
                          str(out / "rusinkiewicz.ply")], [out / "rusinkiewicz.ply"]),
        ("view", ["view", "--points", str(p), "--mesh", str(mesh), "-q", "-o", str(out / "view.html")],
         [out / "view.html"]),
    ]


def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in VOLATILE and not k.endswith("_s")}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def digest(path):
    data = path.read_bytes()
    if path.suffix == ".json":  # the builds write into folders of their own: paths differ
        text = data.decode().replace(str(path.parent), "OUT")
        data = json.dumps(strip(json.loads(text)), sort_keys=True).encode()
    return hashlib.md5(data).hexdigest()


def run_outputs(binary, mesh, res, out):
    out.mkdir(parents=True, exist_ok=True)
    sums = {}
    for name, argv, files in commands(mesh, res, out):
        proc = subprocess.run([binary, *argv], capture_output=True)
        if name == "validate":  # its report, with its verdict: exit 2 for an unusable mesh
            verdict = {"exit": proc.returncode, "report": strip(json.loads(proc.stdout))}
            sums["validate.json"] = hashlib.md5(json.dumps(verdict, sort_keys=True).encode()).hexdigest()
            continue
        if proc.returncode != 0:
            sums[name] = f"exit {proc.returncode}: {proc.stderr.decode(errors='replace')[-200:]}"
            continue
        for f in files:
            sums[f.name] = digest(f) if f.exists() else "missing"
    return sums


def wall(binary, mesh, res, threads, out):
    start = time.perf_counter()
    allow = ["--allow-self-intersections"] if mesh.stem in SELF_INTERSECTING else []
    subprocess.run([binary, "points", str(mesh), "--resolution", str(res), "--threads", str(threads),
                    "-q", *allow, "-o", str(out)], check=True, capture_output=True)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old", required=True, help="the build compared against (a medial binary)")
    ap.add_argument("--new", required=True, help="the build under test")
    ap.add_argument("--resolution", type=int, default=128, help="resolution of the md5 runs (128)")
    ap.add_argument("--timing-resolution", type=int, default=256, help="resolution of the timings (256)")
    ap.add_argument("--threads", type=int, default=2, help="threads of the timings (2)")
    ap.add_argument("--repeat", type=int, default=5, help="alternating pairs per model (5)")
    ap.add_argument("--models", help="comma-separated subset of the models")
    ap.add_argument("--meshes", type=Path, default=SHARED, help=f"the shared models' folder ({SHARED})")
    ap.add_argument("--ignore", action="append", default=[], metavar="KEY",
                    help="also leave this report key out (a change meant to alter it, e.g. estimate_bytes)")
    ap.add_argument("--no-md5", action="store_true", help="timings only")
    ap.add_argument("--no-timings", action="store_true", help="md5s only")
    args = ap.parse_args()

    VOLATILE.update(args.ignore)
    found = models(args.meshes)
    if args.models:
        found = {k: v for k, v in found.items() if k in args.models.split(",")}
    if not args.meshes.exists():
        print(f"note: {args.meshes} not found: spot only")
    builds = {"old": os.path.abspath(args.old), "new": os.path.abspath(args.new)}
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"old {builds['old']}, new {builds['new']}")
    differ = 0
    work = Path(tempfile.mkdtemp(prefix="compare_builds."))
    try:
        if not args.no_md5:
            print(f"\nmd5s at resolution {args.resolution} (reports without timings, memory, version)")
            print(f"{'model':<18} {'file':<24} {'old':<34} {'new':<34} same")
            for model, mesh in found.items():
                sums = {b: run_outputs(path, mesh, args.resolution, work / b / model)
                        for b, path in builds.items()}
                for f in sorted(set(sums["old"]) | set(sums["new"])):
                    a, b = sums["old"].get(f, "-"), sums["new"].get(f, "-")
                    same = a == b and len(a) == 32
                    differ += not same
                    print(f"{model:<18} {f:<24} {a[:32]:<34} {b[:32]:<34} {'yes' if same else 'NO'}")
            print(f"{'every output agrees' if differ == 0 else f'{differ} outputs differ'}")
        if not args.no_timings:
            print(f"\n`medial points` at {args.timing_resolution}, {args.threads} threads, "
                  f"{args.repeat} alternating pairs (old first in odd pairs, new first in even)")
            print(f"{'model':<18} {'old s':>8} {'new s':>8} {'new/old':>8}")
            for model, mesh in found.items():
                times = {"old": [], "new": []}
                ratios = []
                for i in range(args.repeat):
                    order = ["old", "new"] if i % 2 == 0 else ["new", "old"]
                    pair = {b: wall(builds[b], mesh, args.timing_resolution, args.threads,
                                    work / f"t_{b}.ply") for b in order}
                    for b in pair:
                        times[b].append(pair[b])
                    ratios.append(pair["new"] / pair["old"])
                print(f"{model:<18} {statistics.median(times['old']):>8.2f} "
                      f"{statistics.median(times['new']):>8.2f} {statistics.median(ratios):>8.3f}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())

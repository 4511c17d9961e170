#!/usr/bin/env python3
"""Reproduces the paper's Table 1 on the shared models, with the sheet and sphere stages.

For each model and resolution, runs `medial spheres --simplify` --repeat times with a JSON
report and prints two tables. Table 1: triangles, finest interior voxels, flagged finest
voxels, medial points, wall time of the points stages (median of the runs), peak memory
(median), threads. Sheets and spheres: sheets (+ tiny) before and after simplification,
points kept, coverage of the solid and Hausdorff / mean distance (x bbox diagonal) of the
union before and after, and the median time of each new stage (sheets, union, quality,
simplify). `--stages points` runs `medial points` only (Table 1 alone). Writes both as JSON.

Models are read from ../shared/data/meshes (or --meshes); when that folder is absent the
bench says so and exits 0.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from bench_common import machine_description

MODELS = ["three_hole_torus.off", "pear.obj", "max_planck_head.obj", "venus.off"]


def run_once(medial, mesh, resolution, threads, workdir, stages):
    report = os.path.join(workdir, "report.json")
    if stages == "points":
        cmd = [medial, "points", mesh, "-o", os.path.join(workdir, "points.ply")]
    else:
        cmd = [medial, "spheres", mesh, "-o", os.path.join(workdir, "spheres.txt"), "--simplify"]
    cmd += ["--report", report, "--resolution", str(resolution), "--threads", str(threads), "--quiet"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr.strip()}")
    with open(report) as f:
        data = json.load(f)
    data["wall_s"] = wall
    return data


def points_stages_s(report):
    t = report["times_s"]
    return sum(t.get(k, 0.0) for k in ("read", "prepare", "bvh", "detect", "retract"))


def sheet_columns(runs):
    last = runs[-1]
    rec, simp = last["reconstruction"], last["simplification"]
    after = simp["reconstruction_after"]

    def median_time(key):
        return statistics.median(r["times_s"].get(key, 0.0) for r in runs)

    return {
        "sheets": last["sheets"]["sheets"],
        "tiny_sheets": last["sheets"]["tiny_sheets"],
        "sheets_after": simp["sheets_after"],
        "tiny_sheets_after": simp["tiny_sheets_after"],
        "points_after": simp["points_after"],
        "volume_loss": simp["volume_loss"],
        "coverage": rec["covered_fraction"],
        "coverage_after": after["covered_fraction"],
        "outside": rec["outside_fraction"],
        "hausdorff": rec["hausdorff_rel_diagonal"],
        "hausdorff_after": after["hausdorff_rel_diagonal"],
        "mean": rec["mean_distance_rel_diagonal"],
        "mean_after": after["mean_distance_rel_diagonal"],
        "spheres_skipped": rec["spheres_below_voxel_skipped"],
        "sheets_s": median_time("sheets"),
        "union_s": median_time("union"),
        "quality_s": median_time("quality"),
        "simplify_s": median_time("simplify"),
        "total_s": statistics.median(r["wall_s"] for r in runs),
    }


def print_sheet_table(rows, repeat):
    print(f"\n# Sheets and the union of medial spheres (simplified with --max-volume-loss 0.01), "
          f"median of {repeat} runs; distances x bbox diagonal")
    header = ("model", "resolution", "sheets (+tiny)", "after (+tiny)", "points after", "volume loss",
              "coverage", "after", "outside", "Hausdorff", "after", "mean", "after",
              "sheets s", "union s", "quality s", "simplify s", "total s")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print(f"| {r['model']} | {r['resolution']} | {r['sheets']} (+{r['tiny_sheets']}) | "
              f"{r['sheets_after']} (+{r['tiny_sheets_after']}) | "
              f"{r['points_after']:,} | {100 * r['volume_loss']:.2f} % | {100 * r['coverage']:.2f} % | "
              f"{100 * r['coverage_after']:.2f} % | {100 * r['outside']:.3f} % | {r['hausdorff']:.4f} | "
              f"{r['hausdorff_after']:.4f} | {r['mean']:.5f} | {r['mean_after']:.5f} | {r['sheets_s']:.2f} | "
              f"{r['union_s']:.2f} | {r['quality_s']:.2f} | {r['simplify_s']:.2f} | {r['total_s']:.2f} |")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--medial", default=os.path.join(here, "..", "build", "medial"))
    parser.add_argument("--meshes", default=os.path.join(here, "..", "..", "shared", "data", "meshes"))
    parser.add_argument("--resolutions", default="256,512")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--models", default=",".join(MODELS))
    parser.add_argument("--stages", choices=["points", "spheres"], default="spheres")
    parser.add_argument("--json", default=os.path.join(here, "results", "table1.json"))
    args = parser.parse_args()

    if not os.path.isdir(args.meshes):
        print(f"bench/table1.py: skipped: the shared models folder {args.meshes} does not exist")
        return 0
    if not os.access(args.medial, os.X_OK):
        print(f"bench/table1.py: {args.medial} is not built (run `make build`)", file=sys.stderr)
        return 1

    rows = []
    print(f"# Table 1: medial points, median of {args.repeat} runs")
    print(f"# machine: {machine_description()}; threads: {args.threads}")
    header = ("model", "triangles", "resolution", "interior voxels", "sampled voxels", "medial points",
              "retractions", "points s", "detect s", "retract s", "peak MiB", "threads")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for model in args.models.split(","):
        path = os.path.join(args.meshes, model)
        if not os.path.exists(path):
            print(f"| {model} | missing | | | | | | | | | | |")
            continue
        for resolution in [int(r) for r in args.resolutions.split(",")]:
            runs = []
            with tempfile.TemporaryDirectory() as workdir:
                for _ in range(args.repeat):
                    runs.append(run_once(args.medial, path, resolution, args.threads, workdir, args.stages))
            last = runs[-1]
            row = {
                "model": model,
                "triangles": last["mesh"]["triangles"],
                "resolution": resolution,
                "interior_voxels": last["octree"]["interior_voxels"],
                "sampled_voxels": last["octree"]["finest_sampled"],
                "medial_points": last["points"]["found"],
                "retractions": last["points"]["retractions"],
                "wall_s": statistics.median(r["wall_s"] for r in runs),
                "points_stages_s": statistics.median(points_stages_s(r) for r in runs),
                "detect_s": statistics.median(r["times_s"]["detect"] for r in runs),
                "retract_s": statistics.median(r["times_s"]["retract"] for r in runs),
                "peak_mib": statistics.median(r["peak_memory_bytes"] for r in runs) / 2**20,
                "threads": args.threads,
                "wall_s_runs": [r["wall_s"] for r in runs],
            }
            if args.stages == "spheres":
                row.update(sheet_columns(runs))
            rows.append(row)
            print(f"| {model} | {row['triangles']} | {resolution} | {row['interior_voxels']:,} | "
                  f"{row['sampled_voxels']:,} | {row['medial_points']:,} | {row['retractions']:,} | "
                  f"{row['points_stages_s']:.2f} | {row['detect_s']:.2f} | {row['retract_s']:.2f} | "
                  f"{row['peak_mib']:.0f} | {args.threads} |", flush=True)
    if args.stages == "spheres" and rows:
        print_sheet_table(rows, args.repeat)
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"machine": machine_description(), "threads": args.threads, "repeat": args.repeat,
                   "rows": rows}, f, indent=2)
    print(f"# wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

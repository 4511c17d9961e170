#!/usr/bin/env python3
"""Points per second against the shrinking-ball peer (issue 19's target 4).

For each model and resolution: `medial points` (certified: every point within epsilon of the
medial surface, at most one per voxel) and bench/shrinking_ball.cpp (`medial_shrinking_ball_bench`,
Ma, Bae and Choi's shrinking ball as masbcpp runs it: one uncertified interior ball per
oriented surface sample), the peer once over the mesh's vertices and once over as many
area-weighted surface samples as medial found points, so that both produce about as many
points. Alternating runs, medians of --repeat, each beside the fixed workload
bench/calibration.cpp.

Times exclude reading the mesh on both sides: medial's is its report's total less reading
and writing (validation, the exact BVH, the octree, the points and the sheets); the peer's
is its k-d tree's build and the balls (its normals come from the mesh, untimed; masbcpp takes them as
input). The peer's balls are checked against the exact distance to the triangles: the
median and 95th percentile of (r - D(c)) / r, and how many cross the surface by more than
1 % of their radius.

  /usr/bin/python3 bench/shrinking_ball.py [--medial build/medial] [--resolutions 128,256]
      [--repeat 3] [--threads 2] [--models bunny,max_planck_head,three_hole_torus,venus]
      [--meshes ../shared/data/meshes]
Writes bench/results/shrinking_ball.json.
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile

from bench_common import SELF_INTERSECTING, machine_description, run_timed, source_revision

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def calibrate(calibration):
    proc = subprocess.run([calibration], capture_output=True, text=True, check=True)
    return float(proc.stdout.split()[0])


def medial_run(medial, mesh, resolution, threads, extra, tmp):
    report = os.path.join(tmp, "report.json")
    cmd = [medial, "points", mesh, "-o", os.path.join(tmp, "points.ply"), "--resolution", str(resolution),
           "--threads", str(threads), "--quiet", "--report", report] + extra
    run = run_timed(cmd, os.path.join(tmp, "log.txt"))
    if run.returncode != 0:
        sys.exit(f"shrinking_ball: {' '.join(cmd)} failed ({run.returncode}):\n{run.log}")
    with open(report) as f:
        r = json.load(f)
    t = r["times_s"]  # stages nest (fill is within retract): the total less reading and writing
    compute = t["total"] - t.get("read", 0.0) - t.get("write", 0.0)
    return {"points": r["points"]["found"], "compute_s": compute, "wall_s": run.wall_s}


def peer_run(peer, mesh, samples, threads, extra):
    cmd = [peer, mesh, "--threads", str(threads), "--repeat", "1"] + extra
    if samples:
        cmd += ["--samples", str(samples)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"shrinking_ball: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    return json.loads(proc.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--medial", default=os.path.join(ROOT, "build", "medial"))
    ap.add_argument("--resolutions", default="128,256")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--models", default="bunny,max_planck_head,three_hole_torus,venus")
    ap.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "data", "meshes"))
    ap.add_argument("--json", default=os.path.join(HERE, "results", "shrinking_ball.json"))
    args = ap.parse_args()
    bench_dir = os.path.join(os.path.dirname(args.medial), "bench")
    peer = os.path.join(bench_dir, "medial_shrinking_ball_bench")
    calibration = os.path.join(bench_dir, "medial_calibration")
    for exe in (args.medial, peer, calibration):
        if not os.path.exists(exe):
            sys.exit(f"shrinking_ball: {exe} not found (build the bench targets: make build)")
    resolutions = [int(r) for r in args.resolutions.split(",")]
    print(f"# {machine_description()}; {source_revision(ROOT)}; {args.threads} threads, medians of {args.repeat}")
    print("# medial: certified points (each within epsilon of the medial surface, one per voxel at most);")
    print("# peer: shrinking balls, one per surface sample, uncertified; times exclude reading the mesh")
    print(f"{'model':17} {'res':>4} {'medial pts':>10} {'medial s':>8} {'pts/s':>9} | {'samples':>8} "
          f"{'peer s':>7} {'balls/s':>9} {'medial/peer':>11} | {'vertices':>8} {'peer s':>7} {'balls/s':>9} "
          f"| {'overshoot med':>13} {'p95':>6} {'> 1 %':>6}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in args.models.split(","):
            found = sorted(glob.glob(os.path.join(args.meshes, model + ".*")))
            if not found:
                print(f"{model}: skipped (not in {args.meshes})")
                continue
            mesh = found[0]
            extra = ["--allow-self-intersections"] if model in SELF_INTERSECTING else []
            for res in resolutions:
                runs = {"medial": [], "peer_area": [], "peer_vertices": [], "calibration": []}
                for _ in range(args.repeat):
                    runs["calibration"].append(calibrate(calibration))
                    m = medial_run(args.medial, mesh, res, args.threads, extra, tmp)
                    runs["medial"].append(m)
                    runs["peer_area"].append(peer_run(peer, mesh, m["points"], args.threads, extra))
                    runs["peer_vertices"].append(peer_run(peer, mesh, 0, args.threads, extra))
                med = lambda key, field: statistics.median(r[field] for r in runs[key])
                points = runs["medial"][-1]["points"]
                medial_s = med("medial", "compute_s")
                area_s, vert_s = med("peer_area", "seconds"), med("peer_vertices", "seconds")
                area, vert = runs["peer_area"][-1], runs["peer_vertices"][-1]
                medial_rate, area_rate = points / medial_s, area["balls"] / area_s
                row = {"model": model, "resolution": res, "medial_points": points, "medial_s": medial_s,
                       "medial_wall_s": med("medial", "wall_s"), "medial_points_per_s": medial_rate,
                       "peer_samples": area["samples"], "peer_balls": area["balls"], "peer_s": area_s,
                       "peer_balls_per_s": area_rate, "medial_over_peer": medial_rate / area_rate,
                       "peer_vertices": vert["samples"], "peer_vertex_balls": vert["balls"], "peer_vertices_s": vert_s,
                       "peer_vertex_balls_per_s": vert["balls"] / vert_s,
                       "peer_overshoot_median": area["overshoot_median"], "peer_overshoot_p95": area["overshoot_p95"],
                       "peer_crossing_over_1pc": area["crossing_over_1pc"],
                       "calibration_s": statistics.median(runs["calibration"]), "runs": runs}
                rows.append(row)
                print(f"{model:17} {res:>4} {points:>10,} {medial_s:>8.3f} {medial_rate:>9,.0f} | "
                      f"{area['samples']:>8,} {area_s:>7.3f} {area_rate:>9,.0f} {row['medial_over_peer']:>11.2f} | "
                      f"{vert['samples']:>8,} {vert_s:>7.3f} {row['peer_vertex_balls_per_s']:>9,.0f} | "
                      f"{area['overshoot_median']:>13.4f} {area['overshoot_p95']:>6.3f} "
                      f"{area['crossing_over_1pc'] / max(1, area['balls']):>6.1%}", flush=True)
    print("medial/peer: points per second over balls per second at about the same count "
          "(issue 19's target 4: >= 2)")
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"machine": machine_description(), "revision": source_revision(ROOT), "threads": args.threads,
                   "repeat": args.repeat, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Tessellation independence: the same smooth shapes at four tessellations, timed.

Each shape is one smooth surface sampled ever finer, so that only the triangle count
changes:

- ellipsoid: semi-axes 0.5, 0.35, 0.25; an icosphere of 4^k x 20 triangles (k = 5..8:
  20,480 to 1,310,720) with every vertex on the exact ellipsoid;
- max_planck_head and venus (from ../shared/data/meshes; skipped when absent): Loop
  subdivision, every level's vertices moved to their limit positions, so that every level
  lies on the one Loop limit surface of the model (head: levels 1-4, 42 k to 2.7 M
  triangles; venus: levels 0-2, 100 k to 1.6 M).

For each mesh: `medial points --resolution R --threads T --report`, `--repeat` runs with
the fixed workload bench/calibration.cpp (`medial_calibration`, next to --medial) timed
before each; the table gives the median wall time, its ratio to the workload, points,
queries per point, peak memory, and per shape the ratio of the finest tessellation's time
to the coarsest's (issue 19's target: at most 2) and the largest peak (at most 2 GB).
Writes bench/results/tessellation.json. Needs numpy (/usr/bin/python3 has it).

  /usr/bin/python3 bench/tessellation.py [--medial build/medial] [--resolution 256]
      [--repeat 3] [--threads 2] [--shapes ellipsoid,max_planck_head,venus]
      [--meshes ../shared/data/meshes] [--work build/tessellations]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np

from bench_common import SELF_INTERSECTING, machine_description, run_timed, source_revision

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


# --- meshes -------------------------------------------------------------------------------

def icosphere(k):
    t = (1 + 5 ** 0.5) / 2
    V = np.array([(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                  (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)], float)
    V /= np.linalg.norm(V, axis=1)[:, None]
    F = np.array([(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
                  (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
                  (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)], np.int64)
    for _ in range(k):
        edges, fe = edge_table(F, len(V))
        mid = V[edges[:, 0]] + V[edges[:, 1]]
        F = split_faces(F, fe, len(V))
        V = np.vstack([V, mid / np.linalg.norm(mid, axis=1)[:, None]])
    return V, F


def edge_table(F, nv):
    """Unique undirected edges (E x 2) and, per face, the index of its edges (0-1, 1-2, 2-0)."""
    a = np.concatenate([F[:, 0], F[:, 1], F[:, 2]])
    b = np.concatenate([F[:, 1], F[:, 2], F[:, 0]])
    key = np.minimum(a, b) * nv + np.maximum(a, b)
    uniq, inv = np.unique(key, return_inverse=True)
    edges = np.stack([uniq // nv, uniq % nv], axis=1)
    return edges, inv.reshape(3, -1).T


def split_faces(F, fe, nv):
    """The faces of the 1-to-4 split of F (fe: edge_table's edges per face), whose edge vertices
    are numbered nv + edge index, after the nv old ones."""
    e = fe + nv
    a, b, c = F.T
    return np.vstack([np.c_[a, e[:, 0], e[:, 2]], np.c_[e[:, 0], b, e[:, 1]],
                      np.c_[e[:, 2], e[:, 1], c], np.c_[e[:, 0], e[:, 1], e[:, 2]]])


def neighbour_sums(V, edges):
    n = np.bincount(edges.ravel(), minlength=len(V)).astype(float)
    s = np.zeros_like(V)
    for axis in range(3):
        s[:, axis] = (np.bincount(edges[:, 0], V[edges[:, 1], axis], len(V)) +
                      np.bincount(edges[:, 1], V[edges[:, 0], axis], len(V)))
    return n, s


def loop_beta(n):
    return (5.0 / 8.0 - (3.0 / 8.0 + 0.25 * np.cos(2 * np.pi / n)) ** 2) / n


def loop_subdivide(V, F):
    nv = len(V)
    edges, fe = edge_table(F, nv)
    opposite = np.concatenate([F[:, 2], F[:, 0], F[:, 1]])
    opp_sum = np.zeros((len(edges), 3))
    flat = fe.T.ravel()
    for axis in range(3):
        opp_sum[:, axis] = np.bincount(flat, V[opposite, axis], len(edges))
    edge_points = 0.375 * (V[edges[:, 0]] + V[edges[:, 1]]) + 0.125 * opp_sum
    n, s = neighbour_sums(V, edges)
    beta = loop_beta(n)
    moved = (1 - n * beta)[:, None] * V + beta[:, None] * s
    return np.vstack([moved, edge_points]), split_faces(F, fe, nv)


def loop_limit(V, F):
    """Every vertex at its Loop limit position: (1 - n g) v + g sum(neighbours), g = 1 / (n + 3 / (8 beta))."""
    edges, _ = edge_table(F, len(V))
    n, s = neighbour_sums(V, edges)
    g = 1.0 / (n + 3.0 / (8.0 * loop_beta(n)))
    return (1 - n * g)[:, None] * V + g[:, None] * s


def read_mesh(path):
    """OBJ or OFF triangles (what the shared meshes use)."""
    V, F = [], []
    if path.endswith(".off"):
        words = [w for line in open(path) for w in line.split("#")[0].split()]
        nv, nf = int(words[1]), int(words[2])
        V = np.array(words[4:4 + 3 * nv], float).reshape(-1, 3)
        rest = np.array(words[4 + 3 * nv:], np.int64).reshape(nf, -1)
        F = rest[:, 1:4]
    else:
        for line in open(path):
            if line.startswith("v "):
                V.append([float(x) for x in line.split()[1:4]])
            elif line.startswith("f "):
                F.append([int(x.split("/")[0]) - 1 for x in line.split()[1:4]])
        V, F = np.array(V), np.array(F, np.int64)
    return V, F


def write_ply(path, V, F):
    """Binary little-endian PLY, doubles, written to a temporary file and renamed."""
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write((f"ply\nformat binary_little_endian 1.0\nelement vertex {len(V)}\n"
                 "property double x\nproperty double y\nproperty double z\n"
                 f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
        f.write(np.ascontiguousarray(V, "<f8").tobytes())
        faces = np.zeros(len(F), dtype=[("n", "u1"), ("i", "<i4", 3)])
        faces["n"] = 3
        faces["i"] = F
        f.write(faces.tobytes())
    os.replace(tmp, path)


def tessellations(shape, meshes_dir, work):
    """[(label, path, triangles)] for the shape, generated once into `work`."""
    out = []
    if shape == "ellipsoid":
        levels = [(f"ico{k}", k) for k in (5, 6, 7, 8)]
        for label, k in levels:
            path = os.path.join(work, f"ellipsoid_{label}.ply")
            if not os.path.exists(path):
                V, F = icosphere(k)
                write_ply(path, V * np.array([0.5, 0.35, 0.25]), F)
            out.append((label, path, 20 * 4 ** k))
        return out
    source = {"max_planck_head": "max_planck_head.obj", "venus": "venus.off"}[shape]
    src = os.path.join(meshes_dir, source)
    if not os.path.exists(src):
        return None
    levels = {"max_planck_head": (1, 2, 3, 4), "venus": (0, 1, 2)}[shape]
    V, F, current = None, None, 0  # the subdivided (not yet limit) mesh at level `current`
    for level in levels:
        path = os.path.join(work, f"{shape}_loop{level}.ply")
        if os.path.exists(path):
            continue
        if V is None:
            V, F = read_mesh(src)
        while current < level:
            V, F = loop_subdivide(V, F)
            current += 1
        write_ply(path, loop_limit(V, F), F)
    for level in levels:
        path = os.path.join(work, f"{shape}_loop{level}.ply")
        with open(path, "rb") as f:
            header = f.read(400).decode("latin-1")
        triangles = int(header.split("element face ")[1].split()[0])
        out.append((f"loop{level}", path, triangles))
    return out


# --- runs ---------------------------------------------------------------------------------

def calibrate(calibration):
    proc = subprocess.run([calibration], capture_output=True, text=True, check=True)
    return float(proc.stdout.split()[0])


def run_points(medial, path, args, extra, tmp):
    report = os.path.join(tmp, "report.json")
    cmd = [medial, "points", path, "--resolution", str(args.resolution), "--threads", str(args.threads),
           "--quiet", "--report", report, "-o", os.path.join(tmp, "points.ply")] + extra
    run = run_timed(cmd, os.path.join(tmp, "log.txt"))
    if run.returncode != 0:
        sys.exit(f"tessellation: {' '.join(cmd)} failed ({run.returncode}):\n{run.log}")
    with open(report) as f:
        return run, json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--medial", default=os.path.join(ROOT, "build", "medial"))
    ap.add_argument("--calibration", default=None, help="default: bench/medial_calibration beside --medial")
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--shapes", default="ellipsoid,max_planck_head,venus")
    ap.add_argument("--meshes", default=os.path.join(ROOT, "..", "shared", "data", "meshes"))
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "tessellations"))
    ap.add_argument("--json", default=os.path.join(HERE, "results", "tessellation.json"))
    args = ap.parse_args()
    calibration = args.calibration or os.path.join(os.path.dirname(args.medial), "bench", "medial_calibration")
    if not os.path.exists(calibration):
        sys.exit(f"tessellation: {calibration} not found (build the bench targets: make build)")
    os.makedirs(args.work, exist_ok=True)
    print(f"# {machine_description()}; {source_revision(ROOT)}; resolution {args.resolution}, "
          f"{args.threads} threads, medians of {args.repeat}")
    print(f"{'shape':16} {'mesh':7} {'triangles':>10} {'points':>8} {'q/point':>8} {'wall s':>7} "
          f"{'calib s':>7} {'ratio':>6} {'peak MiB':>9}")
    rows, summary = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for shape in args.shapes.split(","):
            tess = tessellations(shape, args.meshes, args.work)
            if tess is None:
                print(f"{shape}: skipped ({args.meshes} has no source mesh)")
                continue
            extra = ["--allow-self-intersections"] if shape in SELF_INTERSECTING else []
            shape_rows = []
            for label, path, triangles in tess:
                walls, calibs, peak, report = [], [], 0, None
                for _ in range(args.repeat):
                    calibs.append(calibrate(calibration))
                    run, report = run_points(args.medial, path, args, extra, tmp)
                    walls.append(run.wall_s)
                    peak = max(peak, run.max_rss_bytes, report.get("peak_memory_bytes", 0))
                ratios = [w / c for w, c in zip(walls, calibs)]
                row = {"shape": shape, "mesh": label, "triangles": triangles,
                       "points": report["points"]["found"], "queries_per_point": report["queries"]["per_point"],
                       "wall_s": statistics.median(walls), "calibration_s": statistics.median(calibs),
                       "ratio_to_calibration": statistics.median(ratios), "peak_bytes": peak,
                       "times_s": report["times_s"], "walls": walls, "calibrations": calibs}
                shape_rows.append(row)
                print(f"{shape:16} {label:7} {triangles:>10,} {row['points']:>8,} {row['queries_per_point']:>8.1f} "
                      f"{row['wall_s']:>7.2f} {row['calibration_s']:>7.3f} {row['ratio_to_calibration']:>6.2f} "
                      f"{peak / 2**20:>9.0f}", flush=True)
            finest_over_coarsest = shape_rows[-1]["ratio_to_calibration"] / shape_rows[0]["ratio_to_calibration"]
            largest_peak = max(r["peak_bytes"] for r in shape_rows)
            summary[shape] = {"finest_over_coarsest": finest_over_coarsest, "largest_peak_bytes": largest_peak}
            print(f"{shape}: finest / coarsest time {finest_over_coarsest:.2f} (target <= 2: "
                  f"{'ok' if finest_over_coarsest <= 2 else 'MISSED'}), largest peak {largest_peak / 1e9:.2f} GB "
                  f"(target <= 2 GB: {'ok' if largest_peak <= 2e9 else 'MISSED'})")
            rows += shape_rows
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"machine": machine_description(), "revision": source_revision(ROOT),
                   "resolution": args.resolution, "threads": args.threads, "repeat": args.repeat,
                   "rows": rows, "summary": summary}, f, indent=1)
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Registration benchmark inputs and the Open3D peer (run with /usr/bin/python3).

  prepare OUTDIR   writes the benchmark pairs from the Stanford bunny scans (bun.conf ground truth):
                   full-resolution clouds with normals for local ICP, voxel-filtered clouds with normals
                   for FPFH / global registration, and OUTDIR/pairs.json (init and ground-truth 4x4s).
                   The same files are read by rpk's bench_registration_pairs, so both sides see the same
                   points and normals.
                   Large scales: if OUTDIR/room/views.txt exists (make_room_views), consecutive room views
                   voxel-filtered to ~10k / ~100k / ~1M points (ROOM_SCALES), for point-to-plane and GICP.
                   Coloured pairs: the 5 Redwood living-room1 RGB-D frames of open3d_test_data (trajectory.log
                   ground truth) as coloured clouds (1 cm voxels, normals), every pair of frames, each
                   from two perturbed ground truths, for coloured ICP.
  run PAIRS OUT    runs Open3D's legacy pipelines.registration on every pair and writes JSON lines.
"""
import json
import math
import os
import sys
import time

import numpy as np
import open3d as o3d

reg = o3d.pipelines.registration
BUNNY = os.environ.get("RPK_SHARED_DATA", os.path.join(os.path.dirname(__file__), "../../../shared/data"))
SCANS = ["bun000", "bun045", "bun090", "bun180", "bun270", "bun315", "chin", "ear_back", "top2", "top3"]
GLOBAL_VOXEL = 0.004
COLOR_VOXEL = 0.01


def read_conf(path):
    poses = {}
    for line in open(path):
        f = line.split()
        if len(f) == 9 and f[0] == "bmesh":
            t = np.array([float(x) for x in f[2:5]])
            qx, qy, qz, qw = (float(x) for x in f[5:9])
            R = o3d.geometry.get_rotation_matrix_from_quaternion([qw, qx, qy, qz])
            T = np.eye(4)
            T[:3, :3] = R.T  # p_world = R(q)^T p + t (see SOURCE.md)
            T[:3, 3] = t
            poses[f[1].replace(".ply", "")] = T
    return poses


def random_rotation(rng, max_angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0.5 * max_angle, max_angle)
    return o3d.geometry.get_rotation_matrix_from_axis_angle(axis * angle)


def overlap(src, tgt, T, d):
    s = o3d.geometry.PointCloud(src)
    s.transform(T)
    dist = np.asarray(s.compute_point_cloud_distance(tgt))
    return float(np.mean(dist < d))


def read_redwood_log(path):
    rows = [line.split() for line in open(path) if line.strip()]
    poses = []
    for i in range(0, len(rows), 5):
        poses.append(np.array([[float(x) for x in r] for r in rows[i + 1:i + 5]]))
    return poses


def perturbation(rng, max_deg, max_t):
    P = np.eye(4)
    P[:3, :3] = random_rotation(rng, math.radians(max_deg))
    P[:3, 3] = rng.uniform(-max_t, max_t, size=3)
    return P


def prepare_colored(outdir, rng):
    """Coloured clouds of the Redwood frames and their pairs (each twice, perturbed ground truth)."""
    base = os.path.join(BUNNY, "open3d_test_data", "RGBD")
    if not os.path.exists(os.path.join(base, "trajectory.log")):
        return []
    poses = read_redwood_log(os.path.join(base, "trajectory.log"))
    intr = o3d.camera.PinholeCameraIntrinsic(640, 480, 525.0, 525.0, 319.5, 239.5)
    paths = []
    for i in range(len(poses)):
        color = o3d.io.read_image(os.path.join(base, "color", f"{i:05d}.jpg"))
        depth = o3d.io.read_image(os.path.join(base, "depth", f"{i:05d}.png"))
        rgbd = o3d.geometry.RGBDImage.create_from_color_and_depth(color, depth, depth_scale=1000.0, depth_trunc=3.0,
                                                                  convert_rgb_to_intensity=False)
        pc = o3d.geometry.PointCloud.create_from_rgbd_image(rgbd, intr).voxel_down_sample(COLOR_VOXEL)
        pc.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * COLOR_VOXEL, max_nn=30))
        pc.orient_normals_towards_camera_location(np.zeros(3))
        path = os.path.join(outdir, f"redwood_{i}_v1cm.ply")
        o3d.io.write_point_cloud(path, pc)
        paths.append(path)
    pairs = []
    for a in range(len(poses)):
        for b in range(a + 1, len(poses)):
            gt = np.linalg.inv(poses[a]) @ poses[b]  # source frame b into target frame a
            for k in range(2):
                pairs.append({"name": f"redwood{b}->{a}#{k}", "kind": "colored", "overlap": 1.0, "source": paths[b],
                              "target": paths[a], "max_distance": 0.02,
                              "init": (perturbation(rng, 3, 0.03) @ gt).flatten().tolist(), "gt": gt.flatten().tolist()})
    return pairs


# Large scales: the room views of make_room_views (exact poses), voxel-filtered to ~10k, ~100k and ~1M
# points; (scale name, voxel [m], pairs of consecutive views used, perturbations per pair).
ROOM_SCALES = [("10k", 0.075, 10, 2), ("100k", 0.027, 10, 2), ("1M", 0.010, 10, 2)]
# The 1M pairs had one perturbation at first; their second ones are drawn from a seed of their own so that
# the first ones (and every other pair) stay as they were.
LATE_PERTURBATION_SEED = {"1M": 17}
ROOM_GATE = 0.05


def read_room_views(path):
    views = []
    for line in open(path):
        f = line.split()
        if len(f) == 17:
            views.append((f[0], np.array([float(x) for x in f[1:]]).reshape(4, 4)))
    return views


def prepare_room(outdir, rng):
    """Pairs of consecutive room views at each scale of ROOM_SCALES (kind "local_large")."""
    room = os.path.join(outdir, "room")
    if not os.path.exists(os.path.join(room, "views.txt")):
        return []
    views = read_room_views(os.path.join(room, "views.txt"))
    pairs = []
    for scale, voxel, count, reps in ROOM_SCALES:
        late_rng = np.random.default_rng(LATE_PERTURBATION_SEED[scale]) if scale in LATE_PERTURBATION_SEED else None
        paths = []
        for name, _ in views[:count + 1]:
            path = os.path.join(room, f"{name}_{scale}.ply")
            if not os.path.exists(path):
                pc = o3d.io.read_point_cloud(os.path.join(room, name + ".ply")).voxel_down_sample(voxel)
                pc.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
                pc.orient_normals_towards_camera_location(np.zeros(3))
                o3d.io.write_point_cloud(path, pc)
            paths.append(path)
        for a in range(len(paths) - 1):
            b = a + 1
            gt = np.linalg.inv(views[a][1]) @ views[b][1]  # source view b into target view a
            for k in range(reps):
                pairs.append({"name": f"room{b}->{a}@{scale}#{k}", "kind": "local_large", "scale": scale, "overlap": 1.0,
                              "source": paths[b], "target": paths[a], "max_distance": ROOM_GATE,
                              "init": (perturbation(late_rng if late_rng is not None and k > 0 else rng, 0.75, 0.015) @ gt)
                              .flatten().tolist(), "gt": gt.flatten().tolist()})
    return pairs


def prepare(outdir):
    data = os.path.join(BUNNY, "stanford_bunny_scans", "data")
    os.makedirs(outdir, exist_ok=True)
    poses = read_conf(os.path.join(data, "bun.conf"))
    full, down = {}, {}
    for s in SCANS:
        p = o3d.io.read_point_cloud(os.path.join(data, s + ".ply"))
        p.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
        p.orient_normals_towards_camera_location(np.zeros(3))
        o3d.io.write_point_cloud(os.path.join(outdir, s + "_full.ply"), p)
        d = p.voxel_down_sample(GLOBAL_VOXEL)
        d.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * GLOBAL_VOXEL, max_nn=30))
        d.orient_normals_towards_camera_location(np.zeros(3))
        o3d.io.write_point_cloud(os.path.join(outdir, s + "_v4mm.ply"), d)
        full[s], down[s] = p, d
    rng = np.random.default_rng(7)
    pairs = []
    for i, a in enumerate(SCANS):
        for b in SCANS[i + 1:]:
            gt = np.linalg.inv(poses[a]) @ poses[b]  # T_a_b: source b into target a
            ov = overlap(down[b], down[a], gt, 2 * GLOBAL_VOXEL)
            if ov < 0.3:
                continue
            if ov >= 0.5:  # local pairs: perturbed ground truth
                for k in range(2):
                    P = np.eye(4)
                    P[:3, :3] = random_rotation(rng, math.radians(6))
                    P[:3, 3] = rng.uniform(-0.006, 0.006, size=3)
                    pairs.append({"name": f"{b}->{a}#{k}", "kind": "local", "overlap": ov,
                                  "source": os.path.join(outdir, b + "_full.ply"), "target": os.path.join(outdir, a + "_full.ply"),
                                  "max_distance": 0.01, "init": (P @ gt).flatten().tolist(), "gt": gt.flatten().tolist()})
            # global pairs: any rotation, translation up to 0.2 m (init = identity)
            M = np.eye(4)
            M[:3, :3] = random_rotation(rng, math.pi)
            M[:3, 3] = rng.uniform(-0.2, 0.2, size=3)
            moved = o3d.geometry.PointCloud(down[b])
            moved.transform(M)
            name = f"{b}->{a}_global"
            path = os.path.join(outdir, f"{b}_to_{a}_moved_v4mm.ply")
            o3d.io.write_point_cloud(path, moved)
            pairs.append({"name": name, "kind": "global", "overlap": ov, "source": path,
                          "target": os.path.join(outdir, a + "_v4mm.ply"), "voxel": GLOBAL_VOXEL,
                          "init": np.eye(4).flatten().tolist(), "gt": (gt @ np.linalg.inv(M)).flatten().tolist()})
    pairs += prepare_colored(outdir, np.random.default_rng(11))
    pairs += prepare_room(outdir, np.random.default_rng(13))
    json.dump({"pairs": pairs}, open(os.path.join(outdir, "pairs.json"), "w"), indent=1)
    count = {k: len([p for p in pairs if p["kind"] == k]) for k in ("local", "global", "colored", "local_large")}
    print(f"{count['local']} local, {count['global']} global, {count['colored']} coloured, {count['local_large']} large-scale pairs"
          f" -> {outdir}/pairs.json")


def errors(T, gt):
    D = np.linalg.inv(T) @ gt
    c = max(-1.0, min(1.0, (np.trace(D[:3, :3]) - 1) / 2))
    return math.degrees(math.acos(c)), float(np.linalg.norm(T[:3, 3] - gt[:3, 3]))


def run(pairs_path, out_path):
    pairs = json.load(open(pairs_path))["pairs"]
    out = open(out_path, "w")
    cache = {}

    def load(p):
        if p not in cache:
            cache[p] = o3d.io.read_point_cloud(p)
        return cache[p]

    def emit(pair, method, seconds, T, fitness, rmse, points):
        rot, tr = errors(np.asarray(T), np.array(pair["gt"]).reshape(4, 4))
        out.write(json.dumps({"peer": "open3d", "pair": pair["name"], "kind": pair["kind"], "method": method, "seconds": seconds,
                              "rot_err_deg": rot, "trans_err": tr, "fitness": fitness, "rmse": rmse, "points": points}) + "\n")
        out.flush()

    crit = reg.ICPConvergenceCriteria(relative_fitness=1e-6, relative_rmse=1e-6, max_iteration=30)
    for pair in pairs:
        src, tgt = load(pair["source"]), load(pair["target"])
        init = np.array(pair["init"]).reshape(4, 4)
        n = len(src.points)
        if pair["kind"] == "local":
            d = pair["max_distance"]
            for method, est, fn in [("point_to_point", reg.TransformationEstimationPointToPoint(), reg.registration_icp),
                                    ("point_to_plane", reg.TransformationEstimationPointToPlane(), reg.registration_icp),
                                    ("gicp", reg.TransformationEstimationForGeneralizedICP(), reg.registration_generalized_icp)]:
                t = time.perf_counter()
                r = fn(src, tgt, d, init, est, crit)
                emit(pair, method, time.perf_counter() - t, r.transformation, r.fitness, r.inlier_rmse, n)
        elif pair["kind"] == "local_large":
            d = pair["max_distance"]
            for method, est, fn in [("point_to_plane", reg.TransformationEstimationPointToPlane(), reg.registration_icp),
                                    ("gicp", reg.TransformationEstimationForGeneralizedICP(), reg.registration_generalized_icp)]:
                t = time.perf_counter()
                r = fn(src, tgt, d, init, est, crit)
                emit(pair, f"{method}@{pair['scale']}", time.perf_counter() - t, r.transformation, r.fitness, r.inlier_rmse, n)
        elif pair["kind"] == "colored":
            t = time.perf_counter()
            try:
                r = reg.registration_colored_icp(src, tgt, pair["max_distance"], init,
                                                 reg.TransformationEstimationForColoredICP(lambda_geometric=0.968), crit)
                emit(pair, "colored", time.perf_counter() - t, r.transformation, r.fitness, r.inlier_rmse, n)
            except RuntimeError:  # Open3D throws when an iteration has no correspondence: a failed run
                emit(pair, "colored", time.perf_counter() - t, init, 0.0, 0.0, n)
        else:
            v = pair["voxel"]
            t = time.perf_counter()
            fs = reg.compute_fpfh_feature(src, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * v, max_nn=100))
            ft = reg.compute_fpfh_feature(tgt, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * v, max_nn=100))
            tf = time.perf_counter() - t
            out.write(json.dumps({"peer": "open3d", "pair": pair["name"], "kind": "fpfh", "method": "fpfh", "seconds": tf / 2,
                                  "points": n}) + "\n")
            t = time.perf_counter()
            r = reg.registration_ransac_based_on_feature_matching(
                src, tgt, fs, ft, True, 1.5 * v, reg.TransformationEstimationPointToPoint(False), 3,
                [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(1.5 * v)],
                reg.RANSACConvergenceCriteria(100000, 0.999))
            emit(pair, "ransac", time.perf_counter() - t, r.transformation, r.fitness, r.inlier_rmse, n)
            ri = reg.registration_icp(src, tgt, 1.5 * v, r.transformation, reg.TransformationEstimationPointToPlane(), crit)
            emit(pair, "ransac+icp", time.perf_counter() - t, ri.transformation, ri.fitness, ri.inlier_rmse, n)
            t = time.perf_counter()
            r = reg.registration_fgr_based_on_feature_matching(
                src, tgt, fs, ft, reg.FastGlobalRegistrationOption(maximum_correspondence_distance=1.5 * v))
            emit(pair, "fgr", time.perf_counter() - t, r.transformation, r.fitness, r.inlier_rmse, n)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "prepare":
        prepare(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "run":
        run(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)

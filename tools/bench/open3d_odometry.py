#!/usr/bin/python3
"""Open3D baselines for the hand-held SfM comparison.

Runs two Open3D 0.16 pipelines on a 7-Scenes / 3DMatch / SUN3D frame folder
(frame-NNNNNN.color.png, .depth.png in mm, camera-intrinsics.txt) and writes
each result as a TUM trajectory that `rir_eval_sfm` scores with the same ATE
definition as our own SfM:

  odometry   frame-to-frame RGB-D odometry (hybrid photometric + geometric
             term), chained: OUT/open3d_odometry/trajectory.txt
  posegraph  the pose-graph stage of Open3D's reconstruction system
             (make_fragments): odometry edges between consecutive frames, loop
             edges between keyframes (every --keyframe_every frames) verified
             by the same odometry, then global Levenberg-Marquardt
             optimisation with line-process edge pruning:
             OUT/open3d_posegraph/trajectory.txt

Differences from make_fragments, on purpose: loop edges are initialised from
the odometry chain instead of ORB + five-point RANSAC (Debian's python3 has
no cv2 here; the chain is a good start on 50 frames, so this favours
Open3D), and no TSDF integration is done (only poses are compared).

Prints one JSON line per method: {"method", "frames", "wall_s", "cpu_s"}.
Needs Debian python3-open3d (0.16) and numpy; run with /usr/bin/python3.

  /usr/bin/python3 open3d_odometry.py FRAME_FOLDER OUT_DIR [--methods ...]
"""

import argparse
import glob
import json
import os
import re
import sys
import time

import numpy as np
import open3d as o3d

# Timestamps must match the ground truth that rir's FrameFolder reader
# attaches: frame number / 30 s (engine/vision/io/reader_frame_folder.cc).
FRAME_RATE_HZ = 30.0


def read_intrinsics(folder, width, height):
    # In the folder or its parent, as rir's FrameFolder reader looks (3DMatch
    # keeps one file beside its fragment folders).
    path = os.path.join(folder, "camera-intrinsics.txt")
    if not os.path.exists(path):
        path = os.path.join(os.path.dirname(os.path.abspath(folder)),
                            "camera-intrinsics.txt")
    k = np.loadtxt(path)
    if k.shape != (3, 3):
        sys.exit(f"{path}: expected a 3x3 matrix, got shape {k.shape}")
    return o3d.camera.PinholeCameraIntrinsic(width, height, k[0, 0], k[1, 1],
                                             k[0, 2], k[1, 2])


def list_frames(folder):
    numbers = []
    for path in glob.glob(os.path.join(folder, "frame-*.color.png")):
        match = re.search(r"frame-(\d+)\.color\.png$", path)
        if match:
            numbers.append(int(match.group(1)))
    if not numbers:
        sys.exit(f"{folder}: no frame-NNNNNN.color.png files")
    return sorted(numbers)


def read_rgbd(folder, number, max_depth_m):
    stem = os.path.join(folder, f"frame-{number:06d}")
    color = o3d.io.read_image(stem + ".color.png")
    depth = o3d.io.read_image(stem + ".depth.png")
    return o3d.geometry.RGBDImage.create_from_color_and_depth(
        color, depth, depth_scale=1000.0, depth_trunc=max_depth_m,
        convert_rgb_to_intensity=True)


def odometry(source, target, intrinsic, init, args):
    option = o3d.pipelines.odometry.OdometryOption(
        depth_diff_max=args.max_depth_diff_m, depth_max=args.max_depth_m)
    return o3d.pipelines.odometry.compute_rgbd_odometry(
        source, target, intrinsic, init,
        o3d.pipelines.odometry.RGBDOdometryJacobianFromHybridTerm(), option)


def quaternion_xyzw(r):
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd)."""
    trace = np.trace(r)
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s,
             (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def write_tum(path, numbers, world_from_camera):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        for number, pose in zip(numbers, world_from_camera):
            t = pose[:3, 3]
            q = quaternion_xyzw(pose[:3, :3])
            f.write(f"{number / FRAME_RATE_HZ:.6f} {t[0]:.9f} {t[1]:.9f} "
                    f"{t[2]:.9f} {q[0]:.9f} {q[1]:.9f} {q[2]:.9f} "
                    f"{q[3]:.9f}\n")
    os.replace(tmp, path)  # atomic: a reader never sees half a trajectory


def run_odometry(args, numbers, intrinsic):
    images = [read_rgbd(args.folder, n, args.max_depth_m) for n in numbers]
    poses = [np.identity(4)]
    for s in range(len(images) - 1):
        ok, target_from_source, _ = odometry(images[s], images[s + 1],
                                             intrinsic, np.identity(4),
                                             args)
        if not ok:  # keep going from a standstill guess, as make_fragments does
            target_from_source = np.identity(4)
        poses.append(poses[-1] @ np.linalg.inv(target_from_source))
    return poses


def run_posegraph(args, numbers, intrinsic):
    images = [read_rgbd(args.folder, n, args.max_depth_m) for n in numbers]
    graph = o3d.pipelines.registration.PoseGraph()
    chain = [np.identity(4)]  # world_from_camera by the odometry chain
    graph.nodes.append(o3d.pipelines.registration.PoseGraphNode(chain[0]))
    n = len(images)
    for s in range(n - 1):
        ok, trans, info = odometry(images[s], images[s + 1], intrinsic,
                                   np.identity(4), args)
        if not ok:
            trans, info = np.identity(4), np.identity(6)
        chain.append(chain[-1] @ np.linalg.inv(trans))
        graph.nodes.append(o3d.pipelines.registration.PoseGraphNode(chain[-1]))
        graph.edges.append(o3d.pipelines.registration.PoseGraphEdge(
            s, s + 1, trans, info, uncertain=False))
    k = args.keyframe_every
    for s in range(0, n, k):
        for t in range(s + 2, n):
            if t % k != 0:
                continue
            init = np.linalg.inv(chain[t]) @ chain[s]  # target_from_source
            ok, trans, info = odometry(images[s], images[t], intrinsic, init,
                                       args)
            if ok:
                graph.edges.append(o3d.pipelines.registration.PoseGraphEdge(
                    s, t, trans, info, uncertain=True))
    option = o3d.pipelines.registration.GlobalOptimizationOption(
        max_correspondence_distance=args.max_depth_diff_m,
        edge_prune_threshold=0.25, preference_loop_closure=0.1,
        reference_node=0)
    o3d.pipelines.registration.global_optimization(
        graph, o3d.pipelines.registration.GlobalOptimizationLevenbergMarquardt(),
        o3d.pipelines.registration.GlobalOptimizationConvergenceCriteria(),
        option)
    return [node.pose for node in graph.nodes]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder")
    parser.add_argument("out")
    parser.add_argument("--methods", nargs="+",
                        default=["odometry", "posegraph"],
                        choices=["odometry", "posegraph"])
    # make_fragments defaults (Open3D reconstruction_system config).
    parser.add_argument("--max_depth_m", type=float, default=3.0)
    parser.add_argument("--max_depth_diff_m", type=float, default=0.07)
    parser.add_argument("--keyframe_every", type=int, default=5)
    args = parser.parse_args()
    if not os.path.isdir(args.folder):
        sys.exit(f"{args.folder}: no such frame folder")
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    numbers = list_frames(args.folder)
    first = o3d.io.read_image(
        os.path.join(args.folder, f"frame-{numbers[0]:06d}.color.png"))
    height, width = np.asarray(first).shape[:2]
    intrinsic = read_intrinsics(args.folder, width, height)
    runners = {"odometry": run_odometry, "posegraph": run_posegraph}
    for method in args.methods:
        wall0, cpu0 = time.perf_counter(), time.process_time()
        poses = runners[method](args, numbers, intrinsic)
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        write_tum(os.path.join(args.out, f"open3d_{method}", "trajectory.txt"),
                  numbers, poses)
        print(json.dumps({"method": f"open3d_{method}", "frames": len(numbers),
                          "wall_s": round(wall, 3), "cpu_s": round(cpu, 3)}),
              flush=True)


if __name__ == "__main__":
    main()

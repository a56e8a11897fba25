#!/usr/bin/python3
"""Open3D's RGB-D odometry on a one-camera rig sequence, as the peer of
recognition/Localize on the same frames from the same start.

    /usr/bin/python3 tools/open3d_odometry.py SEQ OUT.tsv \
        [--perturb-m 0.03] [--perturb-deg 3]

SEQ is a rig sequence (rir convert writes one) with groundtruth.txt. The
first pose is frame 0's ground truth perturbed as recognition/Localize's
perturb_m / perturb_deg perturb it (x in the world, a turn about the world's
z axis); each next pose chains Open3D's frame-to-frame estimate
(compute_rgbd_odometry, hybrid colour + depth term, from the identity).
Odometry uses no map: it cannot correct the start's error and it drifts,
where Localize matches every frame against the place's keyframes.

OUT.tsv gets one line per frame: index, error_m, error_deg against the
ground truth. The last line on stdout is the summary:
"open3d odometry: N frames, error median X cm / Y deg, worst Z cm".
Needs Debian's python3-open3d (it runs with the system python3).
"""

import argparse
import math
import os
import statistics
import sys

try:
    import numpy as np
    import open3d as o3d
except ImportError as e:  # pragma: no cover - depends on the machine
    sys.exit("open3d_odometry.py: %s (apt-get install python3-open3d; run "
             "with /usr/bin/python3)" % e)


def read_yaml_scalar(path, key):
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith(key + ":"):
                return line.split(":", 1)[1].strip()
    return None


def read_camera(seq):
    path = os.path.join(seq, "rig.yaml")
    values = {}
    cameras = 0
    with open(path) as f:
        for line in f:
            s = line.strip().lstrip("- ").strip()
            if s.startswith("name:"):
                cameras += 1
            for key in ("width", "height", "fx", "fy", "cx", "cy"):
                if s.startswith(key + ":") and key not in values:
                    values[key] = float(s.split(":", 1)[1])
    if cameras != 1:
        sys.exit("%s: %d cameras; this peer runs on one-camera sequences" %
                 (path, cameras))
    missing = [k for k in ("width", "height", "fx", "fy", "cx", "cy")
               if k not in values]
    if missing:
        sys.exit("%s: no %s" % (path, ", ".join(missing)))
    return values


def quat_to_matrix(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    return np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw),
         2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz),
         2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw),
         1 - 2 * (qx * qx + qy * qy)]])


def read_truth(seq):
    path = os.path.join(seq, "groundtruth.txt")
    poses = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            if not line.strip() or line.startswith("#"):
                continue
            v = line.split()
            if len(v) != 8:
                sys.exit("%s:%d: expected 8 columns (t tx ty tz qx qy qz qw)"
                         % (path, number))
            t = np.eye(4)
            t[:3, :3] = quat_to_matrix(*map(float, v[4:8]))
            t[:3, 3] = list(map(float, v[1:4]))
            poses.append(t)
    return poses


def rotation_deg(a, b):
    r = a[:3, :3].T @ b[:3, :3]
    c = max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0))
    return math.degrees(math.acos(c))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("seq")
    parser.add_argument("out")
    parser.add_argument("--perturb-m", type=float, default=0.03)
    parser.add_argument("--perturb-deg", type=float, default=3.0)
    args = parser.parse_args()

    cam = read_camera(args.seq)
    scale = float(read_yaml_scalar(os.path.join(args.seq, "rig.yaml"),
                                   "depth_png_scale") or 1000)
    truth = read_truth(args.seq)
    intrinsic = o3d.camera.PinholeCameraIntrinsic(
        int(cam["width"]), int(cam["height"]), cam["fx"], cam["fy"],
        cam["cx"], cam["cy"])
    color_dir = os.path.join(args.seq, "cam0", "color")
    depth_dir = os.path.join(args.seq, "cam0", "depth")
    names = sorted(os.listdir(color_dir))
    if len(names) != len(truth):
        sys.exit("%s: %d colour images, %d ground-truth poses" %
                 (args.seq, len(names), len(truth)))

    def rgbd(name):
        color = o3d.io.read_image(os.path.join(color_dir, name))
        depth = o3d.io.read_image(os.path.join(depth_dir, name))
        return o3d.geometry.RGBDImage.create_from_color_and_depth(
            color, depth, depth_scale=scale, depth_trunc=10.0,
            convert_rgb_to_intensity=True)

    yaw = math.radians(args.perturb_deg)
    turn = np.eye(4)
    turn[:2, :2] = [[math.cos(yaw), -math.sin(yaw)],
                    [math.sin(yaw), math.cos(yaw)]]
    pose = truth[0].copy()
    pose[:3, :3] = turn[:3, :3] @ pose[:3, :3]
    pose[0, 3] += args.perturb_m
    option = o3d.pipelines.odometry.OdometryOption()
    jacobian = o3d.pipelines.odometry.RGBDOdometryJacobianFromHybridTerm()
    errors = []
    previous = rgbd(names[0])
    failures = 0
    with open(args.out + ".tmp", "w") as out:
        out.write("# index\terror_m\terror_deg\n")
        for i, name in enumerate(names):
            if i > 0:
                current = rgbd(name)
                # T maps points of the source (current) frame into the
                # target (previous) frame: previous_from_current.
                ok, t, _ = o3d.pipelines.odometry.compute_rgbd_odometry(
                    current, previous, intrinsic, np.eye(4), jacobian, option)
                if ok:
                    pose = pose @ t
                else:
                    failures += 1  # keeps the previous pose
                previous = current
            e_m = float(np.linalg.norm(pose[:3, 3] - truth[i][:3, 3]))
            e_deg = rotation_deg(pose, truth[i])
            errors.append((e_m, e_deg))
            out.write("%d\t%.6f\t%.4f\n" % (i, e_m, e_deg))
    os.replace(args.out + ".tmp", args.out)
    print("open3d odometry: %d frames, error median %.2f cm / %.2f deg, "
          "worst %.2f cm, %d odometry failures" %
          (len(errors), 100 * statistics.median(e[0] for e in errors),
           statistics.median(e[1] for e in errors),
           100 * max(e[0] for e in errors), failures))


if __name__ == "__main__":
    main()

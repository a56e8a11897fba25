#!/usr/bin/python3
"""Where a simulated SfM run is wrong, and which loops put it there.

  sfm_blocks.py TRUTH_DIR TRAJECTORY [PAIRS_JSON [PART...]]

TRUTH_DIR: a rig sequence's index files (groundtruth.txt, rig.yaml), e.g.
the `truth/` folder tools/bench/sfm_tea.sh writes. TRAJECTORY: a TUM file
(world_from_base): the run's trajectory.txt or a stage dump of
`sfm.debug_dir` (chain_N.txt, pose_graph_N.txt, adjusted_N.txt).

Prints the ATE after a 2-D rigid fit to the truth, the RMSE of the rest
after a second fit that leaves out the frames more than 0.5 m off, and the
blocks of such frames (a block is what a part of the scan placed wrong as a
whole looks like). With PAIRS_JSON (a report.json, or debug_dir/pairs_0.json
of a run that has not finished): the station breaks (consecutive frames no
accepted sequential pair spans) and, for each block or each PART given as
FIRST-LAST, its accepted loops to the other frames grouped by their error
against the truth (through the nominal rig.yaml; shifts rounded to 0.8 m)
and by the other end's frame range, with their inliers: a twin shows as many
weak loops with one shift, true revisits as loops with error ~0.

Plain Python 3 and PyYAML (Debian python3-yaml). plugins/sfm/README.md
("Replay tool") says where it fits.
"""
import json
import math
import sys

try:
    import yaml
except ImportError:
    sys.exit("sfm_blocks.py: needs PyYAML (apt install python3-yaml)")

BLOCK_M = 0.5  # a frame further than this from the truth is misplaced


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


class Pose:
    """A rigid transform: unit quaternion (w, x, y, z) and translation."""

    def __init__(self, q, t):
        n = math.sqrt(sum(c * c for c in q))
        self.q = tuple(c / n for c in q)
        self.t = tuple(t)

    def rotate(self, v):
        w, x, y, z = self.q
        return qmul(qmul(self.q, (0.0, *v)), (w, -x, -y, -z))[1:]

    def __mul__(self, o):
        r = self.rotate(o.t)
        return Pose(qmul(self.q, o.q), [r[i] + self.t[i] for i in range(3)])

    def inverse(self):
        w, x, y, z = self.q
        inv = Pose((w, -x, -y, -z), (0, 0, 0))
        return Pose(inv.q, [-c for c in inv.rotate(self.t)])

    def yaw(self):
        w, x, y, z = self.q
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def read_tum(path):
    """{stamp in microseconds: Pose}; comment and blank lines skipped."""
    out = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if line.startswith('#') or not line.strip():
                continue
            v = line.split()
            if len(v) != 8:
                sys.exit(f"{path}:{n}: expected 8 numbers (TUM), got {len(v)}")
            v = [float(x) for x in v]
            out[round(v[0] * 1e6)] = Pose((v[7], v[4], v[5], v[6]), v[1:4])
    if not out:
        sys.exit(f"{path}: no poses")
    return out


def fit_2d(pairs):
    """(theta, tx, ty) with truth ~ R(theta) est + t, least squares."""
    n = len(pairs)
    ex = sum(e[0] for e, _ in pairs) / n
    ey = sum(e[1] for e, _ in pairs) / n
    gx = sum(g[0] for _, g in pairs) / n
    gy = sum(g[1] for _, g in pairs) / n
    sc = sum((e[0] - ex) * (g[0] - gx) + (e[1] - ey) * (g[1] - gy)
             for e, g in pairs)
    ss = sum((e[0] - ex) * (g[1] - gy) - (e[1] - ey) * (g[0] - gx)
             for e, g in pairs)
    th = math.atan2(ss, sc)
    c, s = math.cos(th), math.sin(th)
    return th, gx - (c * ex - s * ey), gy - (s * ex + c * ey)


def errors_m(est, truth, keys, fit):
    th, tx, ty = fit
    c, s = math.cos(th), math.sin(th)
    return {k: math.hypot(c * est[k].t[0] - s * est[k].t[1] + tx - truth[k].t[0],
                          s * est[k].t[0] + c * est[k].t[1] + ty - truth[k].t[1])
            for k in keys}


def rms(values):
    values = list(values)
    return math.sqrt(sum(v * v for v in values) / len(values)) if values else 0.0


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    truth_dir, trajectory = argv[1], argv[2]
    truth = read_tum(truth_dir + '/groundtruth.txt')
    est = read_tum(trajectory)
    stamps = sorted(truth)
    frame_of = {k: i for i, k in enumerate(stamps)}
    keys = [k for k in stamps if k in est]
    if len(keys) < 3:
        sys.exit(f"{trajectory}: fewer than 3 stamps in common with the truth")
    e = errors_m(est, truth, keys, fit_2d([(est[k].t, truth[k].t) for k in keys]))
    print(f"{len(keys)} of {len(stamps)} frames placed; ATE (2-D fit) "
          f"{100 * rms(e.values()):.2f} cm, max {max(e.values()):.2f} m")
    good = [k for k in keys if e[k] <= BLOCK_M]
    if len(good) >= 3 and len(good) < len(keys):
        e = errors_m(est, truth, keys, fit_2d([(est[k].t, truth[k].t) for k in good]))
        print(f"fit without the {len(keys) - len(good)} frames > {BLOCK_M} m "
              f"off: the rest {100 * rms(e[k] for k in keys if e[k] <= BLOCK_M):.2f} cm")
    blocks = []
    for f in sorted(frame_of[k] for k in keys if e[k] > BLOCK_M):
        if blocks and f - blocks[-1][1] <= 5:
            blocks[-1][1] = f
        else:
            blocks.append([f, f])
    for b0, b1 in blocks:
        off = [e[stamps[f]] for f in range(b0, b1 + 1) if stamps[f] in est]
        print(f"  block {b0}-{b1} ({b1 - b0 + 1} frames): "
              f"{min(off):.2f}-{max(off):.2f} m off")
    if len(argv) < 4:
        return
    with open(argv[3]) as f:
        pairs = json.load(f).get('aligned_pairs')
    if pairs is None:
        sys.exit(f"{argv[3]}: no aligned_pairs (not a PanoramicSfm report)")
    with open(truth_dir + '/rig.yaml') as f:
        rig = yaml.safe_load(f)
    mounts = []
    for cam in rig['cameras']:
        m = cam['base_from_camera']
        q = m['quaternion_xyzw']
        mounts.append(Pose((q[3], q[0], q[1], q[2]), m['translation_m']))

    def truth_error_m(p):
        measured = (mounts[p['camera_a']] * Pose(p['a_from_b_q_wxyz'], p['a_from_b_t_m'])
                    * mounts[p['camera_b']].inverse())
        true = truth[stamps[p['frame_a']]].inverse() * truth[stamps[p['frame_b']]]
        d = measured.inverse() * true
        return math.hypot(d.t[0], d.t[1])

    spanned = set()
    for p in pairs:
        if not p['loop'] and p['accepted']:
            spanned.update(range(p['frame_a'], p['frame_b']))
    breaks = [f for f in range(len(stamps) - 1) if f not in spanned]
    print(f"{len(breaks)} station breaks (f | f+1 spanned by no accepted "
          f"sequential pair): {' '.join(map(str, breaks))}")
    parts = [tuple(map(int, a.split('-'))) for a in argv[4:]] or blocks
    for first, last in parts:
        inside = lambda f: first <= f <= last  # noqa: E731
        groups = {}
        for p in pairs:
            if not p['loop'] or not p['accepted'] or \
                    inside(p['frame_a']) == inside(p['frame_b']):
                continue
            other = p['frame_b'] if inside(p['frame_a']) else p['frame_a']
            err = truth_error_m(p)
            shift = 0.0 if err < 0.2 else round(err / 0.8) * 0.8
            groups.setdefault((shift, other // 500 * 500), []).append(p['inliers'])
        print(f"part {first}-{last}: accepted loops to the other frames")
        for (shift, other), inliers in sorted(groups.items()):
            kind = 'true' if shift == 0 else f'shift ~{shift:.1f} m'
            print(f"  {kind:14s} other end {other}-{other + 499}: {len(inliers):4d} "
                  f"loops, inliers sum {sum(inliers)}, max {max(inliers)}")


if __name__ == '__main__':
    main(sys.argv)

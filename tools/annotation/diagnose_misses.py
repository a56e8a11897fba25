#!/usr/bin/python3
"""Where propagation recall is lost: a per-pixel breakdown of the misses.

usage: /usr/bin/python3 diagnose_misses.py SEQ PLACE STRIDE TICK [TICK ...]

SEQ is a simulator rig sequence (ground-truth labels, groundtruth.txt and
rig_groundtruth.yaml), PLACE the place directory a train graph wrote from it
with ground-truth poses (selection.yaml, labels/<camera>/NNNNNN.png; the
annotated views' own maps are there too), STRIDE the graph's stride, TICKs the
ticks (all cameras) to look at. Needs numpy, PyYAML and Open3D (Debian's
python3-open3d, hence /usr/bin/python3) to read the PNGs.

A miss is a pixel with a ground-truth label and valid depth that PLACE left
unlabelled. Each miss is back-projected with the true pose and looked up in
every selected (annotated) view: nearest pixel, depth agreement within 3 % of
the view's depth, annotated label there, colour within 40 (mean abs BGR), as
PropagateLabels' `transfer: lookup` does (without its interpolation and
neighbour search). The first failing reason over all views names the class:
  A  in no selected view's field of view and depth range (view selection)
  B  in view, but occluded or without depth in every one (view selection)
  C  seen with agreeing depth, but unannotated there (annotator)
  D  seen and annotated, colour disagrees in every such view
  E1 votes exist but two labels tie (fragmented ids)
  E2 a clear vote exists: the transfer lost it (splat: footprints, holes)
Also prints the misses per ground-truth category.
"""
import collections
import sys

import numpy as np
import open3d as o3d
import yaml


def quat_to_r(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def pose(t, q):
    m = np.eye(4)
    m[:3, :3] = quat_to_r(q)
    m[:3, 3] = t
    return m


def main():
    seq, place, stride = sys.argv[1], sys.argv[2], int(sys.argv[3])
    ticks = [int(t) for t in sys.argv[4:]]
    rig = yaml.safe_load(open(seq + '/rig_groundtruth.yaml'))
    cams = rig['cameras']
    scale = rig.get('depth_png_scale', 1000)
    base = [pose([float(x) for x in l.split()[1:4]], [float(x) for x in l.split()[4:8]])
            for l in open(seq + '/groundtruth.txt') if not l.startswith('#')]
    bfc = [pose(c['base_from_camera']['translation_m'], c['base_from_camera']['quaternion_xyzw'])
           for c in cams]
    wfc = lambda tick, cam: base[tick * stride] @ bfc[cam]
    read = lambda path: np.asarray(o3d.io.read_image(path)).astype(np.int64)

    def load(tick, cam):
        name, f = cams[cam]['name'], '%06d.png' % (tick * stride)
        return (read(f'{seq}/{name}/depth/{f}') / scale, read(f'{seq}/{name}/color/{f}'),
                read(f'{seq}/labels/{name}/{f}'))

    def placed(tick, cam):
        return read(f"{place}/labels/{cams[cam]['name']}/{tick:06d}.png")

    views = []
    for s in yaml.safe_load(open(place + '/selection.yaml'))['images']:
        d, col, _ = load(s['tick'], s['camera'])
        views.append((s['camera'], d, col, placed(s['tick'], s['camera']),
                      np.linalg.inv(wfc(s['tick'], s['camera']))))
    truth_category = {i['id']: i['category']
                      for i in yaml.safe_load(open(seq + '/instances.yaml'))['instances']}
    total, by_category = collections.Counter(), collections.defaultdict(collections.Counter)
    for t in ticks:
        for c, cam in enumerate(cams):
            d, col, truth = load(t, c)
            valid = (d > 0) & (truth > 0)
            vv, uu = np.nonzero(valid & (placed(t, c) == 0))
            total['evaluated'] += int(valid.sum())
            total['missed'] += len(vv)
            if len(vv) == 0:
                continue
            z = d[vv, uu]
            x = wfc(t, c) @ np.stack([(uu - cam['cx']) / cam['fx'] * z,
                                      (vv - cam['cy']) / cam['fy'] * z, z, np.ones_like(z)])
            n = len(z)
            in_view, agree, labelled = (np.zeros(n, bool) for _ in range(3))
            votes = []
            for cs, ds, cols, ann, from_world in views:
                s = cams[cs]
                p = from_world @ x
                ok = (p[2] >= s['depth_min_m']) & (p[2] <= s['depth_max_m'])
                zs = np.where(ok, p[2], 1.0)
                us = np.floor(s['fx'] * p[0] / zs + s['cx'] + 0.5).astype(int)
                vs = np.floor(s['fy'] * p[1] / zs + s['cy'] + 0.5).astype(int)
                ok &= (us >= 0) & (vs >= 0) & (us < s['width']) & (vs < s['height'])
                us, vs = np.where(ok, us, 0), np.where(ok, vs, 0)
                ag = ok & (ds[vs, us] > 0) & (np.abs(ds[vs, us] - zs) <= 0.03 * zs)
                lb = ag & (ann[vs, us] > 0)
                co = lb & (np.abs(cols[vs, us] - col[vv, uu]).sum(axis=1) <= 120)
                in_view |= ok
                agree |= ag
                labelled |= lb
                votes.append(np.where(co, ann[vs, us], 0))
            votes = np.stack(votes, axis=1)
            for i in range(n):
                if not in_view[i]:
                    k = 'A  not in any selected view'
                elif not agree[i]:
                    k = 'B  occluded or no depth in all'
                elif not labelled[i]:
                    k = 'C  seen, unannotated there'
                else:
                    ids, counts = np.unique(votes[i][votes[i] > 0], return_counts=True)
                    if len(ids) == 0:
                        k = 'D  colour disagrees'
                    elif (counts == counts.max()).sum() > 1:
                        k = 'E1 tie between labels'
                    else:
                        k = 'E2 clear vote, lost by transfer'
                total[k] += 1
                by_category[truth_category.get(int(truth[vv[i], uu[i]]), '?')][k[:2].strip()] += 1
    print(f"evaluated {total['evaluated']} px, missed {total['missed']} "
          f"({100.0 * total['missed'] / max(1, total['evaluated']):.2f} %)")
    for k in sorted(k for k in total if k[0] in 'ABCDE'):
        print(f'  {k:34s} {total[k]:8d} {100.0 * total[k] / total["missed"]:6.2f} % of missed')
    print('missed px by ground-truth category:')
    for cat, cnt in sorted(by_category.items(), key=lambda x: -sum(x[1].values()))[:12]:
        print(f'  {cat:14s} {sum(cnt.values()):7d}  ' + ' '.join(f'{k}:{v}' for k, v in sorted(cnt.items())))


if __name__ == '__main__':
    main()

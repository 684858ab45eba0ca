"""Why the sparse scans of the real traffic drive stand still: the registration cost along the road.

For each frame k from WINDOW on, a map is built from the previous WINDOW frames' points placed at
the dense scans' own odometry (the reference), and frame k's points, downsampled as the odometry
downsamples its registration source (one point per 1.5 m voxel), are slid along the reference's
motion from k-1 to k by an offset s (metres): s = 0 is the reference's pose, s = -step where the
frame would land if it stood still against the last one. The cost at each offset is a robust
one like the odometry's: the mean Geman-McClure kernel of each point's distance to its nearest map
point (a fixed kernel, KERNEL_M, and a map thinned to MAP_VOXEL_M, where KISS-ICP adapts its kernel
and keeps a voxel map; each point's NEAREST nearest map points are found once, at s = 0, so the
cost at large |s| is if anything overstated). Where the minimum sits at 0 the points carry the motion; where it sits at -step
they pull the registration back to standing still.

Point sets: a scan's points by laser (hdl64-rings), sparsified to 16 x 128 (the model's input) or
16 x 1024 (beams only), 5 to 100 m as the odometry takes them; `static` without the points the
shipped default model's mask calls dynamic (glidr augment's labels, one per input point); `off the
road` without the points lower than ROAD_BELOW_M in the sensor frame (the HDL-64E sits 1.73 m above
the road; a plain height cut, enough for this flat drive under a bridge). Beside the landscape, the
odometry itself (glidr.Odometry, KISS-ICP's defaults) on the same points: the distance it travels.
Last, the odometry on 16 x 128 scans with their missing columns drawn in: CHORDS points on the
chord between each two neighbouring columns of a row, where their ranges differ by under JUMP.

    landscape.py SEQUENCE LABELS REFERENCE_POSES OUT_DIR

writes OUT_DIR/landscape.json, landscape.md and landscape.png (the mean cost curves).
"""
import json
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "build" / "python"))
import glidr  # noqa: E402

DYNAMIC = 251          # the mask's label for a dynamic point (glidr augment)
ROAD_BELOW_M = -1.3    # sensor frame z below this: the road
WINDOW = 10            # frames in the map
KERNEL_M = 0.3         # Geman-McClure kernel, metres
SOURCE_VOXEL_M = 1.5   # the odometry's registration source: 1.5 v, v = 1 m
MAP_VOXEL_M = 0.25     # the map's points, thinned
NEAREST = 48           # map candidates kept per source point (found once at s = 0)
OFFSETS = np.round(np.arange(-0.6, 0.401, 0.05), 2)  # metres along the reference's motion
CHORDS = [(7, 0.05), (7, 0.1), (7, 0.2), (3, 0.1)]  # (points between two columns, largest range jump)
SETS = [("16 x 128", 8, "all"), ("16 x 128", 8, "static"), ("16 x 128", 8, "all, off the road"),
        ("16 x 128", 8, "static, off the road"), ("16 x 1024", 1, "all"), ("16 x 1024", 1, "static, off the road")]


def sparse_image(sequence, k, col_stride):
    """Frame k's raw points [N, 4] and its range image by laser, every 4th beam and col_stride-th column."""
    points = glidr.read_bin(sequence / "velodyne" / f"{k:06d}.bin")
    return points, glidr.sparsify(glidr.project(points, sensor="hdl64-rings"), beam_stride=4, col_stride=col_stride)


def in_range(xyz):
    """[N] bool: the points the odometry takes, 5 to 100 m from the sensor."""
    distance = np.linalg.norm(xyz, axis=1)
    return (distance > 5.0) & (distance < 100.0)


def scan(sequence, labels, k, col_stride):
    """[N, 3] metres (sensor frame) of frame k's sparse scan, and each point's mask label."""
    points, image = sparse_image(sequence, k, col_stride)
    label = np.fromfile(labels / f"{k:06d}.label", dtype=np.uint32) & 0xFFFF
    if len(label) != len(points):
        raise SystemExit(f"{labels / f'{k:06d}.label'}: {len(label)} labels for {len(points)} points")
    index = image.point_index.ravel()
    index = index[index >= 0]
    xyz, label = points[index, :3].astype(np.float64), label[index]
    keep = in_range(xyz)
    return xyz[keep], label[keep]


def select(xyz, label, which):
    keep = np.ones(len(xyz), bool)
    if which.startswith("static"):
        keep &= label != DYNAMIC
    if which.endswith("off the road"):
        keep &= xyz[:, 2] > ROAD_BELOW_M
    return xyz[keep]


def thin(xyz, size):
    """One point per voxel of `size` metres (the first), in the input's order."""
    _, first = np.unique(np.floor(xyz / size).astype(np.int64), axis=0, return_index=True)
    return xyz[np.sort(first)]


def nearest_candidates(source, target):
    """[S, NEAREST] indices of the target points nearest each source point (brute force)."""
    k = min(NEAREST, len(target))
    best = np.empty((len(source), k), np.int64)
    for i in range(0, len(source), 256):
        d = ((source[i:i + 256, None, :] - target[None, :, :]) ** 2).sum(-1)
        best[i:i + 256] = np.argpartition(d, k - 1, axis=1)[:, :k]
    return best


def landscape(frames, poses):
    """[frames, offsets] costs and each frame's reference step (m)."""
    R, t = poses[:, :, :3], poses[:, :, 3]
    costs, steps = [], []
    for k in range(WINDOW, len(frames)):
        world = thin(np.concatenate([frames[j] @ R[j].T + t[j] for j in range(k - WINDOW, k)]), MAP_VOXEL_M)
        source = thin(frames[k], SOURCE_VOXEL_M) @ R[k].T + t[k]
        motion = t[k] - t[k - 1]
        step = float(np.linalg.norm(motion))
        along = motion / step if step > 1e-3 else R[k][:, 0]
        candidates = world[nearest_candidates(source, world)]           # [S, NEAREST, 3]
        row = []
        for s in OFFSETS:
            d2 = ((source[:, None, :] + s * along - candidates) ** 2).sum(-1).min(1)
            row.append(float(np.mean(d2 / (d2 + KERNEL_M ** 2))))
        costs.append(row)
        steps.append(step)
    return np.array(costs), np.array(steps)


def with_chords(sequence, k, between, jump):
    """[N, 3] metres: frame k's 16 x 128 points and `between` points on each chord between two
    neighbouring columns of a row whose ranges differ by under `jump` (a share of the nearer)."""
    _, image = sparse_image(sequence, k, col_stride=8)
    xyz, distance = image.xyz.astype(np.float64), image.range.astype(np.float64)   # [3, H, W], [H, W]
    right, right_distance = np.roll(xyz, -1, axis=2), np.roll(distance, -1, axis=1)
    joined = (distance > 0) & (right_distance > 0) & (np.abs(distance - right_distance) < jump * np.minimum(distance, right_distance))
    joined[:, -1] = False                                                          # not across the scan's seam
    out = [xyz.reshape(3, -1).T[distance.ravel() > 0]]
    for f in np.arange(1, between + 1) / (between + 1):
        out.append(((1 - f) * xyz + f * right).reshape(3, -1).T[joined.ravel()])
    out = np.concatenate(out)
    return out[in_range(out)]


def travelled(frames):
    odometry = glidr.Odometry()
    for xyz in frames:
        odometry.register_frame(xyz.astype(np.float32))
    t = odometry.poses[:, :3, 3]
    return float(np.linalg.norm(np.diff(t, axis=0), axis=1).sum())


def picture(rows, step, frames, path):
    """The mean cost against the offset, one curve per point set, each scaled to [0, 1]; `step`
    (m), the reference's median step, marks where a frame that stood still would land."""
    width, height, left, top, bottom = 900, 560, 70, 50, 60
    colours = [(200, 30, 30), (230, 130, 20), (120, 60, 170), (20, 120, 200), (30, 150, 60), (0, 0, 0)]
    image = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(image)
    plot_w, plot_h = width - left - 260, height - top - bottom
    x = lambda s: left + (s - OFFSETS[0]) / (OFFSETS[-1] - OFFSETS[0]) * plot_w  # noqa: E731
    draw.rectangle([left, top, left + plot_w, top + plot_h], outline="black")
    for s in (-0.6, -0.4, -0.2, 0.0, 0.2, 0.4):
        draw.line([x(s), top + plot_h, x(s), top + plot_h + 5], fill="black")
        draw.text((x(s) - 12, top + plot_h + 8), f"{s:+.1f}", fill="black")
    draw.line([x(0), top, x(0), top + plot_h], fill=(160, 160, 160))
    draw.line([x(-step), top, x(-step), top + plot_h], fill=(160, 160, 160))
    draw.text((x(-step) - 40, top + 4), "standing still", fill=(110, 110, 110))
    draw.text((x(0) + 4, top + 16), "moving", fill=(110, 110, 110))
    draw.text((left + plot_w / 2 - 150, height - 28), "offset along the reference's motion (m); 0: the dense odometry's pose",
              fill="black")
    draw.text((8, top + plot_h / 2), "cost\n(scaled)", fill="black")
    draw.text((left, 12), f"Real traffic drive: registration cost along the road, mean over frames {WINDOW}-{frames - 1}", fill="black")
    for i, row in enumerate(rows):
        cost = np.array(row["mean_cost"])
        scaled = (cost - cost.min()) / max(cost.max() - cost.min(), 1e-12)
        points = [(x(s), top + plot_h - c * plot_h) for s, c in zip(OFFSETS, scaled)]
        draw.line(points, fill=colours[i], width=2)
        best = OFFSETS[int(np.argmin(cost))]
        draw.ellipse([x(best) - 4, top + plot_h - 4, x(best) + 4, top + plot_h + 4], fill=colours[i])
        y = top + 10 + 22 * i
        draw.line([left + plot_w + 15, y + 6, left + plot_w + 40, y + 6], fill=colours[i], width=3)
        draw.text((left + plot_w + 45, y), f"{row['scan']}, {row['points']}", fill="black")
    draw.text((left + plot_w + 15, top + 10 + 22 * len(rows)), "dot: the minimum", fill="black")
    image.save(path, format="PNG")


def main():
    if len(sys.argv) != 5:
        raise SystemExit("usage: landscape.py SEQUENCE LABELS REFERENCE_POSES OUT_DIR")
    sequence, labels, reference, out = (Path(a) for a in sys.argv[1:])
    poses = glidr.read_poses(reference)
    frames_of = {}
    rows = []
    for name, col_stride, which in SETS:
        if col_stride not in frames_of:
            frames_of[col_stride] = [scan(sequence, labels, k, col_stride) for k in range(len(poses))]
        frames = [select(xyz, label, which) for xyz, label in frames_of[col_stride]]
        costs, steps = landscape(frames, poses)
        best = OFFSETS[np.argmin(costs, axis=1)]
        mean = costs.mean(axis=0)
        rows.append({"scan": name, "points": which, "points_per_frame": float(np.mean([len(f) for f in frames])),
                     "median_best_offset_m": float(np.median(best)), "share_best_behind_0.1m": float(np.mean(best <= -0.1)),
                     "mean_cost_best_offset_m": float(OFFSETS[int(np.argmin(mean))]),
                     "mean_cost_moving_minus_standing": float(mean[OFFSETS == 0.0][0] - mean[OFFSETS == -0.1][0]),
                     "median_step_m": float(np.median(steps)), "mean_cost": mean.tolist(),
                     "odometry_distance_m": travelled(frames)})
        print(f"{name}, {which}: best offset {rows[-1]['median_best_offset_m']:+.2f} m, "
              f"odometry {rows[-1]['odometry_distance_m']:.2f} m", file=sys.stderr, flush=True)
    chords = []
    for between, jump in CHORDS:
        chords.append({"between": between, "jump": jump,
                       "odometry_distance_m": travelled([with_chords(sequence, k, between, jump) for k in range(len(poses))])})
        print(f"16 x 128 with {between} points a chord (jump {jump}): odometry {chords[-1]['odometry_distance_m']:.2f} m",
              file=sys.stderr, flush=True)
    reference_m = float(np.linalg.norm(np.diff(poses[:, :, 3], axis=0), axis=1).sum())
    out.mkdir(parents=True, exist_ok=True)
    (out / "landscape.json.part").write_text(json.dumps({"offsets_m": OFFSETS.tolist(), "reference_distance_m": reference_m,
                                                          "rows": rows, "chords": chords}, indent=1))
    lines = [f"Reference: the dense scans' odometry, {reference_m:.3f} m over {len(poses)} frames "
             f"(median step {rows[0]['median_step_m']:.3f} m).", "",
             "| scan | points | points a frame | best offset, median over frames (m) | frames best at -0.1 m or behind "
             "| best offset of the mean cost (m) | mean cost at 0 minus at -0.1 m | odometry on these points: distance (m) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['scan']} | {r['points']} | {r['points_per_frame']:.0f} | {r['median_best_offset_m']:+.2f} | "
                     f"{r['share_best_behind_0.1m']:.2f} | {r['mean_cost_best_offset_m']:+.2f} | "
                     f"{r['mean_cost_moving_minus_standing']:+.4f} | {r['odometry_distance_m']:.2f} |")
    lines += ["", "| 16 x 128 with chords: points between two columns | largest range jump | odometry: distance (m) |",
              "|---|---|---|"]
    lines += [f"| {c['between']} | {c['jump']:.0%} | {c['odometry_distance_m']:.2f} |" for c in chords]
    (out / "landscape.md.part").write_text("\n".join(lines) + "\n")
    picture(rows, rows[0]["median_step_m"], len(poses), out / "landscape.png.part")
    for name in ("landscape.json", "landscape.md", "landscape.png"):
        (out / f"{name}.part").rename(out / name)


if __name__ == "__main__":
    main()

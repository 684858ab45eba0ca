"""The mask seen through the camera: each augmented frame's input points that fall in front of the
colour camera of the KITTI raw traffic drive, projected into its picture, dynamic blue and static
red (the mask's colours in every other picture), over the camera frame, with a title and a legend.

    camera_mask.py AUGMENTED_DIR CAMERA_DIR SCAN_DIR OUT_DIR FRAME...

AUGMENTED_DIR is `glidr augment`'s output (labels/NNNNNN.label, one per input point), SCAN_DIR the
input scans (velodyne/NNNNNN.bin), CAMERA_DIR the camera frames (NNNNNN.png). The calibration is
that day's rig as ../shared/data/kitti-raw-2011-09-26-traffic/SOURCE.md gives it: a velodyne point X
lands at P_rect_00 R_rect_00 Tr X (homogeneous), in front of the camera where its depth > 0.5 m.
Points the mask leaves unlabelled (label 0) are not drawn.
"""
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

TR = np.array([7.533745e-03, -9.999714e-01, -6.166020e-04, -4.069766e-03,
               1.480249e-02, 7.280733e-04, -9.998902e-01, -7.631618e-02,
               9.998621e-01, 7.523790e-03, 1.480755e-02, -2.717806e-01]).reshape(3, 4)
R_RECT = np.array([9.999239e-01, 9.837760e-03, -7.445048e-03, -9.869795e-03, 9.999421e-01,
                   -4.278459e-03, 7.402527e-03, 4.351614e-03, 9.999631e-01]).reshape(3, 3)
P_RECT = np.array([7.215377e+02, 0, 6.095593e+02, 0, 0, 7.215377e+02, 1.728540e+02, 0,
                   0, 0, 1, 0]).reshape(3, 4)
STATIC, DYNAMIC = 9, 251
RED, BLUE = (220, 30, 30), (30, 80, 255)


def project(points):
    """Pixel (u, v) and depth of each point in front of the camera, and which points those are."""
    homogeneous = np.hstack([points[:, :3], np.ones((len(points), 1))])
    camera = R_RECT @ (TR @ homogeneous.T)                      # [3, N] rectified camera 0, metres
    image = P_RECT @ np.vstack([camera, np.ones((1, camera.shape[1]))])
    front = camera[2] > 0.5
    return image[0, front] / image[2, front], image[1, front] / image[2, front], camera[2, front], front


def picture(camera_png, scan_bin, label_file, title):
    points = np.fromfile(scan_bin, dtype=np.float32).reshape(-1, 4)
    labels = np.fromfile(label_file, dtype=np.uint32)
    if len(labels) != len(points):
        raise SystemExit(f"{label_file}: {len(labels)} labels for {len(points)} points of {scan_bin}")
    frame = Image.open(camera_png).convert("RGB")
    width, height = frame.size
    u, v, depth, front = project(points)
    semantic = labels[front] & 0xFFFF
    inside = (u >= 0) & (u < width) & (v >= 0) & (v < height) & (semantic > 0)
    draw = ImageDraw.Draw(frame)
    order = np.argsort(-depth[inside])                          # far first: near points on top
    counts = {STATIC: 0, DYNAMIC: 0}
    for x, y, s in zip(u[inside][order], v[inside][order], semantic[inside][order]):
        colour = BLUE if s == DYNAMIC else RED
        counts[DYNAMIC if s == DYNAMIC else STATIC] += 1
        draw.rectangle([x - 1, y - 1, x + 1, y + 1], fill=colour)
    band = Image.new("RGB", (width, 34), (255, 255, 255))       # the title and the legend above
    out = Image.new("RGB", (width, height + 34), (255, 255, 255))
    out.paste(band, (0, 0))
    out.paste(frame, (0, 34))
    text = ImageDraw.Draw(out)
    text.text((6, 3), title, fill=(0, 0, 0))
    text.text((6, 18), f"dynamic ({counts[DYNAMIC]} points)", fill=BLUE)
    text.text((200, 18), f"static ({counts[STATIC]} points)", fill=RED)
    return out


def main(argv):
    if len(argv) < 6:
        raise SystemExit(__doc__)
    augmented, cameras, scans, out = (Path(a) for a in argv[1:5])
    out.mkdir(parents=True, exist_ok=True)
    for frame in argv[5:]:
        stem = f"{int(frame):06d}"
        title = f"KITTI raw 2011-09-26 traffic, frame {int(frame)}: the default model's mask of the LiDAR points, in the camera"
        image = picture(cameras / f"{stem}.png", scans / f"{stem}.bin", augmented / "labels" / f"{stem}.label", title)
        part = out / f".{stem}.png.part"
        image.save(part, format="PNG")
        part.rename(out / f"camera-{stem}.png")


if __name__ == "__main__":
    main(sys.argv)

"""GLiDR (CVPR 2024) in C++, from Python: KITTI I/O, projection, augmentation, odometry, metrics.

Arrays go in as NumPy (float32 points of shape (N, 3) or (N, 4): x, y, z in metres, reflectance)
and come back as NumPy arrays that own their memory. Errors are ValueError (bad content, shapes,
values) or OSError (files that cannot be opened, read or written), with the message the `glidr`
command prints.

    import glidr
    points = glidr.read_bin("sequences/00/velodyne/000000.bin")
    result = glidr.Augmenter().augment(points)      # the shipped default model
    glidr.write_ply("augmented.ply", result.points)
"""
from ._glidr import (  # noqa: F401
    AugmentResult,
    Augmenter,
    Odometry,
    RangeImage,
    ate,
    chamfer,
    emd,
    ground_truth,
    jsd,
    kitti_errors,
    mmd,
    persistence_h0,
    project,
    read_bin,
    read_pcd,
    read_label,
    read_npy,
    read_poses,
    rmse,
    rpe,
    sparsify,
    write_npy,
    write_pcd,
    write_ply,
)

__all__ = [
    "AugmentResult", "Augmenter", "Odometry", "RangeImage", "ate", "chamfer", "emd", "ground_truth", "jsd", "kitti_errors", "mmd",
    "persistence_h0", "project", "read_bin", "read_label", "read_pcd", "read_npy", "read_poses", "rmse", "rpe", "sparsify",
    "write_npy", "write_pcd", "write_ply",
]

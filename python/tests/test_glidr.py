"""The glidr Python module: every function on the real KITTI sample frames, its bad inputs (each a
ValueError or OSError with the command's message), and equality with the `glidr` command's
outputs (the augmented scan and the mask bit for bit, the odometry poses to 1e-9).

Run by ctest (Python.pytest), with PYTHONPATH at the built module, GLIDR_BINARY the command and
GLIDR_SHARED the reference data."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import glidr

SHARED = Path(os.environ.get("GLIDR_SHARED", Path(__file__).resolve().parents[2].parent / "shared"))
KITTI = SHARED / "data" / "kitti-00-sample" / "sequences" / "00"
FRAMES = SHARED / "data" / "kitti-00-frames-0-49" / "sequences" / "00"
BINARY = os.environ.get("GLIDR_BINARY", "glidr")
SCAN = KITTI / "velodyne" / "000000.bin"


def scans():
    return sorted((KITTI / "velodyne").glob("*.bin"))


# ---- I/O and projection ---------------------------------------------------------------------


def test_read_bin_label_poses():
    points = glidr.read_bin(SCAN)
    assert points.dtype == np.float32 and points.shape == (124668, 4)
    assert np.array_equal(points, np.fromfile(SCAN, dtype=np.float32).reshape(-1, 4))
    labels = glidr.read_label(KITTI / "labels" / "000000.label")
    assert labels.dtype == np.uint32 and labels.shape == (124668,)
    poses = glidr.read_poses(FRAMES / "poses.txt")
    assert poses.shape == (50, 4, 4) and np.allclose(poses[0], np.eye(4))


def test_pcd_real_files_and_round_trip(tmp_path):
    real = SHARED / "data" / "pcd-kitti-raw" / "000000000.pcd"
    points = glidr.read_pcd(real)
    body = real.read_bytes()
    start = body.index(b"DATA binary\n") + len(b"DATA binary\n")
    assert points.shape == (119978, 4)  # the header's count; the file has bytes after the last point
    assert np.array_equal(points, np.frombuffer(body[start:start + 119978 * 16], dtype=np.float32).reshape(-1, 4))
    glidr.write_pcd(tmp_path / "a.pcd", points[:100, :3])
    back = glidr.read_pcd(tmp_path / "a.pcd")
    assert np.array_equal(back[:, :3], points[:100, :3]) and not back[:, 3].any()
    (tmp_path / "bad.pcd").write_bytes(b"VERSION 0.7\nFIELDS x y z\n")
    with pytest.raises(ValueError, match="bad.pcd: not a PCD file"):
        glidr.read_pcd(tmp_path / "bad.pcd")
    with pytest.raises(OSError, match="missing.pcd"):
        glidr.read_pcd(tmp_path / "missing.pcd")


def test_npy_round_trip_in_every_dtype(tmp_path):
    for dtype in (np.float32, np.float64, np.uint8, np.int32, np.uint32):
        a = (np.arange(24).reshape(2, 3, 4) % 7).astype(dtype)
        glidr.write_npy(tmp_path / "a.npy", a)
        b = glidr.read_npy(tmp_path / "a.npy")
        assert b.dtype == dtype and np.array_equal(a, b)
        assert np.array_equal(np.load(tmp_path / "a.npy"), a)  # NumPy reads what we write
    fortran = np.asfortranarray(np.random.default_rng(1).random((5, 3)).astype(np.float32))
    np.save(tmp_path / "f.npy", fortran)
    assert np.array_equal(glidr.read_npy(tmp_path / "f.npy"), fortran)


def test_write_ply_with_labels(tmp_path):
    points = glidr.read_bin(SCAN)[:1000]
    glidr.write_ply(tmp_path / "a.ply", points, labels=np.arange(1000, dtype=np.uint32))
    header = (tmp_path / "a.ply").read_bytes()[:400].decode("ascii", "replace")
    assert "element vertex 1000" in header and "property uint label" in header


def test_project_and_sparsify_match_the_command(tmp_path):
    points = glidr.read_bin(SCAN)
    image = glidr.project(points)
    assert (image.height, image.width) == (64, 1024)
    assert image.returns() == 51757  # as `glidr project` reports (README)
    sparse = glidr.sparsify(image)
    assert (sparse.height, sparse.width) == (16, 128)
    assert np.array_equal(sparse.xyz, image.xyz[:, ::4, ::8])
    subprocess.run([BINARY, "project", "--in", str(SCAN), "--out", str(tmp_path / "ri.npy")], check=True, capture_output=True)
    assert np.array_equal(np.load(tmp_path / "ri.npy"), image.xyz)
    assert np.array_equal(glidr.sparsify(image.xyz).xyz, sparse.xyz)  # an (3, H, W) array works too
    labelled = glidr.project(points, labels=glidr.read_label(KITTI / "labels" / "000000.label"))
    assert labelled.label.max() > 0
    vlp = glidr.project(points[:, :3].astype(np.float64), sensor="vlp16")  # a converting copy
    assert vlp.height == 16


# ---- Augmentation ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def augmenter():
    return glidr.Augmenter(threads=2)


def test_augment_equals_the_command_bit_for_bit(augmenter, tmp_path):
    def command(*flags):
        out = tmp_path / ("-".join(flags) or "default")
        subprocess.run([BINARY, "augment", "--in", str(KITTI), "--out", str(out), "--threads", "2", *flags],
                       check=True, capture_output=True)
        return out
    # The command's default SLAM input is the masked one.
    out, outputs, hybrids = command(), command("--slam-points", "output"), command("--slam-points", "hybrid")
    def read(folder, scan):
        return np.fromfile(folder / "velodyne" / scan.name, dtype=np.float32).reshape(-1, 4)
    for scan in scans():
        result = augmenter.augment(glidr.read_bin(scan))
        ours = np.column_stack([result.points, result.intensity])
        assert ours.dtype == np.float32 and np.array_equal(ours, read(outputs, scan)), scan.name
        assert np.array_equal(result.masked_points, read(out, scan)), scan.name
        assert np.array_equal(result.hybrid_points, read(hybrids, scan)), scan.name
        labels = np.fromfile(out / "labels" / (scan.stem + ".label"), dtype=np.uint32)
        assert np.array_equal(result.labels, labels), scan.name
        assert np.array_equal(result.mask, (labels == 251).astype(np.uint8))
    # Without the object voting: the command's labels again, and other labels than the default's.
    unvoted = glidr.Augmenter(threads=2, mask_objects="none")
    out = command("--mask-objects", "none")
    for scan in scans():
        result, voted = unvoted.augment(glidr.read_bin(scan)), augmenter.augment(glidr.read_bin(scan))
        assert np.array_equal(result.labels, np.fromfile(out / "labels" / (scan.stem + ".label"), dtype=np.uint32)), scan.name
        assert not np.array_equal(result.mask, voted.mask), scan.name
        assert np.array_equal(result.masked_points, voted.masked_points), scan.name  # the SLAM input is not voted
    # Without the input's support either: the command's labels again, and a superset of the dynamic points.
    unsupported = glidr.Augmenter(threads=2, mask_support="none", mask_objects="none")
    out = command("--mask-support", "none", "--mask-objects", "none")
    for scan in scans():
        result, supported = unsupported.augment(glidr.read_bin(scan)), unvoted.augment(glidr.read_bin(scan))
        assert np.array_equal(result.labels, np.fromfile(out / "labels" / (scan.stem + ".label"), dtype=np.uint32)), scan.name
        assert np.all(result.mask >= supported.mask) and result.mask.sum() > supported.mask.sum(), scan.name


def test_augment_result_shapes_and_batches(augmenter):
    points = glidr.read_bin(SCAN)
    result = augmenter.augment(points)
    assert result.mask.shape == (len(points),) and result.mask.dtype == np.uint8
    assert result.input_image.shape == (3, augmenter.height, augmenter.width)
    assert result.output_image.shape == result.input_image.shape
    assert result.points.shape[1] == 3 and len(result.points) <= np.count_nonzero(result.input_image.any(axis=0))
    batch = augmenter.augment_batch([points, points[:, :3]])
    assert len(batch) == 2 and np.array_equal(batch[0].points, result.points) and np.array_equal(batch[1].points, result.points)
    # A scan of which no point falls in the image, in a batch as alone: named, not an empty result.
    overhead = np.array([[0, 0, 10]], np.float32)
    with pytest.raises(ValueError, match="augment_batch scan 1: no point of the scan falls"):
        augmenter.augment_batch([points, overhead])
    with pytest.raises(ValueError, match="augment points: no point of the scan falls"):
        augmenter.augment(overhead)
    # The masked and hybrid SLAM inputs: x y z reflectance; the masked points are input points.
    assert result.masked_points.shape[1] == 4 and result.hybrid_points.shape[1] == 4
    sparse = {tuple(p) for p in result.input_image.reshape(3, -1).T if p.any()}
    assert 0 < len(result.masked_points) <= len(sparse)
    assert all(tuple(p) in sparse for p in result.masked_points[:, :3])
    # glidr bench's hook: the C++ call alone, in milliseconds.
    assert augmenter._raw_scan_ms(points) > 0


def test_the_raw_scans_rows_come_from_their_point_order(augmenter):
    points = glidr.read_bin(SCAN)
    by_laser = augmenter.augment(points)
    by_elevation = glidr.Augmenter(threads=2, sensor="hdl64").augment(points)
    # The sparse input by laser has fewer holes than by elevation (KITTI's lasers wander in elevation).
    assert np.count_nonzero(by_laser.input_image.any(axis=0)) > np.count_nonzero(by_elevation.input_image.any(axis=0))
    # A scan out of its recorded order has no lasers to find: refused, unless projected by elevation.
    shuffled = points[np.random.default_rng(0).permutation(len(points))]
    with pytest.raises(ValueError, match="not a raw scan stored laser by laser"):
        augmenter.augment(shuffled)
    assert len(glidr.Augmenter(threads=2, sensor="hdl64").augment(shuffled).mask) == len(points)


def test_augmenter_takes_a_named_model_and_refuses_bad_ones(tmp_path):
    root = Path(__file__).resolve().parents[2]
    glidr.Augmenter(model=root / "models" / "graph-sparse-town" / "model.pt")
    with pytest.raises(OSError, match="missing.pt: no such checkpoint"):
        glidr.Augmenter(model=tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_bytes(b"x" * 4096)
    with pytest.raises(ValueError, match="junk.pt: not a glidr checkpoint"):
        glidr.Augmenter(model=tmp_path / "junk.pt")
    good = (root / "models" / "graph-sparse-town" / "model.pt").read_bytes()
    (tmp_path / "cut.pt").write_bytes(good[: len(good) // 2])
    with pytest.raises(ValueError, match="cut.pt: truncated checkpoint"):
        glidr.Augmenter(model=tmp_path / "cut.pt")
    for tau in (0, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="tau must be a finite number > 0"):
            glidr.Augmenter(tau=tau)
    with pytest.raises(ValueError, match="unknown sensor"):
        glidr.Augmenter(sensor="hdl1000")
    with pytest.raises(ValueError, match="'labels' is not one of input, none"):
        glidr.Augmenter(mask_support="labels")
    with pytest.raises(ValueError, match="'majority' is not one of vote, shape, none"):
        glidr.Augmenter(mask_objects="majority")
    for voxel in (0, 50, float("nan")):
        with pytest.raises(ValueError, match="mask_voxel: the object voxel must be between 0.05 and 5 metres"):
            glidr.Augmenter(mask_voxel=voxel)


def test_an_ensemble_manifest_is_a_model_and_a_bad_one_raises(tmp_path):
    root = Path(__file__).resolve().parents[2]
    graph, shipped = (root / "models" / m / "model.pt" for m in ("graph-sparse-town", "glidr-sparse-town"))
    points = glidr.read_bin(SCAN)
    (tmp_path / "one.json").write_text(json.dumps({"ensemble": [str(graph)]}))
    alone = glidr.Augmenter(model=graph, threads=1).augment(points)
    assert np.array_equal(glidr.Augmenter(model=tmp_path / "one.json", threads=1).augment(points).points, alone.points)
    # Two members: node by node the nearer output (the lower median), neither member's alone.
    (tmp_path / "two.json").write_text(json.dumps({"ensemble": [str(graph), str(shipped)]}))
    both = glidr.Augmenter(model=tmp_path / "two.json", threads=1).augment(points).points
    other = glidr.Augmenter(model=shipped, threads=1).augment(points).points
    assert both.shape[1] == 3 and not np.array_equal(both, alone.points) and not np.array_equal(both, other)
    (tmp_path / "gone.json").write_text(json.dumps({"ensemble": [str(graph), "gone.pt"]}))
    with pytest.raises(OSError, match="gone.json: member .*gone.pt: no such checkpoint"):
        glidr.Augmenter(model=tmp_path / "gone.json")
    (tmp_path / "empty.json").write_text(json.dumps({"ensemble": []}))
    with pytest.raises(ValueError, match="empty.json: an ensemble holds 1 to 16 checkpoints, not 0"):
        glidr.Augmenter(model=tmp_path / "empty.json")


# ---- Odometry -------------------------------------------------------------------------------


def test_odometry_equals_the_command_to_1e9(tmp_path):
    odometry = glidr.Odometry()
    for scan in sorted((FRAMES / "velodyne").glob("*.bin"))[:20]:
        pose = odometry.register_frame(glidr.read_bin(scan))
        assert pose.shape == (4, 4)
    poses = odometry.poses
    assert poses.shape == (20, 4, 4)
    subprocess.run([BINARY, "odometry", "--in", str(FRAMES), "--max-frames", "20", "--out", str(tmp_path / "p.txt")], check=True,
                   capture_output=True)
    command = glidr.read_poses(tmp_path / "p.txt")
    assert np.abs(poses - command).max() < 1e-9


def test_ground_truth_is_in_the_lidar_frame():
    truth = glidr.ground_truth(FRAMES)
    camera = glidr.read_poses(FRAMES / "poses.txt")
    line = next(l for l in (FRAMES / "calib.txt").read_text().splitlines() if l.startswith("Tr:"))
    tr = np.vstack([np.array(line.split()[1:], dtype=np.float64).reshape(3, 4), [0, 0, 0, 1]])
    assert np.allclose(truth, np.linalg.inv(tr) @ camera @ tr, atol=1e-12)  # T_world'_lidar = Tr^-1 T_world_cam0 Tr
    assert not np.allclose(truth, camera)
    assert len(glidr.ground_truth(KITTI)) == 0  # the sample has no poses


def test_trajectory_errors():
    truth = glidr.read_poses(FRAMES / "poses.txt")
    moved = truth.copy()
    moved[:, :3, 3] += np.array([1.0, -2.0, 0.5])  # a rigid shift: no ATE after alignment
    assert glidr.ate(moved, truth)["rmse_m"] < 1e-9
    rpe = glidr.rpe(truth, truth, delta=2)
    assert rpe["trans_rmse_m"] < 1e-12 and rpe["pairs"] == 48
    assert glidr.kitti_errors(truth, truth)["segments"] == 0  # 50 frames are less than 100 m
    with pytest.raises(ValueError, match="estimated poses for"):
        glidr.ate(truth[:10], truth)
    with pytest.raises(ValueError, match=r"shape \(F, 4, 4\)"):
        glidr.ate(np.zeros((3, 3, 4)), truth)


# ---- Metrics and H0 -------------------------------------------------------------------------


def test_metrics_against_numpy():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(200, 3)).astype(np.float32)
    b = (a + rng.normal(scale=0.1, size=a.shape)).astype(np.float32)
    d = ((a[:, None, :].astype(np.float64) - b[None, :, :]) ** 2).sum(-1)
    assert glidr.chamfer(a, b) == pytest.approx(d.min(1).sum() + d.min(0).sum(), rel=1e-5)
    assert glidr.rmse(a, b) == pytest.approx(np.sqrt(((a - b).astype(np.float64) ** 2).sum(1).mean()), rel=1e-5)
    assert glidr.emd(a, a) == pytest.approx(0, abs=1e-6)
    assert glidr.emd(a, b) <= np.sqrt(((a - b).astype(np.float64) ** 2).sum(1)).sum() + 1e-3  # the identity is one bijection
    assert 0 <= glidr.jsd(a, b, cell=0.5) <= np.log(2)
    assert glidr.mmd(a, a) == pytest.approx(0, abs=1e-6) and glidr.mmd(a, b, sigma=0.5) > 0


def test_persistence_h0_is_the_minimum_spanning_tree():
    rng = np.random.default_rng(4)
    points = rng.normal(size=(60, 5)).astype(np.float32)
    pairs, edges = glidr.persistence_h0(points)
    assert pairs.shape == (59, 2) and edges.shape == (59, 2) and edges.dtype == np.int32
    assert np.all(pairs[:, 0] == 0) and np.all(np.diff(pairs[:, 1]) >= 0)
    lengths = np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)
    assert np.allclose(lengths, pairs[:, 1], rtol=1e-5)
    # Prim by brute force in double: the same total length.
    d = np.linalg.norm(points[:, None].astype(np.float64) - points[None], axis=-1)
    inside, total = {0}, 0.0
    while len(inside) < 60:
        i, j = min(((i, j) for i in inside for j in range(60) if j not in inside), key=lambda e: d[e])
        total += d[i, j]
        inside.add(j)
    assert pairs[:, 1].sum() == pytest.approx(total, rel=1e-5)


# ---- Bad inputs -----------------------------------------------------------------------------


def test_bad_inputs_raise_with_the_commands_message(tmp_path):
    with pytest.raises(OSError, match="missing.bin: no such file"):
        glidr.read_bin(tmp_path / "missing.bin")
    (tmp_path / "odd.bin").write_bytes(b"\0" * 23)
    with pytest.raises(ValueError, match="odd.bin"):
        glidr.read_bin(tmp_path / "odd.bin")
    (tmp_path / "short.label").write_bytes(b"\0" * 6)
    with pytest.raises(ValueError, match="short.label"):
        glidr.read_label(tmp_path / "short.label")
    (tmp_path / "bad.npy").write_bytes(b"not numpy")
    with pytest.raises(ValueError, match="bad.npy"):
        glidr.read_npy(tmp_path / "bad.npy")
    with pytest.raises(OSError, match="output directory does not exist"):
        glidr.write_npy(tmp_path / "nowhere" / "a.npy", np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="cannot write dtype"):
        glidr.write_npy(tmp_path / "a.npy", np.zeros(3, np.int64))
    with pytest.raises(ValueError, match=r"shape \(N, 3\) or \(N, 4\)"):
        glidr.project(np.zeros((10, 2), np.float32))
    with pytest.raises(ValueError, match="no points"):
        glidr.project(np.zeros((0, 3), np.float32))
    with pytest.raises(ValueError, match="no point of the scan falls"):
        glidr.project(np.full((10, 3), np.nan, np.float32))
    with pytest.raises(ValueError, match="labels for"):
        glidr.project(glidr.read_bin(SCAN), labels=np.zeros(5, np.uint32))
    with pytest.raises(ValueError, match="non-finite"):
        glidr.chamfer(np.array([[0, 0, np.inf]], np.float32), np.zeros((1, 3), np.float32))
    with pytest.raises(ValueError, match="equal sizes"):
        glidr.emd(np.zeros((3, 3), np.float32), np.zeros((4, 3), np.float32))
    with pytest.raises(ValueError, match="non-finite"):
        glidr.persistence_h0(np.array([[np.nan, 0]], np.float32))
    with pytest.raises(ValueError, match="min_range"):
        glidr.Odometry(min_range=200)
    with pytest.raises(TypeError):
        glidr.read_bin(42)


def test_heavy_calls_release_the_gil():
    import threading

    counter, stop = [0], threading.Event()

    def spin():
        while not stop.is_set():
            counter[0] += 1

    points = np.random.default_rng(5).normal(size=(2048, 512)).astype(np.float32)
    worker = threading.Thread(target=spin)
    worker.start()
    try:
        before = counter[0]
        glidr.persistence_h0(points)  # some 25 ms of C++
        during = counter[0] - before
    finally:
        stop.set()
        worker.join()
    assert during > 1000  # the other thread ran meanwhile: it could only with the GIL released

"""Type hints of the glidr module (the C++ extension glidr._glidr)."""
from os import PathLike
from typing import Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike]
_Points = npt.ArrayLike  # float32 (N, 3) or (N, 4)

def read_bin(path: _Path) -> npt.NDArray[np.float32]:
    """A KITTI .bin scan as float32 (N, 4): x, y, z in metres (LiDAR frame), reflectance."""
def read_label(path: _Path) -> npt.NDArray[np.uint32]:
    """A SemanticKITTI .label file as uint32 (N,)."""
def read_poses(path: _Path) -> npt.NDArray[np.float64]:
    """A KITTI poses.txt as float64 (F, 4, 4)."""
def read_npy(path: _Path) -> np.ndarray:
    """A .npy array (float32, float64, uint8, int32 or uint32), in C order."""
def write_npy(path: _Path, array: np.ndarray) -> None:
    """Writes an array as .npy, atomically."""
def read_pcd(path: _Path) -> npt.NDArray[np.float32]:
    """A PCD file (ascii, binary or binary_compressed) as float32 (N, 4): x, y, z and intensity (0 where it has none)."""

def write_pcd(path: _Path, points: _Points) -> None:
    """Writes points (N, 3) or (N, 4) as binary PCD (atomically)."""

def write_ply(path: _Path, points: _Points, labels: Optional[npt.ArrayLike] = None) -> None:
    """Writes points (N, 3) or (N, 4) as binary PLY, with uint32 labels (N,) when given."""

class RangeImage:
    """A range image: row 0 is the top beam, the centre column looks along +x."""
    height: int
    width: int
    @property
    def xyz(self) -> npt.NDArray[np.float32]: """(3, H, W) metres; zeros where there is no return."""
    @property
    def range(self) -> npt.NDArray[np.float32]: ...
    @property
    def intensity(self) -> npt.NDArray[np.float32]: ...
    @property
    def point_index(self) -> npt.NDArray[np.int32]: """(H, W): the winning input point, -1 without a return."""
    @property
    def label(self) -> npt.NDArray[np.uint32]: ...
    def returns(self) -> int: ...

def project(points: _Points, sensor: str = "hdl64", height: int = 0, width: int = 0,
            labels: Optional[npt.ArrayLike] = None) -> RangeImage:
    """Spherical projection onto the sensor's image (hdl64: 64 x 1024); the nearest point wins a pixel."""
def sparsify(image: Union[RangeImage, npt.ArrayLike], beam_stride: int = 4, col_stride: int = 8) -> RangeImage:
    """Every beam_stride-th row and col_stride-th column (the paper's sparse 16 x 128)."""

class AugmentResult:
    points: npt.NDArray[np.float32]        # (M, 3) the augmented static scan, metres
    intensity: npt.NDArray[np.float32]     # (M,)
    masked_points: npt.NDArray[np.float32] # (K, 4) the input's static points, x y z reflectance (augment's default SLAM input)
    hybrid_points: npt.NDArray[np.float32] # (K, 4) those and the network's where the input is dynamic
    mask: npt.NDArray[np.uint8]            # (N,) 1 where the input point is dynamic
    labels: npt.NDArray[np.uint32]         # (N,) 9 static, 251 dynamic, 0 unlabelled
    input_image: npt.NDArray[np.float32]   # (3, h, w)
    output_image: npt.NDArray[np.float32]  # (3, h, w)
    empty: npt.NDArray[np.uint8]           # (h, w)
    infer_ms: float

class Augmenter:
    """GLiDR at inference; model: a checkpoint or an ensemble manifest (.json); None: $GLIDR_MODEL, else the
    shipped default model."""
    height: int
    width: int
    def __init__(self, model: Optional[_Path] = None, threads: int = 0, tau: float = 1.0, sensor: str = "hdl64-rings",
                 mask_support: str = "input", mask_objects: str = "vote") -> None: ...
    def augment(self, points: _Points) -> AugmentResult: ...
    def augment_batch(self, scans: Sequence[_Points]) -> list[AugmentResult]: ...

class Odometry:
    """KISS-ICP-class LiDAR odometry."""
    def __init__(self, max_range: float = 100.0, min_range: float = 5.0, voxel_size: Optional[float] = None,
                 deskew: bool = False) -> None: ...
    def register_frame(self, points: _Points) -> npt.NDArray[np.float64]: """The frame's pose T_world_lidar (4, 4)."""
    @property
    def poses(self) -> npt.NDArray[np.float64]: """(F, 4, 4)"""

class _Ate(TypedDict):
    rmse_m: float
    mean_m: float
    max_m: float
    T_gt_estimate: npt.NDArray[np.float64]

class _Rpe(TypedDict):
    trans_rmse_m: float
    rot_rmse_deg: float
    pairs: int

class _Kitti(TypedDict):
    t_err_pct: float
    r_err_deg_per_100m: float
    segments: int

def ground_truth(sequence: _Path, poses: Optional[_Path] = None) -> npt.NDArray[np.float64]:
    """T_world_lidar (F, 4, 4): KITTI camera poses converted with calib.txt's Tr."""
def ate(estimate: npt.ArrayLike, truth: npt.ArrayLike) -> _Ate: ...
def rpe(estimate: npt.ArrayLike, truth: npt.ArrayLike, delta: int = 1) -> _Rpe: ...
def kitti_errors(estimate: npt.ArrayLike, truth: npt.ArrayLike) -> _Kitti: ...

def chamfer(a: _Points, b: _Points) -> float: ...
def emd(a: _Points, b: _Points) -> float: ...
def jsd(a: _Points, b: _Points, cell: float = 1.0) -> float: ...
def mmd(a: _Points, b: _Points, sigma: float = 1.0) -> float: ...
def rmse(a: _Points, b: _Points) -> float: ...
def persistence_h0(points: npt.ArrayLike) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.int32]]:
    """(pairs (N-1, 2) birth/death, edges (N-1, 2) int32)."""

"""Type stubs of the extension module ``ptkit._ptkit`` (python/src/; lib.rs registers it)."""

from typing import List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class PtkitError(Exception): ...
class NoAdapterError(PtkitError): ...

Vec3 = Tuple[float, float, float]
Bounds = Tuple[Vec3, Vec3]

class Mesh:
    @property
    def points(self) -> npt.NDArray[np.float32]: ...
    @property
    def scalars(self) -> npt.NDArray[np.float32]: ...
    @property
    def tets(self) -> npt.NDArray[np.uint32]: ...
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_tets(self) -> int: ...
    @property
    def bounds(self) -> Tuple[List[float], List[float]]: ...
    @property
    def scalar_range(self) -> Tuple[float, float]: ...
    @property
    def scalar_name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def reoriented(self) -> int: ...
    @property
    def zero_volume(self) -> int: ...
    @property
    def skipped_cells(self) -> int: ...
    @property
    def source_cells(self) -> int: ...
    @property
    def notes(self) -> List[str]: ...
    def write(self, path: str) -> None: ...

class TF:
    @property
    def points(self) -> List[Tuple[float, float, float, float, float]]: ...
    @property
    def domain(self) -> Tuple[float, float]: ...
    def eval(self, s: float) -> Tuple[List[float], float]: ...
    def table_tf(self, n: int) -> TF: ...
    def scale_tau(self, factor: float) -> TF: ...
    def to_json(self) -> str: ...

class Camera:
    @property
    def eye(self) -> List[float]: ...
    @property
    def forward(self) -> List[float]: ...
    @property
    def up(self) -> List[float]: ...
    @property
    def right(self) -> List[float]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def kind(self) -> str: ...
    @property
    def half_height(self) -> Optional[float]: ...
    @property
    def fov_y_deg(self) -> Optional[float]: ...
    def project(self, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def to_json(self) -> str: ...
    def with_size(self, width: int, height: int) -> Camera: ...

def mesh_read(
    spec: str, scalar: Optional[str] = None, split: str = "five", cell_data: str = "average"
) -> Mesh: ...
def mesh_from_cells(
    what: str,
    points: npt.NDArray[np.float32],
    offsets: npt.NDArray[np.int64],
    connectivity: npt.NDArray[np.int64],
    celltypes: npt.NDArray[np.uint8],
    point_data: Sequence[Tuple[str, npt.NDArray[np.float64]]],
    cell_data: Sequence[Tuple[str, npt.NDArray[np.float64]]],
    scalar: Optional[str] = None,
    split: str = "five",
    cell_data_mode: str = "average",
) -> Mesh: ...
def tf_load(
    spec: str,
    scalar_range: Tuple[float, float],
    bounds: Bounds,
    unit_distance: Optional[float] = None,
) -> TF: ...
def tf_parse(
    text: str,
    scalar_range: Tuple[float, float],
    unit_distance: Optional[float] = None,
    pick: Optional[str] = None,
    what: str = "<json>",
) -> TF: ...
def camera_fit(
    bounds: Bounds,
    azimuth: float = 30.0,
    elevation: float = 20.0,
    zoom: float = 1.0,
    width: int = 512,
    height: int = 512,
    perspective: bool = False,
) -> Camera: ...
def camera_look_at(
    eye: Vec3,
    target: Vec3,
    up: Vec3,
    width: int,
    height: int,
    half_height: Optional[float] = None,
    fov_y_deg: Optional[float] = None,
) -> Camera: ...
def camera_from_json(text: str) -> Camera: ...
def camera_from_vtk(
    position: Vec3,
    focal_point: Vec3,
    view_up: Vec3,
    width: int,
    height: int,
    view_angle: Optional[float] = None,
    parallel_scale: Optional[float] = None,
    horizontal_view_angle: bool = False,
) -> Camera: ...
def render(
    mesh: Mesh,
    tf: TF,
    camera: Camera,
    backend: str = "cpu",
    method: str = "partial-pre",
    order: Optional[str] = None,
    slabs: int = 256,
    sort: str = "auto",
    psi: str = "exact",
    psi_size: int = 512,
    tf_table_size: int = 256,
    tf_control_points: bool = False,
) -> Tuple[npt.NDArray[np.float32], str]: ...
def compare(
    a: npt.NDArray[np.float32],
    b: npt.NDArray[np.float32],
    width: int,
    height: int,
    threshold: Optional[float] = None,
    background: str = "black",
    flip: bool = True,
    heat_scale: Optional[float] = None,
) -> Tuple[str, npt.NDArray[np.float32], bytes, float]: ...
def check_json(argv: Sequence[str]) -> str: ...
def fuzz_json(argv: Sequence[str]) -> str: ...
def classify_json(argv: Sequence[str]) -> str: ...
def methods() -> Tuple[List[str], List[str]]: ...

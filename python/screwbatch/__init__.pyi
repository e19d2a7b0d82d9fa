"""Type stubs of screwbatch: batched screw-theory kernels, NumPy in and out."""

from os import PathLike
from typing import Literal, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

Frame = Literal["space", "body", "world-aligned"]
BackendName = Literal["cpu-ref", "cpu", "gpu"]
PrecisionName = Literal["f32", "f64"]
BaseName = Literal["fixed", "free", "planar"]
Array = npt.NDArray[np.floating]

class Gpu:
    """A GPU adapter and its device, with compiled pipelines: made once, shared by every call
    that passes it as ``backend=``. ``fallback=True`` picks a software adapter (lavapipe)."""

    def __init__(self, adapter: str | None = None, fallback: bool = False) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def supports_f64(self) -> bool: ...

Backend = Union[BackendName, Gpu]

class Spring:
    """A geometric spatial spring (section 3.3.1): stiffnesses K_o, K_t, K_c, 3x3 or scalars."""

    def __init__(self, K_o: float | npt.ArrayLike, K_t: float | npt.ArrayLike, K_c: float | npt.ArrayLike = 0.0) -> None: ...
    def energy(self, H: npt.ArrayLike, *, backend: Backend = "cpu", precision: PrecisionName | None = None) -> Array: ...
    def wrench(self, H: npt.ArrayLike, *, backend: Backend = "cpu", precision: PrecisionName | None = None) -> Array: ...
    def evaluate(
        self, H: npt.ArrayLike, *, backend: Backend = "cpu", precision: PrecisionName | None = None
    ) -> tuple[Array, Array]: ...

class IkStatus(TypedDict):
    converged: npt.NDArray[np.bool_]
    iterations: npt.NDArray[np.uint32]
    position_error: npt.NDArray[np.float64]
    orientation_error: npt.NDArray[np.float64]

class Robot:
    """A robot: the chain to a tip link, and its whole tree on a fixed, free or planar base."""

    def __init__(
        self, name: str = "panda", tip: str | None = None, *, base: BaseName = "fixed", strict_inertia: bool = False
    ) -> None: ...
    @classmethod
    def from_urdf(
        cls, path: str | PathLike[str], tip: str | None = None, *, base: BaseName = "fixed", strict_inertia: bool = False
    ) -> Robot: ...
    @classmethod
    def from_urdf_string(
        cls,
        text: str,
        tip: str | None = None,
        *,
        name: str = "urdf",
        base: BaseName = "fixed",
        strict_inertia: bool = False,
    ) -> Robot: ...
    @property
    def is_tree(self) -> bool: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def frames(self) -> list[str]: ...
    @property
    def leaves(self) -> list[str]: ...
    @property
    def q_names(self) -> list[str]: ...
    @property
    def v_names(self) -> list[str]: ...
    @property
    def tree_base(self) -> BaseName: ...
    def neutral(self) -> npt.NDArray[np.float64]: ...
    def random(self, n: int, *, seed: int = 0) -> npt.NDArray[np.float64]: ...
    def integrate(self, q: npt.ArrayLike, v: npt.ArrayLike, dt: float = 1.0) -> npt.NDArray[np.float64]: ...
    def difference(self, q0: npt.ArrayLike, q1: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def jacobian(
        self,
        q: npt.ArrayLike,
        frames: str | Sequence[str] | None = None,
        frame: Frame = "space",
        *,
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> Array: ...
    @property
    def name(self) -> str: ...
    @property
    def base(self) -> str: ...
    @property
    def tip(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def lower(self) -> npt.NDArray[np.float64]: ...
    @property
    def upper(self) -> npt.NDArray[np.float64]: ...
    @property
    def home(self) -> npt.NDArray[np.float64]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def is_coupled(self) -> bool: ...
    def backend(self, backend: Backend = "cpu", precision: PrecisionName | None = None, dtype: npt.DTypeLike = ...) -> str: ...
    @overload
    def fk(
        self,
        q: npt.ArrayLike,
        jacobian: None = None,
        *,
        frames: str | Sequence[str] | None = None,
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> Array: ...
    @overload
    def fk(
        self,
        q: npt.ArrayLike,
        jacobian: Frame,
        *,
        frames: None = None,
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> tuple[Array, Array]: ...
    def rnea(
        self,
        q: npt.ArrayLike,
        qd: npt.ArrayLike | None = None,
        qdd: npt.ArrayLike | None = None,
        *,
        fext: npt.ArrayLike | None = None,
        gravity: Sequence[float] = (0.0, 0.0, -9.81),
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> Array: ...
    def crba(self, q: npt.ArrayLike, *, backend: Backend = "cpu", precision: PrecisionName | None = None) -> Array: ...
    def aba(
        self,
        q: npt.ArrayLike,
        qd: npt.ArrayLike | None = None,
        tau: npt.ArrayLike | None = None,
        *,
        fext: npt.ArrayLike | None = None,
        gravity: Sequence[float] = (0.0, 0.0, -9.81),
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> Array: ...
    def constraint_projector(
        self,
        q: npt.ArrayLike,
        Z: npt.ArrayLike | Sequence[npt.ArrayLike],
        *,
        tool: str | Sequence[str] | None = None,
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> tuple[Array, Array]: ...
    def constrained_aba(
        self,
        q: npt.ArrayLike,
        qd: npt.ArrayLike | None,
        tau: npt.ArrayLike | None,
        Z: npt.ArrayLike | Sequence[npt.ArrayLike],
        *,
        tool: str | Sequence[str] | None = None,
        gravity: Sequence[float] = (0.0, 0.0, -9.81),
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> tuple[Array, Array]: ...
    def ik(
        self,
        targets: npt.ArrayLike,
        seeds: int = 32,
        *,
        seed: int = 0,
        frames: str | Sequence[str] | None = None,
        weights: Sequence[tuple[float, float]] | None = None,
        polish: bool = False,
        backend: Backend = "cpu",
        precision: PrecisionName | None = None,
    ) -> tuple[Array, IkStatus]: ...

def workspace(
    robot: Robot,
    samples: int = 1_000_000,
    voxel: float = 0.02,
    *,
    seed: int = 0,
    sampler: Literal["random", "sobol"] = "random",
    sigma_threshold: float = 1e-2,
    save_samples: bool = False,
    backend: Backend | None = None,
    precision: PrecisionName | None = None,
    refine: bool = True,
    tolerance: float = 0.005,
    max_samples: int | None = None,
    shard: tuple[int, int] | None = None,
) -> dict[str, object]: ...
def merge_workspace(parts: Sequence[dict[str, object]]) -> dict[str, object]: ...
def capability(
    robot: Robot,
    samples: int = 100_000_000,
    voxel: float = 0.05,
    orientations: str = "192x12",
    *,
    max_samples: int | None = None,
    tolerance: float = 0.01,
    seed: int = 0,
    backend: Backend | None = None,
    precision: PrecisionName | None = None,
) -> dict[str, object]: ...
def place(
    map: str | PathLike[str] | dict[str, object],
    tasks: npt.ArrayLike,
    *,
    area: tuple[float, float, float, float] | None = None,
    step: float | None = None,
    yaws: int = 12,
    z: float = 0.0,
    candidates: npt.ArrayLike | None = None,
    best: int = 10,
    backend: Backend | None = None,
    verify: int | None = None,
    robot: Robot | None = None,
    seeds: int = 32,
    tolerance: tuple[float, float] = (1e-3, 1e-2),
    workspace: str | PathLike[str] | dict[str, object] | None = None,
) -> dict[str, object]: ...
class View(str):
    def _repr_html_(self) -> str: ...
    def save(self, path: str | PathLike[str]) -> None: ...

def view(result: str | PathLike[str] | dict[str, object], *, robot: Robot | None = None) -> View: ...
def adapters() -> list[dict[str, object]]: ...
def builtins() -> list[str]: ...

def ipc(
    robot: Robot,
    q0: npt.ArrayLike,
    *,
    k_tip: float | npt.ArrayLike = 500.0,
    k_tip_rot: float | npt.ArrayLike = 20.0,
    k_v: float | npt.ArrayLike = 200.0,
    k_v_rot: float | npt.ArrayLike | None = None,
    damping: float | npt.ArrayLike = 10.0,
    mass: float | npt.ArrayLike = 1.0,
    joint_damping: float | npt.ArrayLike = 0.5,
    tips: str | Sequence[str] | None = None,
    squeeze: float = 0.0,
    x_v: npt.ArrayLike | None = None,
    x_v_twist: npt.ArrayLike | None = None,
    steps: int = 2000,
    dt: float = 1e-3,
    record_every: int = 1,
) -> dict[str, npt.NDArray[np.generic]]: ...

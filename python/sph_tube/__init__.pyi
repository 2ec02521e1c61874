"""Type stubs of sph_tube: the SPH simulator from Python."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str
MAX_SCENE_BYTES: int

Finished = Literal["end", "max_steps", "settled"]

class SceneError(ValueError):
    """A scene was refused; the message names the file, the field and what is wrong."""

    file: Optional[str]
    field: Optional[str]
    line: Optional[int]
    column: Optional[int]
    reason: str

class SimulationError(RuntimeError):
    """A run failed while stepping; ``diagnosis`` is the watchdog's record."""

    diagnosis: Optional[Dict[str, Any]]
    step: Optional[int]
    time: Optional[float]
    particle: Optional[int]
    position: Optional[List[float]]
    quantity: Optional[str]
    value: Optional[float]
    limit: Optional[float]
    limits: Optional[Dict[str, float]]
    binding: Optional[str]
    advice: Optional[str]
    path: Optional[str]

class OutputError(OSError):
    """An output folder could not be claimed or a file not written."""

    path: str

class CheckpointError(ValueError):
    """A checkpoint could not be resumed."""

    path: str

class Scene:
    """A validated scene (immutable: ``with_overrides`` returns a changed copy)."""

    @staticmethod
    def case(
        name: str,
        *,
        particles: Optional[int] = None,
        neighbors: Optional[str] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> Scene: ...
    @staticmethod
    def from_file(
        path: Union[str, os.PathLike[str]],
        *,
        particles: Optional[int] = None,
        neighbors: Optional[str] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> Scene: ...
    @staticmethod
    def from_ron(
        text: str,
        *,
        file: str = "<string>",
        particles: Optional[int] = None,
        neighbors: Optional[str] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> Scene: ...
    @staticmethod
    def from_dict(
        scene: Mapping[str, Any],
        *,
        file: str = "<dict>",
        particles: Optional[int] = None,
        neighbors: Optional[str] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> Scene: ...
    def with_overrides(
        self,
        overrides: Optional[Mapping[str, Any]] = None,
        *,
        particles: Optional[int] = None,
        neighbors: Optional[str] = None,
    ) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def file(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_ron(self) -> str: ...
    def check(self) -> Dict[str, Any]: ...

class Simulation:
    """A scene's simulation, stepped by the rules ``sph run`` steps by."""

    def __init__(self, scene: Scene, *, threads: Optional[int] = None) -> None: ...
    def step(self, n: int = 1) -> int: ...
    def run(self, until: Optional[float] = None) -> Literal["end", "max_steps", "settled", "until"]: ...
    @property
    def finished(self) -> Optional[Finished]: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def scene(self) -> Scene: ...
    def __len__(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocities(self) -> npt.NDArray[np.float64]: ...
    @property
    def density(self) -> npt.NDArray[np.float64]: ...
    @property
    def pressure(self) -> npt.NDArray[np.float64]: ...
    @property
    def mass(self) -> npt.NDArray[np.float64]: ...
    @property
    def ids(self) -> npt.NDArray[np.uint32]: ...
    @property
    def time_series(self) -> Dict[str, npt.NDArray[np.float64]]: ...
    def wall_loads(self) -> List[Dict[str, Any]]: ...
    def reference_velocity(
        self, points: npt.ArrayLike, t: Optional[float] = None
    ) -> npt.NDArray[np.float64]: ...
    def reference_pressure(self, points: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
    def reference_errors(self) -> Optional[Dict[str, Any]]: ...
    def state_digest(self) -> str: ...
    def particles_outside(self) -> int: ...
    def check(self) -> Dict[str, Any]: ...

def load(
    source: Union[str, os.PathLike[str], Mapping[str, Any], Scene, None] = None,
    *,
    particles: Optional[int] = None,
    neighbors: Optional[str] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Scene: ...
def run(
    scene: Scene,
    out: Union[str, os.PathLike[str]],
    *,
    threads: Optional[int] = None,
    checkpoint_every: Optional[float] = None,
    stop_at: Optional[float] = None,
    progress: bool = False,
) -> Dict[str, Any]: ...
def resume(
    out: Union[str, os.PathLike[str]],
    *,
    threads: Optional[int] = None,
    checkpoint_every: Optional[float] = None,
    stop_at: Optional[float] = None,
    progress: bool = False,
    allow_code_change: bool = False,
) -> Dict[str, Any]: ...
def cases() -> Dict[str, str]: ...
def case_source(name: str) -> str: ...
def source_hash() -> str: ...

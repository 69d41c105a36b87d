from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

def analyze(
    positions: np.ndarray,
    faces: List[List[int]],
    dt: float,
    periodic: bool,
    flight_velocity: Tuple[float, float, float],
    mass: Optional[float],
    g: float,
    preset: str,
    coefficients: str,
    thesis_a: float,
    thesis_b: float,
    element: str,
    pitch_axis: float,
    rho: float,
    mu: float,
    terms: Optional[List[str]],
    per_face: bool,
    groups: Optional[List[Tuple[str, List[int]]]],
) -> Dict[str, Any]: ...
def load_mesh(
    path: str,
    fps: Optional[float] = ...,
    dt: Optional[float] = ...,
    units: str = ...,
    flip_normals: bool = ...,
    periodic: bool = ...,
    base: Optional[str] = ...,
    animation: Optional[str] = ...,
    mesh_name: Optional[str] = ...,
    groups: Optional[Sequence[str]] = ...,
) -> Tuple[np.ndarray, List[List[int]], float]:
    """Reads an OBJ sequence, a .pc2 or .mdd cache (with base), a glTF animation or a USD stage (skinned meshes posed): (positions (frames, vertices, 3) in m, faces, dt in s)."""

def load_markers(path: str, names: Optional[Sequence[str]] = ..., fps: Optional[float] = ...) -> Tuple[List[str], float, np.ndarray]:
    """Reads markers (CSV, DLTdv, C3D): (names, dt in s, data (frames, markers, 3), NaN where untracked; file units and axes)."""

def markers(
    path: str, panels: str, names: Optional[List[str]], fps: Optional[float], units: float, axes: str, mirror: bool,
    max_gap: int, filter_hz: Optional[float], gaps: str, wingbeats: str, tip: Optional[str], subdivide: int, orient: bool,
    flight_velocity: Tuple[float, float, float], mass: Optional[float], g: float, preset: str, element: str,
) -> Dict[str, Any]: ...
def _reads_in_place(positions: np.ndarray) -> bool: ...

class Scenario:
    """A scenario: the digital bird, its wingbeat, the flight and the model."""

    @staticmethod
    def default() -> "Scenario":
        """The built-in blackbird: a reconstruction from published dimensions."""
    @staticmethod
    def from_toml(text: str) -> "Scenario": ...
    @staticmethod
    def load(path: str) -> "Scenario": ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def mass_kg(self) -> float: ...
    def run(self, case: Optional[str] = ..., per_face: bool = ...) -> Dict[str, Any]:
        """One case (coarse_markers, fine_rigid, fine_bend, fine_twist) or the scenario as written."""
    def study(self) -> List[Dict[str, Any]]:
        """The thesis's four cases beside the thesis's lift ratios."""

class WingScenario:
    """A wing driven by stroke, deviation and pitch angles."""

    @staticmethod
    def hover() -> "WingScenario": ...
    @staticmethod
    def from_toml(text: str) -> "WingScenario": ...
    @staticmethod
    def load(path: str) -> "WingScenario": ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    def run(self, per_face: bool = ...) -> Dict[str, Any]: ...
    def mesh(self) -> Tuple[np.ndarray, List[List[int]], float]: ...

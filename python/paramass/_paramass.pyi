"""Type stub of the native module ``paramass._paramass`` (PyO3). Use the functions of the
``paramass`` package: they take friendlier arguments and document the results."""

import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
EXAMPLE_DECK: str

class DeckError(ValueError):
    """A bad input deck (file, field or line, allowed range)."""

class MeshError(ValueError):
    """A bad mesh or profile (the defect: panel, vertex, edge, line of a file)."""

_DeckArg = Union[str, "os.PathLike[str]", Mapping[str, Any], "Deck"]

class Deck:
    """A validated input deck, from a path, TOML text or a dict."""

    def __init__(self, deck: _DeckArg) -> None: ...
    @staticmethod
    def example() -> Deck:
        """The embedded example deck (the paper's conical-ribbon drogue)."""
    @property
    def title(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def toml(self) -> str: ...
    @property
    def input_files(self) -> List[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def dispersed(self) -> List[str]: ...
    @property
    def fingerprint(self) -> str: ...
    @staticmethod
    def _restore(
        toml: str, name: str, base_dir: Optional[str], path: Optional[str]
    ) -> Deck: ...

def run(deck: _DeckArg) -> Dict[str, Any]: ...
def loads(deck: _DeckArg) -> Dict[str, Any]: ...
def simulate(deck: _DeckArg, method: Optional[str] = None) -> Dict[str, Any]: ...
def _montecarlo(
    deck: _DeckArg, runs: int, seed: int = 1, method: Optional[str] = None
) -> Dict[str, Any]: ...
def _montecarlo_chunk(
    deck: _DeckArg, runs: int, seed: int, index: int, count: int, method: Optional[str] = None
) -> Dict[str, Any]: ...
def _montecarlo_merge(
    deck: _DeckArg,
    runs: int,
    seed: int,
    parts: List[Dict[str, Any]],
    method: Optional[str] = None,
) -> Dict[str, Any]: ...
def _montecarlo_check(deck: _DeckArg, runs: int, method: Optional[str] = None) -> None: ...
def _chunk_range(runs: int, index: int, count: int) -> Tuple[int, int]: ...
def _atmosphere(
    altitude_m: npt.NDArray[np.float64],
    model: str = "us76",
    file: Optional[str] = None,
    density_kg_m3: Optional[float] = None,
    speed_of_sound_m_s: Optional[float] = None,
    gas_constant_j_kg_k: Optional[float] = None,
    heat_capacity_ratio: Optional[float] = None,
) -> Dict[str, Any]: ...
def _added_mass(
    vertices: npt.NDArray[np.float64],
    faces: npt.NDArray[np.int64],
    rho: float,
    about: Tuple[float, float, float],
    formulation: str,
    method: Optional[str],
    solver: str,
    symmetry: str,
    reorient: bool,
    merge: bool,
    memory_limit_bytes: Optional[int],
    source: str,
) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]: ...
def _added_mass_profile(
    x: npt.NDArray[np.float64],
    r: npt.NDArray[np.float64],
    rho: float,
    about: Tuple[float, float, float],
    memory_limit_bytes: Optional[int],
) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]: ...
def _read_mesh(path: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]: ...

"""Type stubs of the extension module `mca._mca` (see mca/__init__.py)."""

from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

class McaError(Exception):
    """An error of the mca library; the message names what and where."""

class Recording:
    """A vehicle recording in body axes: `t` and up to nine motion columns, resampled to `dt`."""

    @staticmethod
    def builtin(name: str = "builtin", dt: float = 0.01) -> "Recording":
        """`"builtin"` (the 35 s longitudinal drive) or `"builtin-lap"` (the 85 s 6-DoF lap)."""
    @staticmethod
    def from_csv(
        path: Union[str, "PathLike[str]"],
        dt: float = 0.01,
        max_samples: int = 1_000_000,
        max_gap: float = 1.0,
    ) -> "Recording":
        """A CSV recording (header `t` and motion columns), resampled to `dt`."""
    @staticmethod
    def from_csv_text(
        text: str,
        dt: float = 0.01,
        name: str = "recording",
        max_samples: int = 1_000_000,
        max_gap: float = 1.0,
    ) -> "Recording":
        """A recording from CSV text."""
    @staticmethod
    def from_arrays(
        dt: float, t0: float = 0.0, name: str = "arrays", **columns: npt.NDArray[np.float64]
    ) -> "Recording":
        """A recording from uniformly sampled arrays (keyword per motion column)."""
    @property
    def name(self) -> str: ...
    @property
    def dt(self) -> float: ...
    def __len__(self) -> int: ...
    def columns(self) -> dict[str, npt.NDArray[np.float64]]:
        """`t` and the motion columns as arrays (unrecorded attitudes absent)."""
    def warnings(self) -> list[str]:
        """The warnings of reading the recording."""

class Config:
    """A longitudinal (`CueingConfig`) or 6-DoF (`SixDofConfig`) cueing configuration."""

    @staticmethod
    def preset(name: str) -> "Config":
        """`"default"`, `"paper"` or `"six-dof"`."""
    @staticmethod
    def from_toml(text: str, six_dof: Optional[bool] = None) -> "Config":
        """From TOML text (6-DoF if every top-level key is a 6-DoF one: channel tables, platform, legs, limits = "box" | "legs"; or as `six_dof` says)."""
    @staticmethod
    def from_file(path: Union[str, "PathLike[str]"], six_dof: Optional[bool] = None) -> "Config":
        """From a TOML file."""
    @staticmethod
    def from_dict(fields: dict[str, Any], six_dof: Optional[bool] = None) -> "Config":
        """From a dict of the TOML document's tables and fields (missing fields: defaults)."""
    @property
    def is_six_dof(self) -> bool: ...
    def to_toml(self) -> str:
        """Every field written out as TOML."""
    def validate(self) -> None:
        """Raise `McaError` naming the first bad field."""

class Hexapod:
    """A hexapod (Stewart platform) geometry."""

    @staticmethod
    def midsize() -> "Hexapod":
        """The workspace's midsize hexapod."""
    def inverse_kinematics(
        self, pose: npt.NDArray[np.float64], check: bool = True
    ) -> npt.NDArray[np.float64]:
        """Six leg lengths (m) of a body-axes pose `[x, y, z, φ, θ, ψ]`."""
    def forward_kinematics(
        self, legs: npt.NDArray[np.float64], guess: Optional[npt.NDArray[np.float64]] = None
    ) -> npt.NDArray[np.float64]:
        """The body-axes pose of six leg lengths (Newton from `guess`, default neutral)."""
    @property
    def stroke(self) -> tuple[float, float]:
        """The leg stroke `(min, max)` (m)."""

def simulate(
    recording: Recording,
    config: Optional[Config] = None,
    algorithm: str = "mpc",
    washout: Optional[str] = None,
) -> dict[str, Any]:
    """Run the cueing over `recording` (`mca simulate` / `mca simulate6`); see mca/__init__.py."""

def compare(
    drives: Union[Recording, list[Recording]],
    configs: Optional[dict[str, Config]] = None,
    washouts: Optional[dict[str, Optional[str]]] = None,
    six_dof: bool = False,
) -> dict[str, Any]:
    """Several algorithms over several drives (`mca compare` / `mca compare6`): per drive and row
    the metrics, the wins and each MPC against each washout (`PairTally`)."""

def omct(
    config: Optional[Config] = None,
    algorithm: str = "mpc",
    washout: Optional[str] = None,
    channels: Optional[list[str]] = None,
    frequencies: Optional[list[float]] = None,
    amplitudes: Optional[dict[str, float]] = None,
) -> dict[str, Any]:
    """The Objective Motion Cueing Test (`mca omct`): the report's points and runs."""

class FidelityProblem:
    """The fidelity objective of `mca tune --tune …` over a set of drives."""

    def __init__(
        self,
        drives: list[Recording],
        config: Optional[Config] = None,
        washout: Optional[str] = None,
        targets: Optional[list[str]] = None,
        params: Optional[list[tuple[Any, ...]]] = None,
        channel: Optional[str] = None,
        lambda_above: float = 10.0,
        objective: str = "sum",
        margin: float = 0.0,
        error: str = "rmse",
        normalise_by: Optional[str] = None,
        best_of_default: bool = False,
    ) -> None: ...
    @property
    def names(self) -> list[str]:
        """The search variables (dotted configuration fields)."""
    @property
    def bounds(self) -> list[tuple[float, float]]:
        """Each variable's range in the search space (`log10` for a log scale)."""
    @property
    def scales(self) -> list[str]:
        """`"linear"`, `"log"` or `"integer"` per variable."""
    @property
    def drives(self) -> list[str]: ...
    @property
    def baseline(self) -> list[tuple[float, float]]:
        """Per drive the default washout's `(f̂ RMSE, ω̂ RMSE)`."""
    def values(self, x: list[float]) -> list[tuple[str, float]]:
        """The configuration values of a point of the search space."""
    def score(self, x: list[float]) -> dict[str, Any]:
        """`{"accepted", "rejected", "fitness", "e_f", "e_w", "worst", "drives"}`."""
    def candidate_toml(self, x: list[float]) -> str:
        """The configuration of `x` as TOML (`best.toml` of `mca tune`)."""

class HorizonProblem:
    """The paper's horizon fitness `J(Np, Nc)` (eq. 16–18) over one recording."""

    def __init__(
        self,
        recording: Recording,
        config: Optional[Config] = None,
        settings: Optional[dict[str, Any]] = None,
    ) -> None: ...
    @property
    def bounds(self) -> tuple[tuple[int, int], tuple[int, int]]: ...
    def assess(self, np: int, nc: int) -> dict[str, Any]:
        """`{"Accepted": {…}}` or `{"Rejected": {"rejection", "steps_simulated"}}`."""
    def fitness(self, np: int, nc: int) -> float:
        """`J(Np, Nc)`, `inf` if rejected."""
    def candidate_toml(self, np: int, nc: int) -> str:
        """The base configuration with these horizons, as TOML."""

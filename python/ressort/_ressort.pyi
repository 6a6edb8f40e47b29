"""Type stubs of the compiled module ``ressort._ressort``."""

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
INTEGRATORS: list[str]

ArrayLike = npt.ArrayLike

class SpringNetwork:
    def __init__(
        self,
        positions: ArrayLike,
        springs: ArrayLike,
        mass: float | ArrayLike,
        stiffness: float | ArrayLike,
        damping: float | ArrayLike | None = None,
        pins: Sequence[int] | ArrayLike | None = None,
        velocities: ArrayLike | None = None,
        rest_lengths: float | ArrayLike | None = None,
        name: str | None = None,
    ) -> None: ...
    @property
    def name(self) -> str | None: ...
    @property
    def point_count(self) -> int: ...
    @property
    def spring_count(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...
    @property
    def rest_lengths(self) -> list[float]: ...

class LinearSystem:
    def __init__(
        self,
        a: ArrayLike,
        b: ArrayLike,
        positions: ArrayLike,
        velocities: ArrayLike | None = None,
        name: str | None = None,
    ) -> None: ...

class Simulation:
    def __init__(
        self,
        *systems: SpringNetwork | LinearSystem,
        integrator: str = "rk4",
        dt: float | None = None,
        gravity: ArrayLike | None = None,
        drag: float = 0.0,
        wind: ArrayLike | None = None,
        threads: int = 0,
        check_energy: bool = True,
        **options: Any,
    ) -> None: ...
    def step(self) -> None: ...
    def advance(self, t: float) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def integrator(self) -> str: ...
    @property
    def objects(self) -> list[str]: ...
    def positions(self, which: str | int | None = None) -> npt.NDArray[np.float64]: ...
    def velocities(self, which: str | int | None = None) -> npt.NDArray[np.float64]: ...
    def stats(self) -> dict[str, float]: ...
    def energy(self) -> dict[str, float] | None: ...
    def step_log(self) -> npt.NDArray[np.float64]: ...
    def stability(self) -> dict[str, Any] | None: ...
    def state_hash(self) -> int: ...

"""Type stubs of twip's extension module (python/src/*.cpp). Use it through `twip`."""

from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike

class ScenarioError(ValueError):
    file: str
    line: int
    key: str
    message: str

class SpecError(ValueError):
    errors: list[tuple[str, str]]

class ReportError(ValueError): ...

class Params:
    """Physical parameters of the robot, SI units."""
    m_ch: float  # [kg] chassis mass
    m_w: float  # [kg] mass of one wheel
    I_xx: float  # [kg*m^2] chassis inertia about X3ch (roll) through its CoM
    I_yy: float  # [kg*m^2] chassis inertia about Y3ch (pitch) through its CoM
    I_zz: float  # [kg*m^2] chassis inertia about Z3ch through its CoM
    I1w: float  # [kg*m^2] wheel spin inertia about the axle
    I2w: float  # [kg*m^2] wheel diametral inertia
    r_w: float  # [m] wheel radius
    l: float  # [m] half the distance between the wheels
    h: float  # [m] axle midpoint to chassis CoM
    g: float  # [m/s^2] gravitational acceleration
    chassis_extent: float  # [m] axle to the farthest chassis point
    b_axle: float  # [N*m*s/rad] viscous wheel-chassis friction
    J_rotor: float  # [kg*m^2] reflected rotor inertia per wheel
    def __init__(self, **fields: float) -> None: ...
    def replace(self, **fields: float) -> Params: ...
    def validate(self) -> None: ...
    def errors(self) -> list[tuple[str, str]]: ...
    def to_dict(self) -> dict[str, float]: ...
    @staticmethod
    def fields() -> list[tuple[str, str, str]]: ...
    def with_payload(self, mass: float, height: float) -> Params: ...

class MotorParams:
    """One DC motor with its gear, SI units."""
    L: float  # [H] armature inductance (0: currents algebraic)
    R: float  # [Ohm] armature resistance
    K_t: float  # [N*m/A] torque constant, motor side
    K_e: float  # [V*s/rad] back-EMF constant
    n1: float  # gear ratio
    V_max: float  # [V] supply limit (inf: none)
    back_emf_side: str  # "motor_shaft" or "wheel_side"
    def __init__(self, **fields: Union[float, str]) -> None: ...
    def replace(self, **fields: Union[float, str]) -> MotorParams: ...
    def validate(self) -> None: ...
    def errors(self) -> list[tuple[str, str]]: ...
    def to_dict(self) -> dict[str, Union[float, str]]: ...
    @staticmethod
    def fields() -> list[tuple[str, str, str]]: ...

def presets() -> dict[str, Params]: ...
def preset(name: str) -> Params: ...
def preset_source(name: str) -> str: ...
def motor_presets() -> dict[str, MotorParams]: ...

class Reference:
    """The references of a controller tick."""
    gamma: float
    gamma_dot: float
    xi: float
    u: float
    theta: float
    theta_dot: float
    cross_track: float

class TransferFunction:
    num: list[float]
    den: list[float]
    def __call__(self, s: complex) -> complex: ...
    def format(self, digits: int = 4) -> str: ...

class Bode:
    omega: list[float]
    magnitude: list[float]
    magnitude_db: list[float]
    phase_deg: list[float]

class TimeResponse:
    t: list[float]
    y: np.ndarray
    x: np.ndarray

class StepInfo:
    final_value: float
    rise_time: float
    settling_time: float
    overshoot_percent: float
    undershoot_percent: float
    peak_time: float
    settles: bool

Channel = Union[int, str]

class StateSpace:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    state_units: list[str]
    input_units: list[str]
    output_units: list[str]
    states: int
    inputs: int
    outputs: int
    operating_point: dict[str, np.ndarray]
    variant: str
    def __init__(self, A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike,
                 state_names: Sequence[str] = ..., input_names: Sequence[str] = ...,
                 output_names: Sequence[str] = ...) -> None: ...
    def poles(self) -> list[complex]: ...
    def zeros(self, input: Channel, output: Channel) -> list[complex]: ...
    def tf(self, input: Channel, output: Channel, minimal: bool = True) -> TransferFunction: ...
    def minimal(self, input: Channel, output: Channel) -> StateSpace: ...
    def dc_gain(self) -> np.ndarray: ...
    def frequency_response(self, s: complex) -> np.ndarray: ...
    def bode(self, input: Channel, output: Channel,
             omega: Optional[Sequence[float]] = None) -> Bode: ...
    def step(self, input: Channel, t_end: float = 2.0, dt: float = 1e-3) -> TimeResponse: ...
    def impulse(self, input: Channel, t_end: float = 2.0, dt: float = 1e-3) -> TimeResponse: ...
    def step_info(self, input: Channel, output: Channel, t_end: float = 10.0,
                  dt: float = 1e-3) -> StepInfo: ...
    def controllability_rank(self) -> int: ...
    def observability_rank(self) -> int: ...
    def subsystem(self, inputs: Sequence[Channel], outputs: Sequence[Channel]) -> StateSpace: ...

class LqrResult:
    K: np.ndarray
    X: np.ndarray
    closed_loop_poles: list[complex]
    residual: float

def eigenvalues(M: ArrayLike) -> list[complex]: ...
def write_report(run_dirs: Sequence[Union[str, PathLike]], out: Union[str, PathLike],
                 title: str = "") -> None: ...

# Internal: used by the package's Python modules.
class _Scenario: ...
class _Run: ...
class _Comparison: ...
class _RoaResult: ...
class _RoaOptions: ...
class _VecEnvCore: ...
def _simulate(scenario: _Scenario, controller: Optional[Callable[..., Any]],
              error_estimate: bool) -> _Run: ...
def _compare(scenario: _Scenario) -> _Comparison: ...

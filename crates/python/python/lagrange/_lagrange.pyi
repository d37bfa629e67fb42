"""Types of the native module (see lagrange/__init__.py for the documented API)."""

from typing import Any

class LagrangeError(Exception): ...

class ModelError(LagrangeError):
    file: str
    line: int
    column: int
    message: str
    hint: str | None
    report: str

class DerivationError(LagrangeError): ...

class SimulationError(LagrangeError):
    t: float
    state: list[float]
    partial: dict[str, Any]

def read(text: str, file: str) -> dict[str, Any]: ...
def constant(option: str, text: str) -> float: ...
def derive(
    text: str,
    file: str,
    independent: list[str] | None = None,
    hamiltonian: bool = False,
    routh: list[str] | None = None,
    conserved: bool = False,
) -> dict[str, str]: ...
def check(text: str, file: str, given: tuple[str, str] | None = None, samples: int = 32) -> dict[str, str]: ...
def simulate(
    text: str,
    file: str,
    t_end: float,
    dt_out: float,
    rtol: float,
    atol: float,
    method: str,
    set: list[tuple[str, float]],
    init: list[tuple[str, float]],
    inputs: list[tuple[str, str]],
    backend: str = "interpreter",
    max_steps: int | None = None,
) -> dict[str, Any]: ...
def sweep_runs(
    text: str,
    file: str,
    runs: list[list[tuple[str, float]]],
    swept: list[str],
    t_end: float,
    dt_out: float,
    rtol: float,
    atol: float,
    method: str,
) -> list[dict[str, Any]]: ...
def codegen(text: str, file: str, lang: str) -> dict[str, str]: ...
def linearize(
    text: str,
    file: str,
    about: list[tuple[str, str]],
    set: list[tuple[str, float]],
    inputs: list[tuple[str, str]],
    outputs: list[tuple[str, str]],
    time: float = 0.0,
) -> dict[str, str]: ...
def equilibria(
    text: str,
    file: str,
    set: list[tuple[str, float]],
    inputs: list[tuple[str, str]],
    starts: int,
    ranges: list[tuple[str, float, float]] = [],
    time: float = 0.0,
) -> dict[str, str]: ...
def fmu(text: str, file: str, path: str, cc: str) -> int: ...
def example_chain(links: int) -> str: ...

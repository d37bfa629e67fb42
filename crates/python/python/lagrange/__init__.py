"""lagrange: equations of motion by Lagrange's equations, from Python.

Read a model, derive its equations step by step (exactly), check them against
Newton–Euler, simulate them, sweep them over parameters, and generate code —
the same engine as the ``lagrange`` command line, without leaving a notebook::

    import lagrange
    model = lagrange.Model.from_file("examples/cart_pendulum.lag")
    d = model.derive()             # shows as LaTeX in a notebook
    d.mass_matrix                  # [['m + M', 'l*m*cos(theta)/2'], ...]
    M, f = d.to_sympy()            # SymPy matrices in dynamicsymbols form
    run = model.simulate(10.0, dt_out=0.01, set={"k": 60})
    run["theta"]                   # a NumPy array
    frame = lagrange.sweep(model, {"k": [10, 20, 30], "c": [0.0, 0.5]}, t_end=10.0)
"""

from __future__ import annotations

import itertools
import json
import os
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _lagrange
from ._lagrange import DerivationError, LagrangeError, ModelError, SimulationError

__all__ = [
    "Model",
    "Derivation",
    "CheckResult",
    "Linearization",
    "Equilibria",
    "SimulationResult",
    "sweep",
    "LagrangeError",
    "ModelError",
    "DerivationError",
    "SimulationError",
]


class Model:
    """A model read from a ``.lag`` file or its text.

    Reading checks the whole file; an error raises :class:`ModelError` with the
    file, line, column and message the CLI prints::

        >>> Model.from_str("coordinate x = 0\\nparticle p mass 1 at (x, 0)\\n").states
        ['x', 'x_dot']
    """

    def __init__(self, text: str, file: str = "model.lag") -> None:
        info = _lagrange.read(text, file)
        self.text: str = text
        self.file: str = file
        self.name: str = info["name"]
        #: The state's names: the coordinates, then their rates.
        self.states: list[str] = info["states"]
        #: Parameter values by name.
        self.parameters: dict[str, float] = info["parameters"]
        #: Input names.
        self.inputs: list[str] = info["inputs"]

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> "Model":
        """Reads the model file at ``path``."""
        path = os.fspath(path)
        with open(path, encoding="utf-8") as f:
            return cls(f.read(), path)

    @classmethod
    def from_str(cls, text: str, name: str = "model.lag") -> "Model":
        """Reads a model from its text; ``name`` is the file name errors give."""
        return cls(text, name)

    @classmethod
    def chain(cls, links: int) -> "Model":
        """The N-link pendulum on a spring-mounted cart (``lagrange example chain --links N``)."""
        return cls(_lagrange.example_chain(int(links)), f"chain{int(links)}.lag")

    def __repr__(self) -> str:
        return f"Model({self.name!r}: states {self.states})"

    def derive(
        self,
        eliminate: bool = False,
        independent: Sequence[str] | None = None,
        hamiltonian: bool = False,
        routh: Sequence[str] | None = None,
    ) -> "Derivation":
        """The equations of motion, every step (raises :class:`DerivationError`).

        For a constrained model, ``eliminate=True`` adds the minimal equations in
        independent coordinates (lagrange's choice, or ``independent``), as
        ``lagrange derive --eliminate`` / ``--independent`` do. ``hamiltonian=True``
        adds Hamilton's side (the momenta, H, Hamilton's equations and the
        conserved quantities with their reasons), ``routh=["phi", ...]`` Routh's
        reduction for those cyclic coordinates, as ``--hamiltonian`` and
        ``--routh`` do."""
        chosen = list(independent) if independent is not None else ([] if eliminate else None)
        cyclic = list(routh) if routh is not None else None
        return Derivation(_lagrange.derive(self.text, self.file, chosen, bool(hamiltonian), cyclic))

    def conserved(self) -> list[dict[str, Any]]:
        """The conserved quantities found, each a dict with its ``name`` (``p_<q>``
        or ``h``), ``expression`` (in q, q̇, t; the model file's syntax), ``kind``
        (``cyclic`` or ``jacobi``), ``coordinate`` and the ``reason`` in words.
        The whole finding, with the coordinates that are not cyclic and whether
        h = T + V, is ``derive(hamiltonian=True).json["conserved"]``."""
        raw = _lagrange.derive(self.text, self.file, None, False, None, True)
        return json.loads(raw["json"])["conserved"]["quantities"]

    def check(self, given: str | os.PathLike[str] | None = None, samples: int = 32) -> "CheckResult":
        """Derives the equations a second way (Newton–Euler) and compares; samples
        M's positive definiteness at ``samples`` states; checks dimensions; with
        ``given`` (a hand derivation, docs/hand-format.md) checks it step by step.
        The result's ``json`` is what ``lagrange check --format json`` writes, its
        ``text``, ``latex``, ``markdown`` and ``html`` the other formats."""
        hand = None
        if given is not None:
            path = os.fspath(given)
            with open(path, encoding="utf-8") as f:
                hand = (path, f.read())
        return CheckResult(_lagrange.check(self.text, self.file, hand, int(samples)))

    def simulate(
        self,
        t_end: float,
        dt_out: float = 0.01,
        set: Mapping[str, float | str] | None = None,
        init: Mapping[str, float | str] | None = None,
        inputs: Mapping[str, str] | None = None,
        method: str = "dopri5",
        rtol: float = 1e-8,
        atol: float = 1e-10,
        backend: str = "interpreter",
        max_steps: int | None = None,
    ) -> "SimulationResult":
        """Integrates from the initial state to ``t_end``, sampling every ``dt_out``.

        ``set`` overrides parameters, ``init`` initial coordinates or rates
        (each a number or a constant expression as text, ``"5*pi/36"``),
        ``inputs`` defines inputs as expressions of ``t``. The GIL is released
        while integrating; Ctrl-C stops the run. A run that stops early raises
        :class:`SimulationError` with ``.t``, ``.state`` and the samples so far
        in ``.partial`` (a :class:`SimulationResult`); samples that no longer
        fit in memory raise :class:`MemoryError`, and a run asked for more than
        10⁷ samples warns first (:class:`ResourceWarning`). ``backend`` is
        ``"interpreter"``, ``"jit"`` (Cranelift, in-process) or ``"native"`` (the
        system C compiler, falling back to the JIT), as ``--jit`` and
        ``--native`` choose; what was used is in ``summary["backend"]``.
        ``max_steps`` raises (or lowers) the 10⁸ steps a run may take.
        """
        try:
            out = _lagrange.simulate(
                self.text,
                self.file,
                float(t_end),
                float(dt_out),
                float(rtol),
                float(atol),
                method,
                _pairs(set),
                _pairs(init, "init"),
                [(k, str(v)) for k, v in (inputs or {}).items()],
                backend,
                None if max_steps is None else int(max_steps),
            )
        except SimulationError as e:
            e.partial = SimulationResult(e.partial)
            raise
        return SimulationResult(out)

    def codegen(self, lang: str) -> dict[str, str]:
        """The module ``lagrange codegen`` writes, as ``{file name: text}``."""
        return _lagrange.codegen(self.text, self.file, lang)

    def fmu(self, path: str | os.PathLike[str], cc: str = "cc") -> int:
        """Builds the FMI 2.0 FMU ``lagrange fmu`` builds at ``path``; its size in bytes.

        ``path`` ends in ``.fmu``; it may not be the model file (a link to it
        included), nor a directory, nor in a directory that does not exist
        (:class:`LagrangeError`). The file is written whole or not at all."""
        return _lagrange.fmu(self.text, self.file, os.fspath(path), cc)

    def linearize(
        self,
        about: Mapping[str, Any] | None = None,
        set: Mapping[str, float | str] | None = None,
        inputs: Mapping[str, Any] | None = None,
        outputs: Mapping[str, str] | None = None,
        time: float = 0.0,
    ) -> "Linearization":
        """M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu about ``about`` (coordinates and rates,
        values or expressions such as ``"pi"``; default: the equilibrium nearest
        the initial configuration), the state space A, B, C, D (``outputs``:
        name -> expression; default the coordinates) and the modes, in every
        format of ``lagrange linearize``; time-dependent terms are taken at
        ``time``."""
        raw = _lagrange.linearize(
            self.text,
            self.file,
            [(k, str(v)) for k, v in (about or {}).items()],
            _pairs(set),
            [(k, str(v)) for k, v in (inputs or {}).items()],
            [(k, str(v)) for k, v in (outputs or {}).items()],
            float(time),
        )
        return Linearization(raw)

    def equilibria(
        self,
        set: Mapping[str, float | str] | None = None,
        inputs: Mapping[str, Any] | None = None,
        starts: int = 256,
        ranges: Mapping[str, tuple[float, float]] | None = None,
        time: float = 0.0,
    ) -> "Equilibria":
        """Every equilibrium found from ``starts`` starting points, each with
        ``q``, ``exact`` (strings), ``stability`` and ``modes``: a list, with
        the report of ``lagrange equilibria`` in every format beside.
        ``ranges`` searches coordinates over ``(low, high)`` in their declared
        units, as ``--range`` does."""
        raw = _lagrange.equilibria(
            self.text,
            self.file,
            _pairs(set),
            [(k, str(v)) for k, v in (inputs or {}).items()],
            int(starts),
            [(str(k), float(lo), float(hi)) for k, (lo, hi) in (ranges or {}).items()],
            float(time),
        )
        return Equilibria(raw)


def _value(option: str, v: float | str) -> float:
    """A number, or a constant expression as text (``"5*pi/36"``) read as ``--set`` reads it."""
    return _lagrange.constant(option, v) if isinstance(v, str) else float(v)


def _pairs(values: Mapping[str, float | str] | None, option: str = "set") -> list[tuple[str, float]]:
    return [(str(k), _value(f"{option} {k}", v)) for k, v in (values or {}).items()]


class Derivation:
    """The derivation: every step as the CLI's JSON, and its reports.

    Expressions are strings in the model file's syntax; :meth:`to_sympy` turns
    the equations into SymPy. In a notebook the derivation shows as LaTeX.
    """

    def __init__(self, raw: Mapping[str, str]) -> None:
        #: The CLI's ``derive --format json`` document.
        self.json: dict[str, Any] = json.loads(raw["json"])
        #: The text report (what ``lagrange derive`` prints).
        self.text: str = raw["text"]
        #: The LaTeX report.
        self.latex: str = raw["latex"]
        #: The Markdown report.
        self.markdown: str = raw["markdown"]
        #: The report as an HTML fragment (equations as MathML).
        self.html: str = raw["html"]

    @property
    def coordinates(self) -> list[str]:
        return [c["name"] for c in self.json["coordinates"]]

    @property
    def hamiltonian(self) -> dict[str, Any] | None:
        """Hamilton's side (``derive(hamiltonian=True)``): the momenta, H and
        Hamilton's equations as the JSON's ``hamiltonian`` has them, else None."""
        return self.json.get("hamiltonian")

    def conserved(self) -> list[dict[str, Any]] | None:
        """The conserved quantities with their reasons (after
        ``derive(hamiltonian=True)`` or ``routh=...``), else None."""
        found = self.json.get("conserved")
        return None if found is None else found["quantities"]

    @property
    def mass_matrix(self) -> list[list[str]]:
        return self.json["mass_matrix"]

    @property
    def forcing(self) -> list[str]:
        return self.json["forcing"]

    @property
    def reactions(self) -> list[dict[str, Any]]:
        return self.json["reactions"]

    @property
    def steps(self) -> dict[str, Any]:
        """T, V, L, the Lagrange terms per coordinate, the generalized forces and the equations."""
        keys = [
            "kinetic_energy",
            "potential_energy",
            "lagrangian",
            "lagrange_terms",
            "generalized_forces",
            "equations",
        ]
        return {k: self.json[k] for k in keys}

    def __str__(self) -> str:
        return self.text

    def _repr_markdown_(self) -> str:
        return self.markdown

    def _repr_latex_(self) -> str:
        m = self.json
        rows = " \\\\ ".join(" & ".join(_latex(e) for e in row) for row in m["mass_matrix"])
        f = " \\\\ ".join(_latex(e) for e in m["forcing"])
        q = " \\\\ ".join(f"\\ddot{{{c}}}" for c in self.coordinates)
        return (
            f"$$\\begin{{pmatrix}} {rows} \\end{{pmatrix}}"
            f"\\begin{{pmatrix}} {q} \\end{{pmatrix}} = \\begin{{pmatrix}} {f} \\end{{pmatrix}}$$"
        )

    def to_sympy(self) -> tuple[Any, Any]:
        """``(M, f)`` as SymPy matrices, coordinates and inputs as
        ``dynamicsymbols`` (functions of ``t``), rates as their derivatives."""
        import sympy
        from sympy.physics.mechanics import dynamicsymbols
        from sympy.parsing.sympy_parser import convert_xor, parse_expr, standard_transformations

        t = dynamicsymbols._t
        names: dict[str, Any] = {
            "t": t,
            "pi": sympy.pi,
            "sin": sympy.sin,
            "cos": sympy.cos,
            "tan": sympy.tan,
            "exp": sympy.exp,
            "ln": sympy.log,
            "sqrt": sympy.sqrt,
            "abs": sympy.Abs,
            "sign": sympy.sign,
        }
        for p in self.json["parameters"]:
            names[p["name"]] = sympy.Symbol(p["name"])
        for d in self.json.get("definitions", []):
            names[d["name"]] = sympy.Symbol(d["name"])
        for c in self.json["coordinates"]:
            q = dynamicsymbols(c["name"])
            names[c["name"]] = q
            names[c["velocity"]] = q.diff(t)
            names[c["acceleration"]] = q.diff(t, 2)
        for u in self.json.get("inputs", []):
            name = u["name"] if isinstance(u, dict) else u
            v = dynamicsymbols(name)
            names[name] = v
            names[f"{name}_dot"] = v.diff(t)
        transformations = standard_transformations + (convert_xor,)

        def parse(e: str) -> Any:
            return parse_expr(e, local_dict=names, transformations=transformations)

        M = sympy.Matrix([[parse(e) for e in row] for row in self.json["mass_matrix"]])
        f = sympy.Matrix([parse(e) for e in self.json["forcing"]])
        return M, f


def _latex(e: str) -> str:
    """A model-syntax expression in LaTeX (plain, for the notebook preview)."""
    return e.replace("*", " ").replace("_ddot", "''").replace("_dot", "'")


class _Report:
    """What every result has: the report of its command in every format."""

    def __init__(self, raw: Mapping[str, str]) -> None:
        #: All of it as ``--format json`` writes it.
        self.json: dict[str, Any] = json.loads(raw["json"])
        #: The text report (what the command prints).
        self.text: str = raw["text"]
        #: The LaTeX report (a document that compiles with pdflatex).
        self.latex: str = raw["latex"]
        #: The Markdown report.
        self.markdown: str = raw["markdown"]
        #: The report as an HTML fragment (equations as MathML).
        self.html: str = raw["html"]

    def __str__(self) -> str:
        return self.text

    def _repr_markdown_(self) -> str:
        return self.markdown


def _latex_number(x: float | None) -> str:
    """A number for MathJax, six significant digits: ``1.5 \\times 10^{-7}``."""
    if x is None:
        return "\\text{NaN}"
    mantissa, _, exponent = f"{x:.6g}".partition("e")
    return mantissa if not exponent else f"{mantissa} \\times 10^{{{int(exponent)}}}"


def _latex_text(s: str) -> str:
    """Words for MathJax's ``\\text{…}``, which takes them as they are but for braces."""
    return s.replace("{", "(").replace("}", ")")


class Linearization(_Report):
    """A linearization: the matrices as NumPy arrays (``M0``, ``C0``, ``K0``,
    ``B0``, ``A``, ``B``, ``C``, ``D``), ``symbolic`` (strings, at an exact
    equilibrium), ``frequencies`` (rad/s), ``eigenvalues`` (complex),
    ``stability``; ``json`` is what ``lagrange linearize --format json`` writes,
    ``text``, ``latex``, ``markdown`` and ``html`` the other formats."""

    def __init__(self, raw: Mapping[str, str]) -> None:
        super().__init__(raw)
        data = self.json
        for key in ["M0", "C0", "K0", "B0", "A", "B", "C", "D"]:
            setattr(self, key, np.array(data[key], dtype=float))
        self.states: list[str] = data["states"]
        self.inputs: list[str] = data["inputs"]
        self.outputs: list[str] = data["outputs"]
        self.equilibrium: bool = data["equilibrium"]
        self.symbolic: dict[str, Any] | None = data["symbolic"]
        modes = data["modes"]
        self.stability: str = modes["stability"]
        self.frequencies = np.array([m["omega"] if m["omega"] is not None else np.nan for m in modes["undamped"]])
        self.shapes = np.array([m["shape"] for m in modes["undamped"]])
        self.eigenvalues = np.array([complex(e["re"], e["im"]) for e in modes["eigenvalues"]])

    def _repr_latex_(self) -> str:
        rows = " \\\\ ".join(" & ".join(_latex_number(x) for x in row) for row in self.json["A"])
        return f"$$\\dot x = A x + B u, \\quad A = \\begin{{bmatrix}} {rows} \\end{{bmatrix}} \\quad \\text{{({self.stability})}}$$"

    def __repr__(self) -> str:
        return f"Linearization({self.stability}, frequencies {self.frequencies} rad/s)"


class Equilibria(list):
    """The equilibria ``lagrange equilibria`` finds: a list of dicts (``q``,
    ``exact`` as strings, ``stability``, ``modes``), with ``json`` (what
    ``--format json`` writes) and the report as ``text``, ``latex``,
    ``markdown`` and ``html``."""

    def __init__(self, raw: Mapping[str, str]) -> None:
        report = _Report(raw)
        super().__init__(report.json["equilibria"])
        self.json: dict[str, Any] = report.json
        self.text: str = report.text
        self.latex: str = report.latex
        self.markdown: str = report.markdown
        self.html: str = report.html

    def __str__(self) -> str:
        return self.text

    def _repr_markdown_(self) -> str:
        return self.markdown

    def _repr_latex_(self) -> str:
        names = self.json["coordinates"]
        lines = [
            ", ".join(f"{_latex_text(q)} = {_latex_text(x)}" for q, x in zip(names, e["exact"])) + f": {e['stability']}"
            for e in self
        ]
        body = " \\\\ ".join(f"\\text{{{line}}}" for line in lines) or "\\text{no equilibrium found}"
        return f"$$\\begin{{array}}{{l}} {body} \\end{{array}}$$"


class CheckResult(_Report):
    """What ``check`` found: ``passed``; per coordinate whether the equations
    agree and their difference; ``given``, the hand derivation's steps (when one
    was checked); ``json``, all of it as the CLI writes it; ``text``, ``latex``,
    ``markdown`` and ``html``, the report in each format."""

    def __init__(self, raw: Mapping[str, str]) -> None:
        super().__init__(raw)
        data = self.json
        self.passed: bool = data["passed"]
        self.symmetric: bool | None = data["mass_matrix_symmetric"]
        self.equations: list[dict[str, Any]] = data["equations"]
        self.given: dict[str, Any] | None = data["given"]

    def __bool__(self) -> bool:
        return self.passed

    def _repr_latex_(self) -> str:
        lines = [
            f"\\text{{equation of {_latex_text(e['coordinate'])}: {'agrees' if e['agrees'] else 'DIFFERS'}}}"
            for e in self.equations
        ]
        lines.append("\\textbf{" + ("all checks passed" if self.passed else "check FAILED") + "}")
        return "$$\\begin{array}{l} " + " \\\\ ".join(lines) + " \\end{array}$$"

    def __repr__(self) -> str:
        return f"CheckResult(passed={self.passed})"


class SimulationResult:
    """The samples of a run: a NumPy array per column (``result["theta"]``)."""

    def __init__(self, raw: Mapping[str, Any]) -> None:
        self.columns: list[str] = list(raw["columns"])
        # the samples arrive as one flat buffer of native f64, row after row
        rows = np.frombuffer(raw["data"], dtype=np.float64).reshape(-1, max(len(self.columns), 1))
        #: Every column, by name.
        self.data: dict[str, np.ndarray] = {c: rows[:, i].copy() for i, c in enumerate(self.columns)}
        #: Steps, rejections, evaluations, the energy balance error, the time
        #: reached, the machine code used (``backend``) and how q̈ was computed
        #: (``rhs``: ``dense``, ``recursive`` or ``constrained``).
        self.summary: dict[str, Any] = dict(raw["summary"])

    def __getitem__(self, column: str) -> np.ndarray:
        return self.data[column]

    def __len__(self) -> int:
        return len(self.data[self.columns[0]]) if self.columns else 0

    def to_pandas(self) -> Any:
        """The samples as a pandas DataFrame, one column each."""
        import pandas as pd

        return pd.DataFrame(self.data, columns=self.columns)

    def __repr__(self) -> str:
        return f"SimulationResult({len(self)} samples of {self.columns})"


def _runs(grid: Mapping[str, Iterable[float]] | None, samples: Any) -> list[list[tuple[str, float]]]:
    if (grid is None) == (samples is None):
        raise ValueError("give exactly one of grid (name -> values) or samples (rows of name -> value)")
    if grid is not None:
        names = list(grid)
        values = [[_value(f"grid {n}", v) for v in grid[n]] for n in names]
        return [list(zip(names, combo)) for combo in itertools.product(*values)]
    if hasattr(samples, "to_dict"):  # a pandas DataFrame
        samples = samples.to_dict("records")
    return [[(str(k), _value(f"samples {k}", v)) for k, v in row.items()] for row in samples]


def _swept(runs: list[list[tuple[str, float]]]) -> list[str]:
    """Every name some run assigns, in order of first appearance."""
    names: dict[str, None] = {}
    for r in runs:
        for k, _ in r:
            names.setdefault(k, None)
    return list(names)


def _run_batch(
    text: str, file: str, runs: list[list[tuple[str, float]]], swept: list[str], t_end: float,
    dt_out: float, rtol: float, atol: float, method: str,
) -> list[dict[str, Any]]:
    """One Dask task: a batch of runs, in parallel in Rust (every batch compiled
    with the whole sweep's names free, so that its numbers are the local sweep's)."""
    return _lagrange.sweep_runs(text, file, runs, swept, t_end, dt_out, rtol, atol, method)


def sweep(
    model: Model,
    grid: Mapping[str, Iterable[float]] | None = None,
    samples: Any = None,
    t_end: float = 10.0,
    dt_out: float = 0.01,
    outputs: Sequence[str] | None = None,
    client: Any = None,
    batch_size: int = 500,
    method: str = "dopri5",
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> Any:
    """Simulates ``model`` for every combination of ``grid`` (name -> values) or
    every row of ``samples`` (a DataFrame or dicts of name -> value; names are
    parameters, coordinates or rates) and returns one pandas DataFrame, a row
    per run: its values, ``error`` (None, or why it stopped), ``t_reached``,
    ``final_<state>``, ``max_<state>`` (largest magnitude), ``energy_error``,
    ``events`` and ``steps`` (``outputs`` keeps a subset of these).

    Without ``client`` the runs go in parallel on every local core (in Rust, no
    Python per run). With a ``dask.distributed.Client`` they are cut into
    batches of ``batch_size``, one Dask task each, and gathered. A failed run is
    a row with its error; the sweep goes on.
    """
    import pandas as pd

    runs = _runs(grid, samples)
    swept = _swept(runs)
    args = (model.text, model.file)
    rest = (float(t_end), float(dt_out), float(rtol), float(atol), method)
    if client is None:
        results = _lagrange.sweep_runs(*args, runs, swept, *rest)
    else:
        batches = [runs[i : i + batch_size] for i in range(0, len(runs), batch_size)]
        futures = client.map(_run_batch, *zip(*[(*args, b, swept, *rest) for b in batches]), pure=False)
        results = [r for batch in client.gather(futures) for r in batch]
    rows = []
    for r in results:
        row: dict[str, Any] = dict(r["assignments"])
        row["error"] = r["error"]
        row["t_reached"] = r["t_reached"]
        for name, v in zip(model.states, r["final_state"]):
            row[f"final_{name}"] = v
        for name, v in zip(model.states, r["maxima"]):
            row[f"max_{name}"] = v
        row["energy_error"] = r["energy_error"]
        row["events"] = r["events"]
        row["steps"] = r["steps"]
        rows.append(row)
    frame = pd.DataFrame(rows)
    if outputs is not None:
        assigned = [name for name, _ in runs[0]] if runs else []
        frame = frame[assigned + ["error"] + [o for o in outputs if o != "error"]]
    return frame

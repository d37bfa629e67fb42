"""The Python package against the command line (its JSON and CSV), SymPy and
hand results. Run by .ci/run after `cargo test` (which builds the CLI binary
these tests compare with): `pytest crates/python/tests`."""

import csv
import glob
import io
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import lagrange

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
EXAMPLES = os.path.join(ROOT, "examples")
SEED_CASES = ["cart_pendulum", "cart_pendulum_forced", "cart_pendulum_damped", "cart_pendulum_coulomb"]


def cli(*args):
    """The lagrange binary's stdout (LAGRANGE_BIN, else the debug build)."""
    binary = os.environ.get("LAGRANGE_BIN", os.path.join(ROOT, "target", "debug", "lagrange"))
    assert os.path.exists(binary), f"{binary}: run `cargo build` (or cargo test) first"
    out = subprocess.run([binary, *args], capture_output=True, text=True)
    return out


def example(name):
    return os.path.join(EXAMPLES, f"{name}.lag")


def test_a_model_reads_from_a_file_or_a_string():
    m = lagrange.Model.from_file(example("cart_pendulum"))
    assert m.name == "cart_pendulum"
    assert m.states == ["X", "theta", "X_dot", "theta_dot"]
    assert m.parameters == {"M": 2.0, "m": 1.0, "l": 0.8, "k": 50.0, "g": 9.81}
    s = lagrange.Model.from_str("coordinate x = 0\nparticle p mass 1 at (x, 0)\n", "free.lag")
    assert s.states == ["x", "x_dot"] and s.inputs == []
    assert lagrange.Model.from_file(example("cart_pendulum_forced")).inputs == ["f1", "f2"]


def test_a_bad_model_raises_model_error_with_the_place_and_the_clis_message():
    text = "coordinate x = 0\nparticle p mass 1 at (y, 0)\n"
    with pytest.raises(lagrange.ModelError) as info:
        lagrange.Model.from_str(text, "bad.lag")
    e = info.value
    assert (e.file, e.line, e.column) == ("bad.lag", 2, 23)
    assert e.message == "unknown symbol `y`"
    assert isinstance(e, lagrange.LagrangeError)
    # the CLI prints the same report for the same file
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"bad-{os.getpid()}.lag")
    with open(path, "w") as f:
        f.write(text)
    try:
        out = cli("derive", path)
        assert out.returncode == 2
        assert e.report.replace("bad.lag", path) in out.stderr
    finally:
        os.remove(path)
    with pytest.raises(OSError):
        lagrange.Model.from_file(os.path.join(EXAMPLES, "no_such_model.lag"))


def test_the_derivation_is_the_clis_json_and_its_reports():
    m = lagrange.Model.from_file(example("cart_pendulum"))
    d = m.derive()
    import json

    theirs = json.loads(cli("derive", example("cart_pendulum"), "--format", "json").stdout)
    assert d.json == theirs
    assert d.mass_matrix == [["m + M", "l*m*cos(theta)/2"], ["l*m*cos(theta)/2", "l^2*m/3"]]
    assert d.forcing == theirs["forcing"]
    assert d.reactions[0]["joint"] == "pivot"
    assert set(d.steps) >= {"kinetic_energy", "lagrange_terms", "equations"}
    assert d.coordinates == ["X", "theta"]
    assert str(d) == cli("derive", example("cart_pendulum")).stdout
    assert "\\ddot{theta}" in d._repr_latex_()
    assert d._repr_markdown_() == cli("derive", example("cart_pendulum"), "--format", "markdown").stdout
    assert "\\begin{document}" in d.latex or "\\[" in d.latex or "$$" in d.latex


def test_to_sympy_agrees_with_the_json_and_with_the_hand_derivation():
    import sympy
    from sympy.physics.mechanics import dynamicsymbols

    d = lagrange.Model.from_file(example("cart_pendulum")).derive()
    M, f = d.to_sympy()
    t = dynamicsymbols._t
    X, th = dynamicsymbols("X theta")
    Mc, mr, l, k, g = sympy.symbols("M m l k g")
    # the lecture's case (a), derived by hand: T = (M+m)Ẋ²/2 + m l cosθ Ẋθ̇/2 + m l² θ̇²/6
    assert sympy.simplify(M - sympy.Matrix([[Mc + mr, mr * l * sympy.cos(th) / 2],
                                            [mr * l * sympy.cos(th) / 2, mr * l**2 / 3]])) == sympy.zeros(2, 2)
    hand_f = sympy.Matrix([-k * X + mr * l * sympy.sin(th) * th.diff(t) ** 2 / 2, -g * mr * l * sympy.sin(th) / 2])
    assert sympy.simplify(f - hand_f) == sympy.zeros(2, 1)
    # and the JSON's strings read by SymPy directly, with plain symbols for the rates
    plain = {X: sympy.Symbol("X"), th: sympy.Symbol("theta")}
    rates = {X.diff(t): sympy.Symbol("X_dot"), th.diff(t): sympy.Symbol("theta_dot")}
    for ours, text in zip(list(f), d.forcing):
        theirs = sympy.sympify(text.replace("^", "**"))
        assert sympy.simplify(ours.subs(rates).subs(plain) - theirs) == 0


def test_check_agrees_for_every_shipped_example_it_can_take():
    for name in SEED_CASES + ["double_pendulum", "heavy_top"]:
        r = lagrange.Model.from_file(example(name)).check()
        assert r.passed and bool(r), name
        assert all(e["agrees"] and e["difference"] == "0" for e in r.equations)


def read_csv_text(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], rows[1:]


def read_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


@pytest.mark.parametrize("name", SEED_CASES)
def test_simulate_matches_the_clis_csv(name):
    run = lagrange.Model.from_file(example(name)).simulate(3.0, dt_out=0.05)
    header, rows = read_csv(cli("simulate", example(name), "--t-end", "3", "--dt-out", "0.05").stdout)
    assert run.columns == header
    assert len(run) == len(rows)
    for i, c in enumerate(header):
        assert np.max(np.abs(run[c] - rows[:, i])) <= 1e-12 * max(1.0, np.max(np.abs(rows[:, i]))), c
    frame = run.to_pandas()
    assert list(frame.columns) == header and frame.shape == rows.shape
    assert run.summary["t_reached"] == 3.0


def test_simulate_takes_set_init_inputs_and_method():
    m = lagrange.Model.from_file(example("cart_pendulum_forced"))
    run = m.simulate(1.0, dt_out=0.1, set={"k": 60}, init={"theta": 0.3},
                     inputs={"f1": "sin(t)", "f2": "0"}, method="dop853", rtol=1e-10, atol=1e-12)
    header, rows = read_csv(cli("simulate", example("cart_pendulum_forced"), "--t-end", "1", "--dt-out", "0.1",
                                "--set", "k=60", "--init", "theta=0.3", "--input", "f1=sin(t)", "--input", "f2=0",
                                "--method", "dop853", "--rtol", "1e-10", "--atol", "1e-12").stdout)
    for i, c in enumerate(header):
        assert np.allclose(run[c], rows[:, i], rtol=1e-12, atol=1e-12), c
    with pytest.raises(ValueError):
        m.simulate(1.0, method="euler")


def test_a_failed_run_raises_simulation_error_with_where_and_what_it_had():
    m = lagrange.Model.from_file(example("cart_pendulum_forced"))
    with pytest.raises(lagrange.SimulationError) as info:
        # a force that grows without bound as t approaches 0.5
        m.simulate(1.0, inputs={"f1": "1/(0.5 - t)^2"})
    e = info.value
    assert 0.3 < e.t <= 0.5, e.t
    assert isinstance(e.partial, lagrange.SimulationResult)
    assert len(e.partial["t"]) > 10


def test_values_the_model_refuses_are_refused_as_the_cli_refuses_them():
    m = lagrange.Model.from_file(example("cart_pendulum_damped"))
    with pytest.raises(lagrange.ModelError) as info:
        m.simulate(1.0, set={"m": 0.0})  # a massless rod
    assert "the mass of `rod` would be 0" in str(info.value)
    assert info.value.line == 16
    with pytest.raises(lagrange.ModelError) as info:
        m.simulate(1.0, set={"c": -1.0})
    assert "a damping coefficient would be -1" in str(info.value)
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(lagrange.LagrangeError) as info:
            m.simulate(1.0, set={"k": bad})
        assert "not a finite number" in str(info.value), str(info.value)


def test_ctrl_c_stops_a_long_run():
    script = textwrap.dedent(f"""
        import lagrange, time
        m = lagrange.Model.from_file({example('cart_pendulum')!r})
        print('started', flush=True)
        try:
            m.simulate(1e6, dt_out=1e3)  # ~6e7 steps: a minute's work
        except KeyboardInterrupt:
            print('interrupted', flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    started = time.time()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert "interrupted" in out
    assert time.time() - started < 5


def test_codegen_gives_the_clis_files():
    files = lagrange.Model.from_file(example("double_pendulum")).codegen("python")
    assert set(files) == {"double_pendulum.py", "example.py"}
    assert "def rhs(t, y, u, p):" in files["double_pendulum.py"]
    with pytest.raises(ValueError):
        lagrange.Model.from_file(example("double_pendulum")).codegen("cobol")


def grid_runs():
    ks = np.linspace(10.0, 100.0, 100)
    cs = np.linspace(0.0, 2.0, 100)
    return {"k": ks, "c": cs}


def test_a_sweep_is_the_same_locally_and_on_dask_and_failed_runs_are_rows():
    from dask.distributed import Client, LocalCluster

    m = lagrange.Model.from_file(example("cart_pendulum_damped"))
    grid = grid_runs()
    samples = [{"k": k, "c": c} for k in grid["k"] for c in grid["c"]]
    samples.append({"k": 50.0, "c": 0.5, "m": 0.0})  # a massless rod: a row with its error
    assert len(samples) == 10_001
    t0 = time.perf_counter()
    local = lagrange.sweep(m, samples=samples, t_end=10.0)
    t_local = time.perf_counter() - t0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            t0 = time.perf_counter()
            remote = lagrange.sweep(m, samples=samples, t_end=10.0, client=client, batch_size=500)
            t_dask = time.perf_counter() - t0
    assert len(local) == 10_001 and list(local.columns) == list(remote.columns)
    assert local.drop(columns=["error"]).equals(remote.drop(columns=["error"]))
    assert list(local["error"].isna()) == list(remote["error"].isna())
    assert local["error"].isna().sum() == 10_000
    failed = local.iloc[-1]
    assert "the mass of `rod` would be 0" in failed["error"]
    # each row is the single run given the same values of the swept names (m is
    # swept too, at its model value 1 in this row), bit for bit
    one = m.simulate(10.0, set={"k": samples[1234]["k"], "c": samples[1234]["c"], "m": 1.0})
    row = local.iloc[1234]
    for s in m.states:
        assert row[f"final_{s}"] == one[s][-1]
        assert row[f"max_{s}"] == np.max(np.abs(one[s]))
    # the figures for the record
    t0 = time.perf_counter()
    for _ in range(20):
        m.simulate(10.0)
    t_single = (time.perf_counter() - t0) / 20
    print(f"\nsweep of 10 001 runs: local {10_001 / t_local:.0f} runs/s ({t_local:.2f} s), "
          f"Dask LocalCluster (2 workers) {10_001 / t_dask:.0f} runs/s ({t_dask:.2f} s); "
          f"one simulate call {t_single * 1e3:.2f} ms, i.e. {t_single * 10_001 / t_local:.1f}x the sweep's per-run wall time")


def test_a_grid_sweep_and_its_outputs():
    m = lagrange.Model.from_file(example("cart_pendulum_damped"))
    frame = lagrange.sweep(m, {"k": [20, 40], "theta": [0.1, 0.5]}, t_end=1.0, outputs=["final_theta", "energy_error"])
    assert list(frame.columns) == ["k", "theta", "error", "final_theta", "energy_error"]
    assert len(frame) == 4 and frame["error"].isna().all()
    with pytest.raises(ValueError):
        lagrange.sweep(m, {"kk": [1.0]}, t_end=1.0)
    with pytest.raises(ValueError):
        lagrange.sweep(m, t_end=1.0)


def test_linearize_and_equilibria_are_the_clis():
    import json

    m = lagrange.Model.from_file(example("cart_pendulum"))
    lin = m.linearize(about={"X": 0, "theta": 0})
    theirs = json.loads(cli("linearize", example("cart_pendulum"), "--about", "X=0,theta=0", "--format", "json").stdout)
    assert lin.json == theirs
    assert lin.equilibrium and lin.stability == theirs["modes"]["stability"]
    assert lin.M0.shape == (2, 2) and lin.A.shape == (4, 4)
    # seed case (a), by hand: det(K0 - w^2 M0) = 0 with M0 = [[M+m, ml/2], [ml/2, ml^2/3]], K0 = diag(k, mgl/2)
    M, mm, l, k, g = 2.0, 1.0, 0.8, 50.0, 9.81
    a = (M + mm) * mm * l**2 / 3 - mm**2 * l**2 / 4
    b = -(k * mm * l**2 / 3 + (M + mm) * mm * g * l / 2)
    c = k * mm * g * l / 2
    w2 = sorted([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    assert np.allclose(sorted(lin.frequencies), np.sqrt(w2), rtol=1e-9)
    inverted = m.linearize(about={"X": 0, "theta": "pi"})
    assert inverted.stability == "unstable"
    found = m.equilibria()
    theirs = json.loads(cli("equilibria", example("cart_pendulum"), "--format", "json").stdout)["equilibria"]
    assert found == theirs
    assert {e["stability"] for e in found} == {"stable", "unstable"}


def test_fmu_writes_the_clis_fmu(tmp_path):
    import zipfile

    m = lagrange.Model.from_file(example("double_pendulum"))
    size = m.fmu(tmp_path / "dp.fmu")
    assert size == os.path.getsize(tmp_path / "dp.fmu")
    names = zipfile.ZipFile(tmp_path / "dp.fmu").namelist()
    assert "modelDescription.xml" in names and "binaries/linux64/double_pendulum.so" in names
    cli("fmu", example("double_pendulum"), "-o", str(tmp_path / "cli.fmu"))
    ours = zipfile.ZipFile(tmp_path / "dp.fmu").read("modelDescription.xml")
    theirs = zipfile.ZipFile(tmp_path / "cli.fmu").read("modelDescription.xml")
    assert ours == theirs


def test_fmu_refuses_the_model_a_directory_and_a_missing_directory(tmp_path):
    import shutil

    model = tmp_path / "dp.lag"
    shutil.copy(example("double_pendulum"), model)
    text = model.read_text()
    m = lagrange.Model.from_file(model)
    hard = tmp_path / "dp.fmu"
    os.link(model, hard)
    soft = tmp_path / "soft.fmu"
    os.symlink(model, soft)
    (tmp_path / "folder.fmu").mkdir()
    for path, says in [
        (model, "ends in .fmu"),
        (hard, "is the same file as the model"),
        (soft, "is the same file as the model"),
        (tmp_path / "folder.fmu", "is a directory"),
        (tmp_path / "missing" / "dp.fmu", "does not exist"),
    ]:
        with pytest.raises(lagrange.LagrangeError, match=says):
            m.fmu(path)
    assert model.read_text() == text
    assert sorted(os.listdir(tmp_path)) == ["dp.fmu", "dp.lag", "folder.fmu", "soft.fmu"]


def test_derive_eliminate_gives_the_clis_minimal_equations():
    import json

    m = lagrange.Model.from_file(example("four_bar"))
    ours = m.derive(eliminate=True).json
    theirs = json.loads(cli("derive", example("four_bar"), "--eliminate", "--format", "json").stdout)
    assert ours == theirs and "minimal" in ours
    chosen = m.derive(independent=["th2"]).json
    assert chosen == json.loads(cli("derive", example("four_bar"), "--independent", "th2", "--format", "json").stdout)
    with pytest.raises(ValueError):
        m.derive(independent=["nope"])


def test_the_chain_example_is_the_clis():
    m = lagrange.Model.chain(3)
    assert m.text == cli("example", "chain", "--links", "3").stdout
    assert len(m.states) == 2 * 4  # the cart and three links
    with pytest.raises(ValueError):
        lagrange.Model.chain(0)


def test_check_given_is_the_clis():
    import json

    m = lagrange.Model.from_file(example("cart_pendulum"))
    hand = os.path.join(EXAMPLES, "lecture_as_printed", "case_a.hand")
    ours = m.check(given=hand)
    out = cli("check", example("cart_pendulum"), "--given", hand, "--format", "json")
    theirs = json.loads(out.stdout)
    assert ours.json == theirs
    # the lecture as printed has slips: the check fails, as the CLI's exit status says
    assert not ours.passed and out.returncode == 1
    assert any(s["status"] == "differs" for s in ours.given["steps"])
    assert m.check().json == json.loads(cli("check", example("cart_pendulum"), "--format", "json").stdout)


def test_a_constraint_that_cannot_start_raises_model_error_at_its_statement():
    # the rod's constraint written twice is redundant: found when the run starts,
    # shown at the statement, as the CLI does (exit 2)
    with open(example("pendulum_cartesian")) as f:
        text = f.read() + "constraint again: x^2 + y^2 = l^2\n"
    m = lagrange.Model.from_str(text, "twice.lag")
    with pytest.raises(lagrange.ModelError) as info:
        m.simulate(1.0)
    e = info.value
    assert e.file == "twice.lag" and e.line == text.count("\n"), (e.line, str(e))
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"twice-{os.getpid()}.lag")
    with open(path, "w") as f:
        f.write(text)
    try:
        out = cli("simulate", path, "--t-end", "1")
        assert out.returncode == 2 and e.report.replace("twice.lag", path) in out.stderr
    finally:
        os.remove(path)


def test_every_command_gives_every_format_the_cli_writes():
    # check, check --given, linearize and equilibria: the same document as the
    # CLI's, in each of its formats (the CLI's stdout is the reference)
    m = lagrange.Model.from_file(example("cart_pendulum_damped"))
    hand = os.path.join(EXAMPLES, "lecture_as_printed", "case_c.hand")
    results = {
        ("check",): m.check(),
        ("check", "--given", hand): m.check(given=hand),
        ("linearize",): m.linearize(),
        ("equilibria",): m.equilibria(),
    }
    for args, ours in results.items():
        for fmt in ["latex", "markdown", "text"]:
            if fmt == "text" and "--given" in args:
                continue  # its underlined diagnostics follow the terminal (colours, width)
            theirs = cli(args[0], example("cart_pendulum_damped"), *args[1:], "--format", fmt).stdout
            assert getattr(ours, fmt) == theirs, (args, fmt)
        assert ours._repr_markdown_() == ours.markdown
        assert ours._repr_latex_().startswith("$$") and ours._repr_latex_().endswith("$$")
        assert str(ours) == ours.text
        assert ours.html.startswith("<h2>")
    assert results[("check",)].text.endswith("all checks passed\n")
    assert "\\documentclass" in results[("linearize",)].latex
    assert results[("linearize",)].markdown.startswith("# Linearization of `cart_pendulum_damped`")
    # the equilibria are still a list of dicts, the report beside
    found = results[("equilibria",)]
    assert isinstance(found, list) and found == found.json["equilibria"]
    assert found.text.startswith("Equilibria of `cart_pendulum_damped` (q̇ = 0, q̈ = 0): ")
    assert f"{len(found)} found" in found.text


def test_the_derivation_has_every_format_too():
    m = lagrange.Model.from_file(example("cart_pendulum"))
    d = m.derive()
    for fmt in ["text", "latex", "markdown"]:
        assert getattr(d, fmt) == cli("derive", example("cart_pendulum"), "--format", fmt).stdout
    assert "<math display=\"block\">" in d.html


def test_every_backend_gives_the_interpreters_numbers():
    m = lagrange.Model.from_file(example("double_pendulum"))
    base = m.simulate(2.0, dt_out=0.1)
    assert base.summary["backend"] == "interpreted"
    for backend in ("jit", "native"):
        run = m.simulate(2.0, dt_out=0.1, backend=backend)
        assert "compiled" in run.summary["backend"], run.summary["backend"]
        for c in base.columns:
            # the same operations in another order of rounding at most
            assert np.allclose(run[c], base[c], rtol=1e-9, atol=1e-12), (backend, c)
    with pytest.raises(ValueError) as info:
        m.simulate(1.0, backend="gpu")
    assert "use interpreter, jit or native" in str(info.value)


def test_ctrl_c_during_a_native_build_stops_it_and_leaves_no_files(tmp_path):
    # a "compiler" that takes a minute: the interrupt must kill it
    slow = tmp_path / "slowcc"
    slow.write_text("#!/bin/sh\nsleep 60\n")
    slow.chmod(0o755)
    work = tmp_path / "tmp"
    work.mkdir()
    script = textwrap.dedent(f"""
        import lagrange
        m = lagrange.Model.from_file({example('double_pendulum')!r})
        print('started', flush=True)
        try:
            m.simulate(1.0, backend='native')
        except KeyboardInterrupt:
            print('interrupted', flush=True)
    """)
    env = dict(os.environ, CC=str(slow), TMPDIR=str(work))
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=env)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    started = time.time()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert "interrupted" in out
    assert time.time() - started < 5
    assert list(work.iterdir()) == [], "the build left files behind"


def test_ctrl_c_stops_a_long_derivation():
    script = textwrap.dedent("""
        import lagrange
        m = lagrange.Model.chain(40)
        print('started', flush=True)
        try:
            m.derive()  # dense Lagrange equations of 40 links: half a minute of symbolic work
            print('finished', flush=True)
        except KeyboardInterrupt:
            print('interrupted', flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(0.5)
    started = time.time()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert "interrupted" in out, out
    assert time.time() - started < 5


def test_a_run_of_too_many_samples_warns_before_it_starts():
    import warnings

    m = lagrange.Model.from_file(example("cart_pendulum"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ResourceWarning) as info:
            m.simulate(1e9, dt_out=1.0)  # 10⁹ rows
    assert "rows" in str(info.value), str(info.value)


def test_equilibria_ranges_and_time_are_the_clis():
    import json

    m = lagrange.Model.from_file(example("cart_pendulum"))
    found = m.equilibria(ranges={"X": (-1, 1)}, starts=32)
    theirs = json.loads(
        cli("equilibria", example("cart_pendulum"), "--range", "X=-1:1", "--starts", "32", "--format", "json").stdout
    )["equilibria"]
    assert found == theirs
    for bad, message in (({"X": (1, -1)}, "LOW must be below HIGH"), ({"Y": (0, 1)}, "`Y` is not a coordinate"),
                         ({"X_dot": (0, 1)}, "is a rate")):
        with pytest.raises(ValueError) as info:
            m.equilibria(ranges=bad)
        assert message in str(info.value), str(info.value)
    lin = m.linearize(about={"X": 0, "theta": 0}, time=2.0)
    theirs = json.loads(cli("linearize", example("cart_pendulum"), "--about", "X=0,theta=0", "--time", "2",
                            "--format", "json").stdout)
    assert lin.json == theirs


def test_samples_that_do_not_fit_in_memory_raise_memory_error():
    # 1 GiB of address space; 10⁸ rows of 5 columns would need 4 GB
    script = textwrap.dedent(f"""
        import resource, warnings
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        import lagrange
        warnings.simplefilter("ignore")
        m = lagrange.Model.from_file({example('cart_pendulum')!r})
        try:
            m.simulate(1e4, dt_out=1e-4)
            print("finished")
        except MemoryError as e:
            print("memory:", e)
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.stdout.startswith("memory: the samples of the run no longer fit in memory at t = "), (out.stdout, out.stderr)


def _page_data(path):
    import json

    html = open(path, encoding="utf-8").read()
    start = html.index('<script type="application/json" id="data">') + len('<script type="application/json" id="data">')
    return json.loads(html[start:html.index("</script>", start)].replace("<\\/", "</"))


def _door_models(tmp_path):
    models = sorted(glob.glob(os.path.join(ROOT, "examples", "*.lag")))
    chain = tmp_path / "chain50.lag"
    chain.write_text(lagrange.Model.chain(50).text)
    return models + [str(chain)]


def test_every_door_gives_the_same_numbers_bit_for_bit(tmp_path):
    """Python, `simulate`, `report` and `sweep` build the system the same way
    (pipeline::system): the same right-hand side and, with the same values, the
    same numbers to the last bit — compared exactly, as the CSV and the page
    print every f64 in its shortest round-trip form."""
    models = _door_models(tmp_path)
    assert len(models) >= 18, models  # every shipped example and the chain
    for path in models:
        name = os.path.basename(path)
        m = lagrange.Model.from_file(path)
        ours = m.simulate(0.5, dt_out=0.05)
        if name == "chain50.lag":
            assert ours.summary["rhs"] == "recursive", ours.summary
        header, rows = read_csv(cli("simulate", path, "--t-end", "0.5", "--dt-out", "0.05").stdout)
        assert ours.columns == header, name
        for i, c in enumerate(header):
            assert np.array_equal(ours[c], rows[:, i]), (name, c)
        page = tmp_path / f"{name}.html"
        cli("report", path, "--t-end", "0.5", "--dt-out", "0.05", "-o", str(page))
        data = _page_data(page)
        assert data["columns"] == header, name
        assert np.array_equal(np.array(data["rows"], dtype=float), rows), name
        # a sweep's runs have their values free; `simulate --set` and Python's
        # set= give them the same way
        param, value = next(iter(m.parameters.items()))
        swept = m.simulate(0.5, dt_out=0.05, set={param: value})
        _, set_rows = read_csv(cli("simulate", path, "--t-end", "0.5", "--dt-out", "0.05",
                                   "--set", f"{param}={value!r}").stdout)
        for i, c in enumerate(header):
            assert np.array_equal(swept[c], set_rows[:, i]), (name, "set", c)
        sweep_header, sweep_rows = read_csv_text(cli("sweep", path, "--grid", f"{param}={value!r}",
                                                     "--t-end", "0.5", "--dt-out", "0.05").stdout)
        assert sweep_rows[0][sweep_header.index("status")] == "ok", (name, sweep_rows)
        for s in m.states:
            got = float(sweep_rows[0][sweep_header.index(f"final_{s}")])
            assert got == swept[s][-1], (name, s, got, swept[s][-1])


def test_max_steps_limits_a_run_as_the_cli_does():
    m = lagrange.Model.from_file(example("cart_pendulum"))
    with pytest.raises(lagrange.SimulationError) as info:
        m.simulate(100.0, max_steps=50)
    assert "stopped after 50 steps" in str(info.value)
    with pytest.raises(ValueError) as info:
        m.simulate(1.0, max_steps=0)
    assert "must be at least 1" in str(info.value)


def test_ros2_at_tight_tolerances_warns_as_the_cli_notes():
    m = lagrange.Model.from_file(example("pendulum_cartesian"))
    with pytest.warns(UserWarning, match="radau5 is the stiff method for tight tolerances"):
        m.simulate(0.05, method="ros2")


def test_set_init_and_grids_take_constant_expressions_as_the_cli_does():
    m = lagrange.Model.from_file(example("block_on_incline"))
    # 5π/36 = 0.4363323129985824 (math.pi)
    a = m.simulate(0.5, set={"alpha": "5*pi/36"}, init={"s_dot": "3/2 + 1/4"})
    b = m.simulate(0.5, set={"alpha": 0.4363323129985824}, init={"s_dot": 1.75})
    assert np.allclose(a["s"], b["s"], rtol=1e-12, atol=0)
    frame = lagrange.sweep(m, {"alpha": ["pi/36", "5*pi/36"]}, t_end=0.5)
    assert list(frame["alpha"]) == pytest.approx([0.08726646259971647, 0.4363323129985824], rel=1e-15)
    with pytest.raises(ValueError) as info:
        m.simulate(0.5, set={"alpha": "5*g/36"})
    assert "set alpha: `5*g/36`: `g` is not a constant (at column 3" in str(info.value), str(info.value)
    with pytest.raises(ValueError) as info:
        lagrange.sweep(m, {"alpha": ["pi/t"]}, t_end=0.5)
    assert "`t` is not a constant (at column 4" in str(info.value), str(info.value)


def test_hamiltons_side_is_the_clis_and_finds_the_heavy_tops_integrals():
    import json

    m = lagrange.Model.from_file(example("heavy_top"))
    d = m.derive(hamiltonian=True, routh=["phi", "psi"])
    theirs = json.loads(
        cli("derive", example("heavy_top"), "--hamiltonian", "--routh", "phi,psi", "--format", "json").stdout
    )
    assert d.json == theirs
    assert [q["name"] for q in d.conserved()] == ["p_phi", "p_psi", "h"]
    assert [q["kind"] for q in m.conserved()] == ["cyclic", "cyclic", "jacobi"]
    assert d.hamiltonian["momenta"][1]["symbol"] == "p_theta"
    assert lagrange.Model.from_file(example("cart_pendulum")).derive().conserved() is None
    with pytest.raises(lagrange.DerivationError):
        m.derive(routh=["theta"])
    with pytest.raises(ValueError):
        m.derive(routh=["nope"])

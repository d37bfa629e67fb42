# %% [markdown]
# # lagrange from Python
# A notebook in percent format (open it in Jupyter with jupytext, VS Code or
# Spyder, or run it as a script from the repository's root:
# `python crates/python/examples/notebook.py`).

# %%
import lagrange

model = lagrange.Model.from_file("examples/cart_pendulum_damped.lag")
model

# %% [markdown]
# The derivation, every step; in a notebook it shows as LaTeX.

# %%
d = model.derive()
print(d.mass_matrix)
print(d.forcing)
M, f = d.to_sympy()  # SymPy matrices, coordinates as dynamicsymbols
M

# %% [markdown]
# A second, independent derivation (Newton–Euler) agrees:

# %%
assert model.check().passed

# %% [markdown]
# Simulate: NumPy arrays per column, or a pandas frame.

# %%
run = model.simulate(10.0, dt_out=0.01, set={"k": 60}, init={"theta": 0.3})
print(run["theta"][:5])
frame = run.to_pandas()
print(frame.describe())

# %% [markdown]
# A sweep over stiffness and damping: one row per run, in parallel on every core.
# Pass `client=dask.distributed.Client(...)` to spread it over a cluster.

# %%
sweep = lagrange.sweep(model, {"k": range(10, 101, 10), "c": [0.0, 0.5, 1.0]}, t_end=10.0,
                       outputs=["max_theta", "energy_error"])
print(sweep.head())

# %% [markdown]
# Code for other tools:

# %%
files = model.codegen("c")
print(sorted(files))

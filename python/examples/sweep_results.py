# %% [markdown]
# # A sweep's results with pandas and matplotlib
#
# Notebook-style (cells marked `# %%`: run it in Jupyter / VS Code cell by
# cell, or as a script). It runs `assets/sweeps/alpha_vs_waves.toml` (nine
# variants of the prototype: braid angle x waves on the body, about a minute
# on two CPU cores) into a folder, unless given the folder of a sweep that
# already ran, then loads its `results.csv` with pandas and plots the
# steady speed against the braid angle, one line per wave count.
#
#     python python/examples/sweep_results.py [RESULTS_FOLDER] [--out speed.png]
#
# Needs pandas and matplotlib (`pip install pandas matplotlib`).

# %%
import argparse
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")  # no display needed; in a notebook drop this line
import matplotlib.pyplot as plt
import pandas as pd

import braidworm

ROOT = pathlib.Path(__file__).resolve().parents[2]
p = argparse.ArgumentParser(description="plot a sweep's results.csv")
p.add_argument("folder", nargs="?", help="a sweep's output folder (default: run alpha_vs_waves)")
p.add_argument("--out", default="sweep_speed.png", help="the figure, PNG")
args, _ = p.parse_known_args()

# %% Run the sweep (skipped when a folder is given; a finished folder is
# resumed, nothing rerun)
if args.folder:
    folder = pathlib.Path(args.folder)
else:
    folder = pathlib.Path(tempfile.gettempdir()) / "braidworm-alpha_vs_waves"
    done = braidworm.sweep(ROOT / "assets" / "sweeps" / "alpha_vs_waves.toml", out=folder, backend="cpu")
    print(f"{done['variants']} variants, {done['ran']} run now, {done['failed']} failed -> {folder}")

# %% Load results.csv: one row per variant, the swept keys first, then the
# summary's figures (units in the column names)
results = pd.read_csv(folder / "results.csv")
print(results[["id", "alpha_deg", "waves", "speed_m_per_s", "slip_ratio", "cost_of_transport"]])

# %% Speed against the braid angle, one line per wave count
fig, ax = plt.subplots(figsize=(6, 4))
for waves, group in results.groupby("waves"):
    group = group.sort_values("alpha_deg")
    ax.plot(group["alpha_deg"], 1000 * group["speed_m_per_s"], marker="o", label=f"{waves:g} waves")
ax.set_xlabel("braid angle alpha (deg)")
ax.set_ylabel("steady speed (mm/s)")
ax.set_title(f"{results['id'].count()} variants of {folder.name}")
ax.grid(True, alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")

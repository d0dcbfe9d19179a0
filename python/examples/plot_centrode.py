"""The knee four-bar's fixed centrode (in the thigh) and moving centrode (in the shank's frame)
drawn with matplotlib; writes knee_centrodes.png.

    python python/examples/plot_centrode.py    # needs matplotlib
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import centrode  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
problem = centrode.Problem.from_toml(
    (ROOT / "problems" / "knee_fourbar.toml")
    .read_text()
    .replace(
        'icr = [["shank", "thigh"]]',
        'icr = [["shank", "thigh"], { body = "shank", relative_to = "thigh", frame = "shank" }]',
    ),
    ROOT / "problems" / "knee_fourbar.toml",
)
a = problem.analyze()
fixed, moving = a["centres"][:, 0], a["centres"][:, 1]
x0 = problem.mechanism().initial_coordinates()
fig, ax = plt.subplots(figsize=(9, 6))
ax.plot(fixed[:, 0], fixed[:, 1], color="tab:red", label="fixed centrode (thigh)")
ax.plot(moving[:, 0], moving[:, 1], "--", color="tab:purple", label="moving centrode (shank frame)")
ax.plot(x0[:, 0], x0[:, 1], "ko", label="initial joints")
ax.set_xlabel("x (mm)")
ax.set_ylabel("y (mm)")
ax.set_aspect("equal")
ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
flexion = -a["phi_deg"]  # phi = -flexion
ax.set_title(f"{problem.title}\nflexion {flexion.min() + 0.0:.0f} to {flexion.max():.0f} deg")
fig.tight_layout()
fig.savefig("knee_centrodes.png", dpi=120)
print("wrote knee_centrodes.png")

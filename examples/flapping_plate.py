"""A flapping plate built in NumPy and analysed with wingbeat.

    pip install ./python        # once, from the repository root
    python examples/flapping_plate.py

The plate is 6 cm by 14 cm, 2 cm from the flapping axis, flapping +-60 deg at
12 Hz while pitching 10 +- 20 deg, in a 4.36 m/s stream (body frame). Plots
the vertical force by term if matplotlib is installed.
"""

import numpy as np

import wingbeat

frames, period = 42, 0.083
nc, ns = 4, 8
x = np.linspace(-0.045, 0.015, nc + 1)  # chord, leading edge forward (+x)
z = np.linspace(0.02, 0.16, ns + 1)  # span, along +z (the right wing)
X, Z = np.meshgrid(x, z)
rest = np.stack([X.ravel(), np.zeros(X.size), Z.ravel()], axis=1)
# Quads wound so their right-hand normals point up (dorsal).
faces = [[j * (nc + 1) + i, (j + 1) * (nc + 1) + i, (j + 1) * (nc + 1) + i + 1, j * (nc + 1) + i + 1] for j in range(ns) for i in range(nc)]

positions = np.empty((frames, rest.shape[0], 3))
for k in range(frames):
    w = 2 * np.pi * k / frames
    phi = np.radians(60) * np.cos(w)  # elevation: top of the upstroke at k = 0
    eta = np.radians(10) - np.radians(20) * np.sin(w)  # pitch, nose up positive
    px = rest[:, 0] * np.cos(eta)
    py = rest[:, 0] * np.sin(eta)
    positions[k] = np.stack([px, py * np.cos(phi) + rest[:, 2] * np.sin(phi), -py * np.sin(phi) + rest[:, 2] * np.cos(phi)], axis=1)

r = wingbeat.analyze(positions, faces, period / frames, flight_velocity=(4.36, 0.0, 0.0), mass=0.043)
print(f"vertical impulse of one wing: {r.impulse_one_wing_n_s[1]:.4e} N s")
print(f"lift ratio (43 g bird, two wings): {r.lift_ratio:.3f}")
print("shares of the vertical impulse (lift, drag, added mass, rotational):", [f"{s:.1%}" for s in r.vertical_shares])

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    t = r.time_s * 1e3
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, f in [("lift", r.lift_n), ("drag", r.drag_n), ("added mass", r.added_mass_n), ("rotational", r.rotational_n)]:
        ax.plot(t, f[:, 1], label=name)
    ax.plot(t, r.total_n[:, 1], "k", lw=2.5, label="total")
    ax.fill_between(t, *ax.get_ylim(), where=r.downstroke, color="0.9", zorder=0, label="downstroke")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("vertical force, one wing (N)")
    ax.legend()
    fig.tight_layout()
    fig.savefig("flapping_plate.png", dpi=120)
    print("wrote flapping_plate.png")

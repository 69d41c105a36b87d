"""The thesis model (Eqs. 5.28-5.31, square elements, all four terms; or
with the thin-plate unsteady terms) written in NumPy, independently of
wingbeat's Rust kernel, following `docs/src/physics.md` term by term.

Two uses:
- a cross-check: `python/tests/test_numpy_model.py` compares its per-frame
  forces with `wingbeat.analyze`;
- a yardstick for speed: `python python/bench/numpy_model.py` times it and
  `wingbeat.analyze` on the same synthetic wing in the same minute, so that
  the ratio of the two does not depend on how fast the (shared) machine
  happens to be at that hour.

Only what the comparison needs: quads (triangles as quads that repeat a
corner), a periodic clip, the thesis curves. SI units; x forward, y up,
z side; right-hand normals dorsal.
"""

import time

import numpy as np

REST_SPEED = 1e-9  # m/s: below this a face is at rest and makes no force
TERMS = ("lift", "drag", "added_mass", "rotational")


def _norm(x, y, z):
    return np.sqrt(x * x + y * y + z * z)


def _unit(x, y, z):
    """Normalised (x, y, z), zero where the length is zero."""
    n = _norm(x, y, z)
    inv = np.divide(1.0, n, out=np.zeros_like(n), where=n > 0.0)
    return x * inv, y * inv, z * inv


def _geometry(p):
    """Area (m^2), unit dorsal normal and centroid (m) of each quad, from
    its corners `p[corner][axis]`.

    Area vector `a = 1/2 (p2 - p0) x (p3 - p1)` (Newell's sum for a quad).
    The centroid is the mean of the quad's two triangulations' centroids
    (across p0 p2: triangles p0 p1 p2 and p0 p2 p3; across p1 p3: p1 p2 p3
    and p1 p3 p0), each triangle weighted by its area vector projected on
    `a`: a planar quad gets its area-weighted centroid, and a non-planar one
    a centroid that no rotation or reversal of its corners changes."""
    (x0, y0, z0), (x1, y1, z1), (x2, y2, z2), (x3, y3, z3) = p
    ex, ey, ez = x2 - x0, y2 - y0, z2 - z0
    fx, fy, fz = x3 - x1, y3 - y1, z3 - z1
    ax = 0.5 * (ey * fz - ez * fy)
    ay = 0.5 * (ez * fx - ex * fz)
    az = 0.5 * (ex * fy - ey * fx)
    area = _norm(ax, ay, az)
    inv = np.divide(1.0, area, out=np.zeros_like(area), where=area > 0.0)
    n = (ax * inv, ay * inv, az * inv)

    def weight(i, j, k):
        # (pj - pi) x (pk - pi), dotted with the quad's area vector.
        (xi, yi, zi), (xj, yj, zj), (xk, yk, zk) = p[i], p[j], p[k]
        ux, uy, uz = xj - xi, yj - yi, zj - zi
        vx, vy, vz = xk - xi, yk - yi, zk - zi
        return (uy * vz - uz * vy) * ax + (uz * vx - ux * vz) * ay + (ux * vy - uy * vx) * az

    def across(t1, t2):
        # The weighted mean of two triangles' centroids (corner mean where
        # the weights vanish: a degenerate quad, which gets no force).
        w1, w2 = weight(*t1), weight(*t2)
        w = w1 + w2
        ok = w != 0.0
        out = []
        for axis in range(3):
            s1 = sum(p[i][axis] for i in t1) / 3.0
            s2 = sum(p[i][axis] for i in t2) / 3.0
            mean = sum(p[i][axis] for i in range(4)) / 4.0
            safe = np.where(ok, w, 1.0)
            out.append(np.where(ok, (s1 * w1 + s2 * w2) / safe, mean))
        return out

    c02 = across((0, 1, 2), (0, 2, 3))
    c13 = across((1, 2, 3), (1, 3, 0))
    c = tuple(0.5 * (a + b) for a, b in zip(c02, c13))
    return area, n, c


def forces(positions, faces, dt, flight_velocity=(0.0, 0.0, 0.0), rho=1.225, lift_max=1.64, drag_half_max=1.5, tile=(2048, 16), thin_plate=None):
    """Per-frame totals (N) of the four terms over every face of one wing.

    thin_plate: None for the thesis's unsteady terms (Eqs. 5.30-5.31), or
    the pitch axis x0 (chords from the leading edge) for physics.md's
    thin-plate added mass and rotational lift, both along the normal.

    positions: (frames, vertices, 3) float64, metres; faces: (n, 4) vertex
    indices; dt: frame interval (s); a periodic clip (differences wrap).
    tile: (faces, frames) computed together; arrays of some 40,000 values
    (2,048 faces by 16 frames and the 4 either side that the differences
    need) keep NumPy's temporaries in the processor's second-level cache,
    which made this three times as fast as whole frames at a time.
    Returns {term: (frames, 3) array}."""
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.intp)
    nfr, nv = pos.shape[0], pos.shape[1]
    if nfr < 3:
        raise ValueError("at least three frames are needed")
    flat = pos.reshape(-1)
    vx, vy, vz = (float(v) for v in flight_velocity)
    out = {t: np.zeros((nfr, 3)) for t in TERMS}
    h = 0.5 / dt
    k_am = -0.25 * np.pi * rho
    k_rot = 0.5 * np.pi * rho
    chunk, block = tile
    for f0 in range(0, faces.shape[0], chunk):
        # Offsets of each corner's coordinates within a frame.
        fc = faces[f0:f0 + chunk]
        within = [[3 * fc[:, j] + i for i in range(3)] for j in range(4)]
        for a in range(0, nfr, block):
            b = min(a + block, nfr)
            # Geometry of frames a-2 .. b+1 (wrapped): local index j is frame a-2+j.
            start = (np.arange(a - 2, b + 2) % nfr)[:, None] * (3 * nv)
            corners = [[np.take(flat, start + w) for w in cj] for cj in within]
            area, n, c = _geometry(corners)
            _terms(out, a, b, area, n, c, h, (vx, vy, vz), rho, lift_max, drag_half_max, k_am, k_rot, thin_plate)
    return out


def _terms(out, a, b, area, n, c, h, v, rho, lift_max, drag_half_max, k_am, k_rot, thin_plate):
    """Adds the four terms of frames a .. b-1 to `out`, from the geometry of
    frames a-2 .. b+1 (area, unit normal, centroid: arrays (frames, faces))."""
    # U (m/s, relative to the air) at local 1 .. nb+2, i.e. frames a-1 .. b.
    u = [(ci[2:] - ci[:-2]) * h + vi for ci, vi in zip(c, v)]
    nm = [ni[1:-1] for ni in n]
    speed = _norm(*u)
    moving = speed > REST_SPEED
    inv_speed = np.divide(1.0, speed, out=np.zeros_like(speed), where=moving)
    xv = [ui * inv_speed for ui in u]
    d = nm[0] * xv[0] + nm[1] * xv[1] + nm[2] * xv[2]
    sin_a = np.clip(-d, -1.0, 1.0)
    alpha = np.arcsin(sin_a)
    # Frames a .. b-1 are local 1 .. nb of the U series (centre slice).
    m = slice(1, -1)
    accel = _norm(*((ui[2:] - ui[:-2]) * h for ui in u))
    alpha_dot = (alpha[2:] - alpha[:-2]) * h
    nk = [ni[m] for ni in nm]
    xk = [xi[m] for xi in xv]
    dk = d[m]
    sk = sin_a[m]
    ck = np.sqrt(np.maximum(1.0 - sk * sk, 0.0))
    # Zero at rest: with it (and x_v, sin a, x_BE and z_BE, all zero there)
    # every term of a face at rest is zero.
    sp = np.where(moving[m], speed[m], 0.0)
    ak = area[2:-2]
    q = 0.5 * rho * sp * sp * ak
    yv = _unit(*(nk[i] - dk * xk[i] for i in range(3)))
    xbe = _unit(*(xk[i] - dk * nk[i] for i in range(3)))
    zbe = _unit(xk[1] * nk[2] - xk[2] * nk[1], xk[2] * nk[0] - xk[0] * nk[2], xk[0] * nk[1] - xk[1] * nk[0])
    # omega_BE (rad/s) from the normals a frame either side.
    na = [ni[:-2] for ni in nm]
    nb = [ni[2:] for ni in nm]
    omega = ((na[1] * nb[2] - na[2] * nb[1]) * zbe[0] + (na[2] * nb[0] - na[0] * nb[2]) * zbe[1] + (na[0] * nb[1] - na[1] * nb[0]) * zbe[2]) * h
    a15 = ak * np.sqrt(ak)
    s_lift = (2.0 * lift_max) * sk * ck * q  # sin 2a = 2 sin a cos a
    s_drag = (-2.0 * drag_half_max) * sk * sk * q  # 1 - cos 2a = 2 sin^2 a
    if thin_plate is None:
        # Eq. 5.30: along the chord from |dU/dt|, and along the normal from
        # the plate's rotation; Eq. 5.31: along the lift direction.
        s_am_chord = k_am * a15 * accel * ck
        s_am_norm = -k_am * a15 * omega * sp * ck
        s_rot = k_rot * sp * alpha_dot * a15
        rot_dir = yv
    else:
        # -(pi/4) rho c^2 l d(U.n)/dt n and pi (3/4 - x0) rho |U| c^2 l alpha_dot n.
        un = u[0] * nm[0] + u[1] * nm[1] + u[2] * nm[2]
        s_am_chord = np.zeros_like(a15)
        s_am_norm = k_am * a15 * (un[2:] - un[:-2]) * h
        s_rot = np.pi * (0.75 - thin_plate) * rho * sp * alpha_dot * a15
        rot_dir = nk
    for i in range(3):
        out["lift"][a:b, i] += (s_lift * yv[i]).sum(axis=1)
        out["drag"][a:b, i] += (s_drag * xk[i]).sum(axis=1)
        out["added_mass"][a:b, i] += (s_am_chord * xbe[i] + s_am_norm * nk[i]).sum(axis=1)
        out["rotational"][a:b, i] += (s_rot * rot_dir[i]).sum(axis=1)


def flapping_plate(nc, ns, frames, period=0.083):
    """A rectangular plate (6 cm chord, 2-16 cm from the shoulder) flapping
    +-60 deg and pitching 10 +- 20 deg over one period, in the body frame:
    positions (frames, vertices, 3), quads (nc ns, 4), dt."""
    x = np.linspace(-0.045, 0.015, nc + 1)
    z = np.linspace(0.02, 0.16, ns + 1)
    X, Z = np.meshgrid(x, z)
    rx, rz = X.ravel(), Z.ravel()
    j, i = np.divmod(np.arange(nc * ns), nc)
    v = j * (nc + 1) + i
    faces = np.stack([v, v + nc + 1, v + nc + 2, v + 1], axis=1)
    w = 2.0 * np.pi * np.arange(frames) / frames
    phi = np.radians(60.0) * np.cos(w)
    eta = np.radians(10.0) - np.radians(20.0) * np.sin(w)
    pos = np.empty((frames, rx.size, 3))
    px = np.outer(np.cos(eta), rx)
    py = np.outer(np.sin(eta), rx)
    pos[:, :, 0] = px
    pos[:, :, 1] = py * np.cos(phi)[:, None] + rz[None, :] * np.sin(phi)[:, None]
    pos[:, :, 2] = -py * np.sin(phi)[:, None] + rz[None, :] * np.cos(phi)[:, None]
    return pos, faces, period / frames


def _best(f, repeat):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    import argparse

    import wingbeat

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--chordwise", type=int, default=100)
    p.add_argument("--spanwise", type=int, default=200)
    p.add_argument("--frames", type=int, default=400)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--tile", type=int, nargs=2, default=(2048, 16), metavar=("FACES", "FRAMES"), help="NumPy's tile")
    a = p.parse_args()
    pos, faces, dt = flapping_plate(a.chordwise, a.spanwise, a.frames)
    ff = faces.shape[0] * a.frames
    v = (4.36, 0.0, 0.0)
    t_np = _best(lambda: forces(pos, faces, dt, v, tile=tuple(a.tile)), a.repeat)
    t_wb = _best(lambda: wingbeat.analyze(pos, faces, dt, flight_velocity=v), a.repeat)
    print(f"{faces.shape[0]} faces x {a.frames} frames, thesis preset, square elements, best of {a.repeat}")
    print(f"NumPy (one thread):       {t_np:8.3f} s  {ff / t_np / 1e6:7.2f} M face-frames/s")
    print(f"wingbeat.analyze:         {t_wb:8.3f} s  {ff / t_wb / 1e6:7.2f} M face-frames/s")
    print(f"ratio: {t_np / t_wb:.1f}")


if __name__ == "__main__":
    main()

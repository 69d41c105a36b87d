"""The synthetic flapping wing that scripts/blender/export_fixtures.py and
scripts/usd/make_fixtures.py both build, so that Blender's files and Pixar
USD library's files hold one wing and one motion (the tests compare their
forces).

Laid out as Blender lays out a scene (z up, the bird facing -y, its right
wing at -x; metres): a flat plate 6 cm in chord (y from -0.03 at the
leading edge to +0.03) and 14 cm in span (x from -0.02 to -0.16), 4 x 8
quads, its dorsal normal +z, hinged at a shoulder (x = -0.02) and a wrist
(x = -0.09). The wingbeat is 40 frames at 480 frames/s.
"""

import math

FPS = 480
FRAMES = 40
CHORD, ROOT, TIP = 0.06, 0.02, 0.16
NC, NS = 4, 8
WRIST_X = -0.09


def plate():
    """The plate's vertices (x, y, z) and quads (vertex numbers)."""
    verts = []
    for j in range(NS + 1):
        x = -ROOT - (TIP - ROOT) * j / NS
        for i in range(NC + 1):
            verts.append((x, -CHORD / 2 + CHORD * i / NC, 0.0))

    def vid(i, j):
        return j * (NC + 1) + i

    # Counter-clockwise seen from +z (the dorsal side): chord (i) runs to
    # +y and span (j) to -x, and +y then -x turns left.
    faces = [
        [vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)]
        for j in range(NS)
        for i in range(NC)
    ]
    return verts, faces


def angles(k):
    """At frame k (from 0): the shoulder's flap about the body's long axis
    (60 deg cos w, positive lifting the tip), its nose-up pitch of the wing
    (10 - 20 sin w deg) and the wrist's further flap (20 deg cos(w - 0.5)),
    in radians."""
    w = 2 * math.pi * k / FRAMES
    phi = math.radians(60) * math.cos(w)
    eta = math.radians(10 - 20 * math.sin(w))
    psi = math.radians(20) * math.cos(w - 0.5)
    return phi, eta, psi

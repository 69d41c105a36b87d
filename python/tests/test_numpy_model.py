"""wingbeat's forces against the thesis model written again in NumPy
(python/bench/numpy_model.py), from physics.md, term by term: an
independent implementation that shares no code with the Rust kernel."""

import pathlib
import sys

import numpy as np
import pytest

import wingbeat

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "bench"))
import numpy_model  # noqa: E402

V = (4.36, 0.0, 0.0)


def assert_terms_agree(r, ref):
    for t in numpy_model.TERMS:
        ours = getattr(r, f"{t}_n")
        scale = np.abs(ref[t]).max()
        assert scale > 1e-6, f"{t}: the case must exercise the term"
        np.testing.assert_allclose(ours, ref[t], rtol=0, atol=1e-10 * scale, err_msg=t)


def test_the_example_wing_agrees():
    pos, faces, dt = wingbeat.load_mesh(str(ROOT / "examples" / "flapping_wing"), fps=500)
    r = wingbeat.analyze(pos, faces, dt, flight_velocity=V)
    assert_terms_agree(r, numpy_model.forces(pos, np.array(faces), dt, V, tile=(5, 7)))


def test_a_warped_plate_with_triangles_agrees():
    # Non-planar quads (each vertex pushed off the plate by up to 2 mm),
    # and every third quad cut into two triangles, given to NumPy as quads
    # that repeat a corner.
    pos, quads, dt = numpy_model.flapping_plate(6, 9, 36)
    pos = pos + np.random.default_rng(7).uniform(-2e-3, 2e-3, pos.shape[1:])[None]
    faces, padded = [], []
    for k, (a, b, c, d) in enumerate(quads.tolist()):
        if k % 3 == 0:
            faces += [[a, b, c], [a, c, d]]
            padded += [[a, b, c, c], [a, c, d, d]]
        else:
            faces.append([a, b, c, d])
            padded.append([a, b, c, d])
    r = wingbeat.analyze(pos, faces, dt, flight_velocity=V, rho=1.1, coefficients={"A": 1.2, "B": 1.9})
    ref = numpy_model.forces(pos, np.array(padded), dt, V, rho=1.1, lift_max=1.2, drag_half_max=1.9, tile=(8, 5))
    assert_terms_agree(r, ref)


def test_the_thin_plate_terms_agree():
    # The other preset's added mass and rotational lift, both along the
    # normal, with a pitch axis other than the quarter chord.
    pos, faces, dt = numpy_model.flapping_plate(5, 8, 32)
    pos = pos + np.random.default_rng(3).uniform(-1e-3, 1e-3, pos.shape[1:])[None]
    r = wingbeat.analyze(pos, faces, dt, flight_velocity=V, model="thin-plate", pitch_axis=0.4)
    assert_terms_agree(r, numpy_model.forces(pos, faces, dt, V, thin_plate=0.4, tile=(9, 4)))
    # And they are not the thesis's.
    thesis = numpy_model.forces(pos, faces, dt, V)
    assert np.abs(thesis["added_mass"] - r.added_mass_n).max() > 1e-3 * np.abs(r.added_mass_n).max()


def test_the_tiles_do_not_change_the_answer():
    pos, faces, dt = numpy_model.flapping_plate(5, 7, 23)
    a = numpy_model.forces(pos, faces, dt, V, tile=(4, 3))
    b = numpy_model.forces(pos, faces, dt, V, tile=(1000, 100))
    for t in numpy_model.TERMS:
        np.testing.assert_allclose(a[t], b[t], rtol=0, atol=1e-15, err_msg=t)


def test_a_hovering_plate_agrees():
    # No flight speed: the flow comes from the flapping alone, from ahead on
    # the downstroke and from behind on the upstroke.
    pos, faces, dt = numpy_model.flapping_plate(4, 6, 30)
    r = wingbeat.analyze(pos, faces.tolist(), dt)
    assert_terms_agree(r, numpy_model.forces(pos, faces, dt))


def test_too_few_frames_is_refused():
    pos, faces, dt = numpy_model.flapping_plate(2, 2, 3)
    with pytest.raises(ValueError, match="three frames"):
        numpy_model.forces(pos[:2], faces, dt)

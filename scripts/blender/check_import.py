"""Imports a `wing.glb` that wingbeat wrote into Blender and checks that
Blender plays back the mesh wingbeat analysed.

    wingbeat analyze ... --export-glb --export-mesh --out OUT
    blender -b --factory-startup --python scripts/blender/check_import.py -- OUT FPS

FPS is the analysis's frame rate (frames / period_s in its summary; it
need not be a whole number, though Blender's scene rate must be). Blender's glTF importer places keys by
the scene's frame rate, so the scene is set to FPS before the import;
frame k of the analysis is then Blender's frame k (from 0). Every vertex
of `OUT/mesh/*.obj` (wingbeat's axes) must be within 1e-6 m of a vertex of
the imported mesh at the same frame, mapped from Blender's axes (z up,
facing -y) to wingbeat's. Prints the worst distance; exits 1 beyond it.
"""

import glob
import os
import sys

import numpy

# Blender 3.4's importer uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402


def obj_vertices(path):
    """The vertices the OBJ's faces use (the export keeps the source's
    numbering, so a wing picked from a bird leaves the rest unused)."""
    v, used = [], set()
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                v.append(tuple(float(x) for x in line.split()[1:4]))
            elif line.startswith("f "):
                used.update(int(t.split("/")[0]) - 1 for t in line.split()[1:])
    return [v[i] for i in sorted(used)]


def main():
    out, fps = sys.argv[sys.argv.index("--") + 1 :][:2]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    # Blender's importer places a key at time t on frame t x the scene's
    # whole-number rate (it leaves fps_base out), so for a rate such as the
    # built-in bird's 506.02 frame k of the analysis lands a little off
    # Blender's frame k; it is looked at where it landed.
    scene.render.fps = max(1, round(float(fps)))
    landed = scene.render.fps / float(fps)
    bpy.ops.import_scene.gltf(filepath=os.path.join(out, "wing.glb"))
    ob = next(o for o in scene.objects if o.type == "MESH")
    worst = 0.0
    frames = sorted(glob.glob(os.path.join(out, "mesh", "*.obj")))
    for k, path in enumerate(frames):
        f = k * landed
        scene.frame_set(int(f), subframe=f - int(f))
        ev = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
        m = ev.to_mesh()
        theirs = numpy.array([tuple(ev.matrix_world @ v.co) for v in m.vertices])
        ev.to_mesh_clear()
        # Blender (x, y, z) -> wingbeat (-y, z, -x).
        theirs = numpy.stack([-theirs[:, 1], theirs[:, 2], -theirs[:, 0]], axis=1)
        for p in obj_vertices(path):
            d = numpy.sqrt(((theirs - numpy.array(p)) ** 2).sum(axis=1)).min()
            worst = max(worst, float(d))
    print(f"{len(frames)} frames compared; worst distance {worst:.3e} m")
    sys.exit(0 if frames and worst < 1e-6 else 1)


main()

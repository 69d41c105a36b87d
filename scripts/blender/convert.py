"""Turns an animated file wingbeat does not read (FBX, Collada, and Alembic
or USD where the Blender build has them) into OBJ frames it does, through
Blender's own importer:

    blender -b --factory-startup --python scripts/blender/convert.py -- INPUT OUT_DIR [FPS]

Blender imports INPUT, plays the animation over the frame range its actions
cover, and writes every mesh object as it evaluates it (armature, shape
keys, modifiers, object motion) in world space, one OBJ file per frame in
OUT_DIR, each object an `o` group named after it. The frames are one
period without a repeated last frame only if the file's animation is
keyed that way.

It prints the `wingbeat analyze` command for them: at the file's frame rate
(or FPS), in Blender's axes (`--up z --forward=-y`, since the importers
turn every file into Blender's z-up scene).
"""

import os
import sys

import bpy

IMPORTERS = {
    ".fbx": lambda p: bpy.ops.import_scene.fbx(filepath=p),
    ".dae": lambda p: bpy.ops.wm.collada_import(filepath=p),
    ".abc": lambda p: bpy.ops.wm.alembic_import(filepath=p, as_background_job=False),
    ".usd": lambda p: bpy.ops.wm.usd_import(filepath=p),
    ".usda": lambda p: bpy.ops.wm.usd_import(filepath=p),
    ".usdc": lambda p: bpy.ops.wm.usd_import(filepath=p),
}


def frame_range():
    """The frames the imported actions cover, as whole frames."""
    lo, hi = None, None
    for action in bpy.data.actions:
        a, b = action.frame_range
        lo = a if lo is None else min(lo, a)
        hi = b if hi is None else max(hi, b)
    if lo is None:
        raise SystemExit("convert.py: the file has no animation (no actions after import)")
    return round(lo), round(hi)


def main():
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if len(args) not in (2, 3):
        raise SystemExit("usage: blender -b --python convert.py -- INPUT OUT_DIR [FPS]")
    src, out = args[0], args[1]
    ext = os.path.splitext(src)[1].lower()
    if ext not in IMPORTERS:
        raise SystemExit(f"convert.py: {src}: no importer for {ext} files here (" + ", ".join(IMPORTERS) + ")")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        IMPORTERS[ext](src)
    except (RuntimeError, AttributeError) as e:
        raise SystemExit(f"convert.py: {src}: Blender could not import it: {e}")
    scene = bpy.context.scene
    fps = float(args[2]) if len(args) == 3 else scene.render.fps / scene.render.fps_base
    first, last = frame_range()
    meshes = [o for o in scene.objects if o.type == "MESH"]
    if not meshes:
        raise SystemExit(f"convert.py: {src} holds no mesh")
    os.makedirs(out, exist_ok=True)
    topology = None
    for n, f in enumerate(range(first, last + 1)):
        scene.frame_set(f)
        dg = bpy.context.evaluated_depsgraph_get()
        lines, faces, base = [f"# {os.path.basename(src)}, frame {f}"], [], 0
        for ob in meshes:
            ev = ob.evaluated_get(dg)
            mesh = ev.to_mesh()
            world = ev.matrix_world
            faces.append(f"o {ob.name}")
            for v in mesh.vertices:
                x, y, z = world @ v.co
                lines.append(f"v {x:.9g} {y:.9g} {z:.9g}")
            for p in mesh.polygons:
                faces.append("f " + " ".join(str(base + i + 1) for i in p.vertices))
            base += len(mesh.vertices)
            ev.to_mesh_clear()
        if topology is None:
            topology = faces
        elif faces != topology:
            raise SystemExit(f"convert.py: the meshes' polygons change at frame {f}; wingbeat needs fixed topology")
        with open(os.path.join(out, f"frame_{n:04d}.obj"), "w") as o:
            o.write("\n".join(lines + faces) + "\n")
    names = ", ".join(o.name for o in meshes)
    print(f"convert.py: wrote frames {first} to {last} of the mesh objects {names} to {out}")
    print(f"wingbeat analyze {out} --fps {fps:g} --up z --forward=-y" + (" --groups NAME (one of them)" if len(meshes) > 1 else ""))


main()

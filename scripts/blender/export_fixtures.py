"""Builds a small flapping bird in Blender and exports it the ways the
README's "From Blender" section describes, so that wingbeat's readers are
tested on files Blender itself wrote.

    blender -b --factory-startup --python scripts/blender/export_fixtures.py -- OUT_DIR [--fbx FILE]

(Debian's `blender` package, 3.4, has every exporter used here but USD.)

The scene, in Blender's axes (z up, the bird's front at -y, so its right
wing at -x), metres:
- `RightWing`: a flat plate 6 cm in chord (y from -0.03 at the leading edge
  to +0.03) and 14 cm in span (x from -0.02 to -0.16), 4 x 8 quads, its
  dorsal normal +z at rest;
- `Body`: a small box at the origin, so that exports hold more than the wing;
- `Armature`: a shoulder bone (x -0.02 to -0.09) and a wrist bone (-0.09 to
  -0.16) that the wing is skinned to; the wrist row of vertices is weighted
  half to each.

(The plate and its joint angles come from `scripts/flapping_wing.py`,
shared by the Blender and the USD scripts.)
The wingbeat is 40 frames at 480 frames/s (frames 1 to 40, one period, no
repeated frame): the shoulder flaps about the body's long axis by
60 deg cos(w) (positive lifts the tip) and pitches the wing nose up by
10 - 20 sin(w) deg; the wrist flaps a further 20 deg cos(w - 0.5).

It writes to OUT_DIR (and with `--fbx FILE`, the scene as Blender's FBX
export writes it, to FILE, which is not a fixture):
- `truth.json`: the wing's vertices at every frame, in Blender's world axes,
  from Blender's own evaluation of the deformed mesh (not from an exporter);
- `obj/`: File > Export > Wavefront OBJ with Animation ticked (both
  objects, its other options as they come: axes, normals, UVs, a material
  file per frame);
- `wing.obj`: the wing alone at rest, as the point caches' `--base`;
- `bird.glb`: glTF binary with the armature as a skin (default options);
- `wing.mdd`: the MDD export of the wing, as File > Export gives it: its
  frames-per-second setting starts at the scene's rate but stops at 120, so
  its frame times are k / 120 s, not k / 480 s;
- `wing_rest.mdd`: the same with its Rest Frame option, which writes the
  first frame twice;
- `wing.pc2`: the Pointcache export of the wing, with Export into Worldspace
  (and its default Convert to Y-up).

Then a second scene, the same plate with no armature: its object flaps and
pitches by its own keyframed rotation about the root, and a shape key
(`Bend`, the tip raised 5 mm) goes from 0 to 1 and back once a wingbeat.
Blender's glTF export writes the object's action and the shape keys'
action as two animations:
- `shape_keys.glb`: that export, default options;
- `shape_keys_truth.json`: the wing's vertices, as Blender evaluated them.
"""

import json
import math
import os
import sys

import addon_utils
import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from flapping_wing import FPS, FRAMES, ROOT, TIP, WRIST_X, angles, plate  # noqa: E402


def arguments():
    """OUT_DIR, and the FBX file to write too (or None)."""
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if len(args) not in (1, 3) or (len(args) == 3 and args[1] != "--fbx"):
        raise SystemExit("usage: blender -b --python export_fixtures.py -- OUT_DIR [--fbx FILE]")
    os.makedirs(os.path.join(args[0], "obj"), exist_ok=True)
    return args[0], args[2] if len(args) == 3 else None


def clear_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    scene.render.fps_base = 1.0
    scene.frame_start = 1
    scene.frame_end = FRAMES
    return scene


def wing_mesh():
    verts, faces = plate()
    mesh = bpy.data.meshes.new("RightWing")
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    for p in mesh.polygons:
        assert p.normal.z > 0.99, "the wing's faces must face +z at rest"
    return bpy.data.objects.new("RightWing", mesh)


def body():
    bpy.ops.mesh.primitive_cube_add(size=0.03, location=(0.0, 0.0, 0.0))
    ob = bpy.context.active_object
    ob.name = "Body"
    ob.data.name = "Body"
    return ob


def armature(scene):
    data = bpy.data.armatures.new("Armature")
    arm = bpy.data.objects.new("Armature", data)
    scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    shoulder = data.edit_bones.new("Shoulder")
    shoulder.head = (-ROOT, 0.0, 0.0)
    shoulder.tail = (WRIST_X, 0.0, 0.0)
    wrist = data.edit_bones.new("Wrist")
    wrist.head = (WRIST_X, 0.0, 0.0)
    wrist.tail = (-TIP, 0.0, 0.0)
    wrist.parent = shoulder
    wrist.use_connect = True
    bpy.ops.object.mode_set(mode="OBJECT")
    return arm


def skin(wing, arm):
    wing.parent = arm
    mod = wing.modifiers.new("Armature", "ARMATURE")
    mod.object = arm
    gs = wing.vertex_groups.new(name="Shoulder")
    gw = wing.vertex_groups.new(name="Wrist")
    for v in wing.data.vertices:
        x = v.co.x
        if abs(x - WRIST_X) < 1e-9:
            gs.add([v.index], 0.5, "REPLACE")
            gw.add([v.index], 0.5, "REPLACE")
        elif x > WRIST_X:
            gs.add([v.index], 1.0, "REPLACE")
        else:
            gw.add([v.index], 1.0, "REPLACE")


def shape_key_scene(out):
    scene = clear_scene()
    wing = wing_mesh()
    scene.collection.objects.link(wing)
    # The object's origin at the root, so that its rotation turns the wing
    # about the root.
    wing.data.transform(Matrix.Translation((ROOT, 0.0, 0.0)))
    wing.location = (-ROOT, 0.0, 0.0)
    wing.shape_key_add(name="Basis")
    bend = wing.shape_key_add(name="Bend")
    for v in bend.data:
        s = -v.co.x / (TIP - ROOT)
        v.co.z += 0.005 * s * s
    wing.rotation_mode = "QUATERNION"
    for k in range(FRAMES):
        w = 2 * math.pi * k / FRAMES
        phi, eta, _ = angles(k)
        rot = Matrix.Rotation(phi, 3, "Y") @ Matrix.Rotation(-eta, 3, "X")
        wing.rotation_quaternion = rot.to_quaternion()
        wing.keyframe_insert("rotation_quaternion", frame=k + 1)
        bend.value = 0.5 - 0.5 * math.cos(w)
        bend.keyframe_insert("value", frame=k + 1)
    with open(os.path.join(out, "shape_keys_truth.json"), "w") as f:
        json.dump(truth(scene, wing), f, separators=(",", ":"))
    bpy.ops.object.select_all(action="DESELECT")
    bpy.ops.export_scene.gltf(
        filepath=os.path.join(out, "shape_keys.glb"), export_format="GLB"
    )


def about(point, rot):
    """The rotation `rot` (3x3) about `point`, as a 4x4."""
    return Matrix.Translation(point) @ rot.to_4x4() @ Matrix.Translation(-point)


def animate(scene, arm):
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="POSE")
    ps, pw = arm.pose.bones["Shoulder"], arm.pose.bones["Wrist"]
    for pb in (ps, pw):
        pb.rotation_mode = "QUATERNION"
    for k in range(FRAMES):
        scene.frame_set(k + 1)
        phi, eta, psi = angles(k)
        # Pitch first (nose up: the leading edge, at -y, rises, which is a
        # rotation about -x), then the flap about +y (lifting the -x tip).
        shoulder = about(
            Vector((-ROOT, 0, 0)),
            Matrix.Rotation(phi, 3, "Y") @ Matrix.Rotation(-eta, 3, "X"),
        )
        wrist = shoulder @ about(Vector((WRIST_X, 0, 0)), Matrix.Rotation(psi, 3, "Y"))
        ps.matrix = shoulder @ ps.bone.matrix_local
        bpy.context.view_layer.update()
        pw.matrix = wrist @ pw.bone.matrix_local
        bpy.context.view_layer.update()
        for pb in (ps, pw):
            pb.keyframe_insert("rotation_quaternion", frame=k + 1)
            pb.keyframe_insert("location", frame=k + 1)
    bpy.ops.object.mode_set(mode="OBJECT")


def truth(scene, wing):
    frames = []
    for k in range(FRAMES):
        scene.frame_set(k + 1)
        dg = bpy.context.evaluated_depsgraph_get()
        ev = wing.evaluated_get(dg)
        m = ev.to_mesh()
        mw = ev.matrix_world
        frames.append([list(mw @ v.co) for v in m.vertices])
        ev.to_mesh_clear()
    return {
        "fps": FPS,
        "axes": "Blender world: x to the bird's left, y backwards, z up (m)",
        "faces": [list(p.vertices) for p in wing.data.polygons],
        "frames": frames,
    }


def select_only(ob):
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob


def main():
    out, fbx = arguments()
    scene = clear_scene()
    wing = wing_mesh()
    scene.collection.objects.link(wing)
    body()
    arm = armature(scene)
    skin(wing, arm)
    animate(scene, arm)

    with open(os.path.join(out, "truth.json"), "w") as f:
        json.dump(truth(scene, wing), f, separators=(",", ":"))

    scene.frame_set(1)
    bpy.ops.object.select_all(action="DESELECT")
    # Default options but Animation (normals, UVs and a material file per
    # frame too).
    bpy.ops.wm.obj_export(
        filepath=os.path.join(out, "obj", "bird.obj"),
        export_animation=True,
        start_frame=1,
        end_frame=FRAMES,
    )
    # The base for the point caches: the wing alone, at rest (its armature
    # modifier off, so its vertices are the rest mesh's, in its order).
    wing.modifiers["Armature"].show_viewport = False
    select_only(wing)
    bpy.ops.wm.obj_export(
        filepath=os.path.join(out, "wing.obj"),
        export_selected_objects=True,
        export_uv=False,
        export_normals=False,
        export_materials=False,
    )
    wing.modifiers["Armature"].show_viewport = True

    bpy.ops.object.select_all(action="DESELECT")
    bpy.ops.export_scene.gltf(filepath=os.path.join(out, "bird.glb"), export_format="GLB")

    for addon in ("io_shape_mdd", "io_export_pc2"):
        addon_utils.enable(addon, default_set=True)
    # The exporter's dialog sets its rate to the scene's, which its
    # property clamps to 120.
    mdd_fps = min(FPS, 120)
    for name, rest in (("wing.mdd", False), ("wing_rest.mdd", True)):
        select_only(wing)
        bpy.ops.export_shape.mdd(
            filepath=os.path.join(out, name),
            fps=mdd_fps,
            frame_start=1,
            frame_end=FRAMES,
            use_rest_frame=rest,
        )
    select_only(wing)
    bpy.ops.export_shape.pc2(
        filepath=os.path.join(out, "wing.pc2"),
        world_space=True,
        range_start=1,
        range_end=FRAMES,
    )

    if fbx:
        # Not a fixture (an FBX file holds the time it was written): for
        # checking scripts/blender/convert.py.
        bpy.ops.object.select_all(action="DESELECT")
        bpy.ops.export_scene.fbx(filepath=fbx, bake_anim=True)

    shape_key_scene(out)


if __name__ == "__main__":
    main()

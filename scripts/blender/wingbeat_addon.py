"""wingbeat in Blender: analyse the active object's flapping with the
`wingbeat` program and bring its coloured result back into the scene.

Install: Edit > Preferences > Add-ons > Install..., pick this file, tick
"Animation: wingbeat". The panel is in the 3D view's sidebar (N), tab
wingbeat. `wingbeat` must be on the PATH, or its path set in the panel.

What it does, on "Analyse":
- writes the active mesh object as Blender evaluates it (armature,
  shape keys, modifiers, object motion: everything) at every frame of the
  scene's frame range, in world space, as OBJ frames in a folder of its own;
- runs `wingbeat analyze` on them at the scene's frame rate, in Blender's
  axes (z up, the bird facing -y, so its right wing at -x: `--up z
  --forward -y`), with the panel's flight speed (along the bird's forward
  axis, m/s), mass, model and element rule;
- shows the lift ratio, vertical impulse and the warnings, and the folder
  of results (summary.json, forces.csv, report.html);
- with "Import result", imports the analysed wing coloured by its mean
  force per area (wing.glb), keyed on the scene's frames.

The frame range should be one wingbeat without its first frame repeated
at the end (frames 1 to 40 for a 40-frame wingbeat); untick "Periodic"
for an open clip.
"""

bl_info = {
    "name": "wingbeat",
    "author": "the wingbeat authors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > wingbeat",
    "description": "Aerodynamic forces on a flapping wing, by the wingbeat program",
    "category": "Animation",
}

import json
import os
import shutil
import subprocess
import tempfile

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, PointerProperty, StringProperty


def write_frames(context, ob, folder):
    """The object's evaluated mesh at every frame of the scene's range, in
    world space, as `wing_NNNN.obj`; returns the number of frames."""
    scene = context.scene
    os.makedirs(folder, exist_ok=True)
    faces = None
    current = scene.frame_current
    n = 0
    try:
        for f in range(scene.frame_start, scene.frame_end + 1):
            scene.frame_set(f)
            ev = ob.evaluated_get(context.evaluated_depsgraph_get())
            mesh = ev.to_mesh()
            world = ev.matrix_world
            polys = [tuple(p.vertices) for p in mesh.polygons]
            if faces is None:
                faces = polys
            elif polys != faces:
                raise RuntimeError(f"the mesh's polygons change at frame {f}; wingbeat needs fixed topology")
            with open(os.path.join(folder, f"wing_{n:04d}.obj"), "w") as out:
                out.write(f"# {ob.name}, frame {f}\no {ob.name}\n")
                for v in mesh.vertices:
                    x, y, z = world @ v.co
                    out.write(f"v {x:.9g} {y:.9g} {z:.9g}\n")
                for p in polys:
                    out.write("f " + " ".join(str(i + 1) for i in p) + "\n")
            ev.to_mesh_clear()
            n += 1
    finally:
        scene.frame_set(current)
    return n


def command(settings, frames, out, fps):
    exe = bpy.path.abspath(settings.executable) or "wingbeat"
    cmd = [
        exe, "analyze", frames,
        "--fps", repr(fps),
        "--up", "z", "--forward=-y",
        "--flight-velocity", f"{settings.flight_speed!r},0,0",
        "--model", settings.model,
        "--element", settings.element,
        "--json", "--quiet", "--out", out,
    ]
    if settings.mass > 0:
        cmd += ["--mass", repr(settings.mass)]
    if not settings.periodic:
        cmd.append("--clip")
    if settings.import_result:
        cmd.append("--export-glb")
    return cmd


def import_result(context, out, first_frame):
    """wing.glb, its keys moved from frame 0 to the range's first frame."""
    import numpy

    # Blender 3.4's importer uses numpy.bool, which numpy 1.24 removed.
    if not hasattr(numpy, "bool"):
        numpy.bool = bool
    before = set(context.scene.objects)
    bpy.ops.import_scene.gltf(filepath=os.path.join(out, "wing.glb"))
    for ob in set(context.scene.objects) - before:
        ob.name = "wingbeat result"
        keys = ob.data.shape_keys if ob.type == "MESH" else None
        if keys and keys.animation_data and keys.animation_data.action:
            for fc in keys.animation_data.action.fcurves:
                for k in fc.keyframe_points:
                    k.co.x += first_frame
                    k.handle_left.x += first_frame
                    k.handle_right.x += first_frame


class WingbeatSettings(bpy.types.PropertyGroup):
    executable: StringProperty(name="Program", description="The wingbeat program (empty: the one on the PATH)", subtype="FILE_PATH", default="")
    flight_speed: FloatProperty(name="Flight speed", description="Speed of flight along the bird's forward axis (-y), added to every face's velocity (m/s); 0 for hover or for motion already in the animation", default=0.0, min=0.0, unit="VELOCITY")
    mass: FloatProperty(name="Mass", description="The bird's mass, for the lift ratio (kg; 0: none)", default=0.0, min=0.0, unit="MASS")
    model: EnumProperty(name="Model", items=[("thesis", "Thesis", "Kaplan's Eqs. 5.28-5.31"), ("thin-plate", "Thin plate", "Physically consistent added mass and rotational lift")], default="thesis")
    element: EnumProperty(name="Elements", items=[("square", "Square", "c = l = sqrt(A), the thesis's"), ("strip", "Strip", "The local chord along the flow: independent of the mesh's resolution")], default="square")
    periodic: BoolProperty(name="Periodic", description="The frame range is one wingbeat (velocities wrap from the last frame to the first)", default=True)
    import_result: BoolProperty(name="Import result", description="Import the analysed wing, coloured by its mean force per area", default=True)
    output: StringProperty(name="Results", description="Where the last analysis wrote its files", default="")
    lift_ratio: StringProperty(default="")
    impulse: StringProperty(default="")
    mean_force: StringProperty(default="")
    warnings: StringProperty(default="")


class WINGBEAT_OT_analyze(bpy.types.Operator):
    """Analyse the active object's flapping over the scene's frame range with wingbeat"""

    bl_idname = "wingbeat.analyze"
    bl_label = "Analyse"

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == "MESH"

    def execute(self, context):
        s = context.scene.wingbeat
        scene = context.scene
        fps = scene.render.fps / scene.render.fps_base
        work = tempfile.mkdtemp(prefix="wingbeat-")
        frames, out = os.path.join(work, "frames"), os.path.join(work, "results")
        try:
            n = write_frames(context, context.active_object, frames)
        except RuntimeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        if n < 3:
            self.report({"ERROR"}, f"the frame range holds {n} frame(s); wingbeat needs at least 3")
            return {"CANCELLED"}
        try:
            run = subprocess.run(command(s, frames, out, fps), capture_output=True, text=True)
        except FileNotFoundError:
            self.report({"ERROR"}, "wingbeat was not found: put it on the PATH or set its path in the panel")
            return {"CANCELLED"}
        if run.returncode != 0:
            self.report({"ERROR"}, "wingbeat: " + (run.stderr.strip() or "failed"))
            return {"CANCELLED"}
        summary = json.loads(run.stdout)
        shutil.rmtree(frames, ignore_errors=True)
        s.output = out
        ratio = summary.get("lift_ratio")
        s.lift_ratio = "no mass given" if ratio is None else f"{ratio:.3f}"
        s.impulse = f"{summary['impulse_one_wing_n_s'][1]:.4g} N s"
        s.mean_force = f"{summary['mean_force_one_wing_n'][1]:.4g} N"
        s.warnings = " | ".join(summary["warnings"])
        if s.import_result:
            import_result(context, out, scene.frame_start)
        self.report({"INFO"}, f"wingbeat: lift ratio {s.lift_ratio}; results in {out}")
        return {"FINISHED"}


class WINGBEAT_PT_panel(bpy.types.Panel):
    bl_label = "wingbeat"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "wingbeat"

    def draw(self, context):
        s = context.scene.wingbeat
        col = self.layout.column()
        for name in ("executable", "flight_speed", "mass", "model", "element", "periodic", "import_result"):
            col.prop(s, name)
        col.operator(WINGBEAT_OT_analyze.bl_idname)
        if s.output:
            box = col.box()
            for name, value in (
                ("Lift ratio (both wings)", s.lift_ratio),
                ("Impulse up, one wing", s.impulse),
                ("Mean force up, one wing", s.mean_force),
            ):
                row = box.row()
                row.label(text=name)
                row.label(text=value)
            for w in s.warnings.split(" | ") if s.warnings else []:
                box.label(text=w, icon="ERROR")
            report = os.path.join(s.output, "report.html")
            box.operator("wm.url_open", text="Open the report").url = "file://" + report


classes = (WingbeatSettings, WINGBEAT_OT_analyze, WINGBEAT_PT_panel)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.wingbeat = PointerProperty(type=WingbeatSettings)


def unregister():
    del bpy.types.Scene.wingbeat
    for c in reversed(classes):
        bpy.utils.unregister_class(c)


if __name__ == "__main__":
    register()

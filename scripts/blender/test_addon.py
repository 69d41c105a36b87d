"""Checks the wingbeat add-on in Blender, headless:

    blender -b --factory-startup --python scripts/blender/test_addon.py -- path/to/wingbeat

It builds the flapping wing of `export_fixtures.py`, runs the add-on's
"Analyse" on it (4.36 m/s, 43 g), and checks that
- the forces are those of `wingbeat analyze` on the same wing's OBJ frames
  as Blender's exporter wrote them (`examples/blender_bird/obj`, the
  README's command): the vertical impulse to 1e-4;
- the imported result, keyed on the scene's frames, is the wing at every
  frame (to 1e-6 m).
Exits 1 on a failure.
"""

import importlib.util
import json
import os
import subprocess
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(HERE, name + ".py"))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def main():
    exe = sys.argv[sys.argv.index("--") + 1]
    fx, addon = load("export_fixtures"), load("wingbeat_addon")
    scene = fx.clear_scene()
    wing = fx.wing_mesh()
    scene.collection.objects.link(wing)
    fx.body()
    arm = fx.armature(scene)
    fx.skin(wing, arm)
    fx.animate(scene, arm)
    addon.register()
    s = scene.wingbeat
    s.executable, s.flight_speed, s.mass = exe, 4.36, 0.043
    fx.select_only(wing)
    assert bpy.ops.wingbeat.analyze() == {"FINISHED"}
    with open(os.path.join(s.output, "summary.json")) as f:
        ours = json.load(f)

    cli = subprocess.run(
        [exe, "analyze", os.path.join(ROOT, "examples", "blender_bird", "obj"),
         "--fps", "480", "--up", "y", "--forward", "z", "--groups", "RightWing",
         "--flight-velocity", "4.36,0,0", "--mass", "0.043", "--json", "--quiet",
         "--out", os.path.join(s.output, "cli")],
        capture_output=True, text=True, check=True,
    )
    theirs = json.loads(cli.stdout)
    failures = []
    a, b = ours["impulse_one_wing_n_s"], theirs["impulse_one_wing_n_s"]
    if any(abs(x - y) > 1e-4 * abs(b[1]) for x, y in zip(a, b)):
        failures.append(f"impulse {a} vs the CLI's {b}")
    if ours["frames"] != 40 or abs(ours["period_s"] - 40 / 480) > 1e-12:
        failures.append(f"{ours['frames']} frames over {ours['period_s']} s")

    # The imported result against the wing, frame by frame.
    result = bpy.data.objects["wingbeat result"]
    worst = 0.0
    for f in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(f)
        dg = bpy.context.evaluated_depsgraph_get()
        w, r = wing.evaluated_get(dg), result.evaluated_get(dg)
        wp = [w.matrix_world @ v.co for v in w.to_mesh().vertices]
        rp = [r.matrix_world @ v.co for v in r.to_mesh().vertices]
        for p in rp:
            worst = max(worst, min((p - q).length for q in wp))
        w.to_mesh_clear()
        r.to_mesh_clear()
    if worst > 1e-6:
        failures.append(f"the imported result is {worst:.3g} m from the wing")
    print(f"add-on: lift ratio {s.lift_ratio}, impulse {a}; CLI {b}; imported result within {worst:.2e} m")
    for m in failures:
        print("FAIL:", m)
    sys.exit(1 if failures else 0)


main()

"""Writes a skinned flapping wing with Pixar's USD library (the `usd-core`
package from PyPI, the library Houdini, Maya and Omniverse write USD
with), and its points as that library's own UsdSkel skinning computes
them, so that wingbeat's USD reader is tested on files and answers that
are not its own.

    python3 -m venv /tmp/usd && /tmp/usd/bin/pip install usd-core
    /tmp/usd/bin/python scripts/usd/make_fixtures.py examples/usd_wing

(The plate and its joint angles come from `scripts/flapping_wing.py`,
shared by the Blender and the USD scripts.)
The wing is the one of `scripts/blender/export_fixtures.py`, laid out as
Blender lays out a scene (z up, the bird facing -y, its right wing at -x;
metres): a plate 6 cm in chord and 14 cm in span, 4 x 8 quads, skinned to a
shoulder joint and a wrist joint, the wrist row weighted half to each. The
wingbeat is 40 frames at 480 frames/s on time codes 1 to 40 (one period,
no repeated frame, as Blender writes a frame range): the shoulder flaps
60 deg cos(w) about the body's long axis and pitches the wing nose up by
10 - 20 sin(w) deg, and the wrist flaps a further 20 deg cos(w - 0.5).
The whole bird sits under a SkelRoot moved 1 m up.

It writes to OUT_DIR:
- `skinned.usdc`: the stage in USD's binary (crate) format;
- `skinned.usda`: the same stage as text;
- `baked.usdc`: the same motion with the skinning baked into the mesh's
  points by the library (UsdSkel.BakeSkinning), no skeleton left to pose;
- `truth.json`: the wing's points at every time code in the stage's space,
  from UsdSkel's skinning query (UsdSkel.SkinningQuery);
- `truth_halves.json`: the same at every half time code from 1 to 40, where
  the library interpolates the animation between its samples;
- `skinned.usdz`: the binary stage packaged by UsdUtils;
- `shapes.usdc`: the skinned stage with a blend shape too (`Bend`, the
  tip raised 5 mm on the points beyond the wrist, given sparsely by
  pointIndices), its weight animated from 0 to 1 and back once a wingbeat;
- `shapes_truth.json`: its points, from the library's own UsdSkel.BakeSkinning
  (blend shapes, then the joints);
- `xforms.usdc`: a quad under three nested Xforms with the transform ops
  Maya and Houdini write (translate, a pivot and its inverse, rotateXYZ
  animated, scale, orient, a matrix op animated, rotateZYX, a suffixed
  rotateY), in centimetres, time codes 0 to 10;
- `xforms_truth.json`: its points at every time code in the stage's space
  and units, from UsdGeom.XformCache.
"""

import json
import math
import os
import shutil
import sys

from pxr import Gf, Usd, UsdGeom, UsdSkel, UsdUtils, Vt

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from flapping_wing import FPS, FRAMES, ROOT, TIP, WRIST_X, angles, plate  # noqa: E402


def wing():
    verts, faces = plate()
    return [Gf.Vec3f(*v) for v in verts], faces


def rotation(axis, angle):
    return Gf.Rotation(Gf.Vec3d(*axis), math.degrees(angle))


def joint_pose(k):
    """The shoulder's and wrist's local (parent-relative) rotations at
    frame k."""
    phi, eta, psi = angles(k)
    # Pitch first (nose up: a rotation about -x), then the flap about +y.
    shoulder = (rotation((1, 0, 0), -eta) * rotation((0, 1, 0), phi)).GetQuat()
    wrist = rotation((0, 1, 0), psi).GetQuat()
    return shoulder, wrist


def add_blend_shape(stage):
    """A sparse blend shape on the wing, its weight animated."""
    mesh = stage.GetPrimAtPath("/Bird/RightWing")
    shape = UsdSkel.BlendShape.Define(stage, "/Bird/RightWing/Bend")
    points, _ = wing()
    tip = [i for i, p in enumerate(points) if p[0] < WRIST_X - 1e-6]
    shape.CreatePointIndicesAttr(tip)
    shape.CreateOffsetsAttr(
        [Gf.Vec3f(0, 0, 0.005 * ((-points[i][0] + WRIST_X) / (TIP + WRIST_X)) ** 2) for i in tip]
    )
    binding = UsdSkel.BindingAPI(mesh)
    binding.CreateBlendShapesAttr(["Bend"])
    binding.CreateBlendShapeTargetsRel().SetTargets([shape.GetPath()])
    anim = UsdSkel.Animation(stage.GetPrimAtPath("/Bird/Skeleton/Flap"))
    anim.CreateBlendShapesAttr(["Bend"])
    weights = anim.CreateBlendShapeWeightsAttr()
    for k in range(FRAMES):
        w = 2 * math.pi * k / FRAMES
        weights.Set(Vt.FloatArray([0.5 - 0.5 * math.cos(w)]), Usd.TimeCode(k + 1))


def baked_points(path):
    """The mesh's points at every time code once the library has baked the
    stage at `path` (a copy is baked; the stage is left as it is)."""
    copy = path + ".baking.usdc"
    shutil.copyfile(path, copy)
    b = Usd.Stage.Open(copy)
    assert UsdSkel.BakeSkinning(b.Traverse())
    mesh = UsdGeom.Mesh(b.GetPrimAtPath("/Bird/RightWing"))
    cache = UsdGeom.XformCache()
    frames = []
    for k in range(FRAMES):
        t = Usd.TimeCode(k + 1)
        cache.SetTime(t)
        to_world = cache.GetLocalToWorldTransform(mesh.GetPrim())
        frames.append([list(to_world.Transform(Gf.Vec3d(p))) for p in mesh.GetPointsAttr().Get(t)])
    del b
    os.remove(copy)
    return frames


def stage_at(path):
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(FPS)
    stage.SetStartTimeCode(1)
    stage.SetEndTimeCode(FRAMES)

    root = UsdSkel.Root.Define(stage, "/Bird")
    UsdGeom.Xformable(root).AddTranslateOp().Set(Gf.Vec3d(0, 0, 1))
    stage.SetDefaultPrim(root.GetPrim())

    skel = UsdSkel.Skeleton.Define(stage, "/Bird/Skeleton")
    joints = ["Shoulder", "Shoulder/Wrist"]
    skel.CreateJointsAttr(joints)
    # Bind transforms are in the skeleton's space; rest transforms local.
    bind = [
        Gf.Matrix4d().SetTranslate(Gf.Vec3d(-ROOT, 0, 0)),
        Gf.Matrix4d().SetTranslate(Gf.Vec3d(WRIST_X, 0, 0)),
    ]
    skel.CreateBindTransformsAttr(bind)
    rest = [
        Gf.Matrix4d().SetTranslate(Gf.Vec3d(-ROOT, 0, 0)),
        Gf.Matrix4d().SetTranslate(Gf.Vec3d(WRIST_X + ROOT, 0, 0)),
    ]
    skel.CreateRestTransformsAttr(rest)

    anim = UsdSkel.Animation.Define(stage, "/Bird/Skeleton/Flap")
    anim.CreateJointsAttr(joints)
    translations = anim.CreateTranslationsAttr()
    rotations = anim.CreateRotationsAttr()
    scales = anim.CreateScalesAttr()
    for k in range(FRAMES):
        t = Usd.TimeCode(k + 1)
        shoulder, wrist = joint_pose(k)
        translations.Set(
            Vt.Vec3fArray([Gf.Vec3f(-ROOT, 0, 0), Gf.Vec3f(WRIST_X + ROOT, 0, 0)]), t
        )
        rotations.Set(Vt.QuatfArray([Gf.Quatf(shoulder), Gf.Quatf(wrist)]), t)
        scales.Set(Vt.Vec3hArray([Gf.Vec3h(1, 1, 1), Gf.Vec3h(1, 1, 1)]), t)
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets(
        [anim.GetPath()]
    )

    points, faces = wing()
    mesh = UsdGeom.Mesh.Define(stage, "/Bird/RightWing")
    mesh.CreatePointsAttr(points)
    mesh.CreateFaceVertexCountsAttr([len(f) for f in faces])
    mesh.CreateFaceVertexIndicesAttr([i for f in faces for i in f])
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    indices, weights = [], []
    for p in points:
        if abs(p[0] - WRIST_X) < 1e-6:
            indices += [0, 1]
            weights += [0.5, 0.5]
        elif p[0] > WRIST_X:
            indices += [0, 1]
            weights += [1.0, 0.0]
        else:
            indices += [1, 0]
            weights += [1.0, 0.0]
    binding.CreateJointIndicesPrimvar(False, 2).Set(indices)
    binding.CreateJointWeightsPrimvar(False, 2).Set(weights)
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1))
    return stage


def truth(stage, step=1.0):
    cache = UsdSkel.Cache()
    root = UsdSkel.Root(stage.GetPrimAtPath("/Bird"))
    cache.Populate(root, Usd.PrimDefaultPredicate)
    skel = UsdSkel.Skeleton(stage.GetPrimAtPath("/Bird/Skeleton"))
    skel_query = cache.GetSkelQuery(skel)
    mesh_prim = stage.GetPrimAtPath("/Bird/RightWing")
    skinning = cache.GetSkinningQuery(mesh_prim)
    mesh = UsdGeom.Mesh(mesh_prim)
    frames = []
    for k in range(int((FRAMES - 1) / step) + 1):
        t = Usd.TimeCode(1 + k * step)
        xforms = skel_query.ComputeSkinningTransforms(t)
        points = mesh.GetPointsAttr().Get(t)
        assert skinning.ComputeSkinnedPoints(xforms, points, t)
        # Skinned points are in the skeleton's space.
        to_world = UsdGeom.Xformable(skel).ComputeLocalToWorldTransform(t)
        frames.append([list(to_world.Transform(Gf.Vec3d(p))) for p in points])
    return {
        "fps": FPS,
        "axes": "the stage's: z up, the bird facing -y (m)",
        "faces": wing()[1],
        "frames": frames,
    }


def xforms(path):
    """The quad under nested transforms, and its points by XformCache."""
    st = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(st, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(st, 0.01)
    st.SetTimeCodesPerSecond(100)
    st.SetStartTimeCode(0)
    st.SetEndTimeCode(10)
    a = UsdGeom.Xform.Define(st, "/A")
    a.AddTranslateOp().Set(Gf.Vec3d(1, 2, 3))
    a.AddTranslateOp(opSuffix="pivot").Set(Gf.Vec3d(0.5, 0, 0))
    r = a.AddRotateXYZOp()
    a.AddScaleOp().Set(Gf.Vec3f(1, 2, 1))
    a.AddTranslateOp(opSuffix="pivot", isInverseOp=True)
    b = UsdGeom.Xform.Define(st, "/A/B")
    b.AddOrientOp().Set(Gf.Quatf(Gf.Rotation(Gf.Vec3d(1, 1, 0), 30).GetQuat()))
    m = b.AddTransformOp()
    for k in range(11):
        r.Set(Gf.Vec3f(10 * k, 5 * k, -3 * k), k)
        turn = Gf.Matrix4d().SetRotate(Gf.Rotation(Gf.Vec3d(0, 0, 1), 9 * k))
        m.Set(turn * Gf.Matrix4d().SetTranslateOnly(Gf.Vec3d(0, 0.1 * k, 0)), k)
    c = UsdGeom.Xform.Define(st, "/A/B/C")
    c.AddRotateZYXOp().Set(Gf.Vec3f(20, 40, 60))
    c.AddRotateYOp(opSuffix="extra").Set(15.0)
    mesh = UsdGeom.Mesh.Define(st, "/A/B/C/Wing")
    pts = [Gf.Vec3f(0, 0, 0), Gf.Vec3f(1, 0, 0), Gf.Vec3f(1, 0, 1), Gf.Vec3f(0, 0, 1)]
    mesh.CreatePointsAttr(pts)
    mesh.CreateFaceVertexCountsAttr([4])
    mesh.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
    st.GetRootLayer().Save()
    cache = UsdGeom.XformCache()
    frames = []
    for k in range(11):
        cache.SetTime(Usd.TimeCode(k))
        to_world = cache.GetLocalToWorldTransform(mesh.GetPrim())
        frames.append([list(to_world.Transform(Gf.Vec3d(q))) for q in pts])
    return frames


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: make_fixtures.py OUT_DIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    usdc = os.path.join(out, "skinned.usdc")
    stage = stage_at(usdc)
    stage.GetRootLayer().Save()
    stage.GetRootLayer().Export(os.path.join(out, "skinned.usda"))
    with open(os.path.join(out, "truth.json"), "w") as f:
        json.dump(truth(stage), f, separators=(",", ":"))
    with open(os.path.join(out, "truth_halves.json"), "w") as f:
        json.dump(truth(stage, 0.5), f, separators=(",", ":"))
    assert UsdUtils.CreateNewUsdzPackage(usdc, os.path.join(out, "skinned.usdz"))
    baked = os.path.join(out, "baked.usdc")
    shutil.copyfile(usdc, baked)
    b = Usd.Stage.Open(baked)
    assert UsdSkel.BakeSkinning(b.Traverse())
    b.GetRootLayer().Save()
    shapes = os.path.join(out, "shapes.usdc")
    s = stage_at(shapes)
    add_blend_shape(s)
    s.GetRootLayer().Save()
    del s
    with open(os.path.join(out, "shapes_truth.json"), "w") as f:
        json.dump({"frames": baked_points(shapes)}, f, separators=(",", ":"))
    frames = xforms(os.path.join(out, "xforms.usdc"))
    with open(os.path.join(out, "xforms_truth.json"), "w") as f:
        json.dump({"axes": "the stage's: y up (cm)", "frames": frames}, f)


main()

"""Blender's half of `npm run bench:editors`: imports one marked file with Blender's own importer
and writes it back out through its glTF or OBJ exporter, as is or with modifiers applied.
Run by scripts/editors/blender.mjs with the `bpy` module (Blender as a Python package)."""

import argparse
import json
import sys
import time

import bpy
from mathutils import Vector


def reset():
    """An empty scene, so that each case starts from the marked file alone."""
    bpy.ops.wm.read_factory_settings(use_empty=True)


def import_file(path):
    if path.lower().endswith((".glb", ".gltf")):
        bpy.ops.import_scene.gltf(filepath=path)
    elif path.lower().endswith(".obj"):
        bpy.ops.wm.obj_import(filepath=path)
    else:
        raise ValueError(f"Blender cases take .glb, .gltf or .obj, not {path}")


def mesh_objects():
    return [o for o in bpy.context.scene.objects if o.type == "MESH"]


def scene_diagonal(objects):
    """World-space bounding-box diagonal of the meshes: voxel sizes are set relative to it."""
    corners = [o.matrix_world @ Vector(c) for o in objects for c in o.bound_box]
    lo = Vector([min(c[i] for c in corners) for i in range(3)])
    hi = Vector([max(c[i] for c in corners) for i in range(3)])
    return (hi - lo).length


def add_modifier(kind, objects):
    """The everyday edits, with the settings a user would pick (the defaults where they fit)."""
    diagonal = scene_diagonal(objects)
    for o in objects:
        if kind == "decimate":
            m = o.modifiers.new("Decimate", "DECIMATE")
            m.decimate_type = "COLLAPSE"
            m.ratio = 0.5
        elif kind == "smooth":
            m = o.modifiers.new("Smooth", "SMOOTH")
            m.factor = 0.5
            m.iterations = 3
        elif kind == "weld":
            o.modifiers.new("Weld", "WELD")  # merge by distance, default threshold
        elif kind == "remesh":
            m = o.modifiers.new("Remesh", "REMESH")
            m.mode = "VOXEL"
            # Voxel size in object units: 1/150 of the scene's diagonal, mapped back through the
            # object's scale (the modifier works in object space).
            scale = max(o.matrix_world.to_scale()) or 1.0
            m.voxel_size = diagonal / 150 / scale
        else:
            raise ValueError(f"unknown modifier {kind}")


def export(path, fmt, apply_modifiers):
    if fmt == "glb":
        bpy.ops.export_scene.gltf(
            filepath=path, export_format="GLB", export_apply=apply_modifiers
        )
    else:
        bpy.ops.wm.obj_export(filepath=path)  # applies modifiers by default


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--input", required=True)
    parser.add_argument("--cases", required=True, help="JSON list of {id, modifier, format, output}")
    args = parser.parse_args()
    for case in json.loads(args.cases):
        start = time.perf_counter()
        try:
            reset()
            import_file(args.input)
            if case.get("modifier"):
                add_modifier(case["modifier"], mesh_objects())
            export(case["output"], case["format"], bool(case.get("modifier")))
            result = {"id": case["id"], "ok": True}
        except Exception as e:  # one failed case must not stop the others
            result = {"id": case["id"], "ok": False, "error": str(e)}
        result["seconds"] = time.perf_counter() - start
        # One JSON line per case on stdout; Blender's own chatter is told apart by the prefix.
        print("MESHMARK-CASE " + json.dumps(result), flush=True)


if __name__ == "__main__":
    sys.exit(main())

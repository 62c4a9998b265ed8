# Imports one mesh written by `hamilton mesh` into Blender (headless) and checks what
# Blender itself reports: vertex and face counts against ours, every edge manifold
# (two faces) and contiguous (the two faces wind it in opposite directions), no
# boundary edge, and the signed volume bmesh computes against ours.
#
#   blender -b --factory-startup --python-exit-code 1 --python mesh_import.py -- \
#       FILE VERTICES FACES VOLUME
import sys

import bmesh
import bpy

path, want_verts, want_faces, want_volume = sys.argv[sys.argv.index("--") + 1:]
want_verts, want_faces, want_volume = int(want_verts), int(want_faces), float(want_volume)

# An empty scene, so the imported object is the only mesh.
bpy.ops.wm.read_factory_settings(use_empty=True)
ext = path.rsplit(".", 1)[-1].lower()
if ext == "ply":
    bpy.ops.import_mesh.ply(filepath=path)
elif ext == "obj":
    bpy.ops.wm.obj_import(filepath=path)
elif ext == "stl":
    bpy.ops.import_mesh.stl(filepath=path)  # welds corners with equal coordinates
else:
    raise SystemExit("unknown extension " + ext)

meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
assert len(meshes) == 1, "expected one mesh object, got %d" % len(meshes)
bm = bmesh.new()
bm.from_mesh(meshes[0].data)
verts, faces, edges = len(bm.verts), len(bm.faces), len(bm.edges)
non_manifold = sum(1 for e in bm.edges if not e.is_manifold)
boundary = sum(1 for e in bm.edges if e.is_boundary)
not_contiguous = sum(1 for e in bm.edges if not e.is_contiguous)
# The importers may rotate the axes (OBJ: forward -Z, up Y); a rotation keeps the volume.
volume = bm.calc_volume(signed=True)
print("mesh_import: %s: %d vertices, %d faces, %d edges, %d non-manifold, %d boundary, "
      "%d not contiguous, volume %.6g" % (ext, verts, faces, edges, non_manifold, boundary, not_contiguous, volume))
problems = []
if verts != want_verts:
    problems.append("vertices %d, ours %d" % (verts, want_verts))
if faces != want_faces:
    problems.append("faces %d, ours %d" % (faces, want_faces))
if non_manifold or boundary or not_contiguous:
    problems.append("%d non-manifold, %d boundary, %d not contiguous edges" % (non_manifold, boundary, not_contiguous))
# A non-planar quad encloses a volume that depends on its diagonal: ours (--check) fans
# every quad from its first corner, the STL splits along the shorter diagonal (measured
# 2.6e-4 relative at 0.03 per voxel); PLY and OBJ agreed with Blender to 1e-6.
if not abs(volume - want_volume) <= 1e-3 * abs(want_volume):
    problems.append("volume %.8g, ours %.8g" % (volume, want_volume))
# PLY and OBJ carry the render's colors per vertex, which Blender's importers read
# into a color attribute (the classic set's palette: many colors).
if ext in ("ply", "obj"):
    colors = meshes[0].data.color_attributes
    distinct = set()
    if len(colors):
        data = colors[0].data
        for i in range(0, len(data), max(1, len(data) // 500)):
            distinct.add(tuple(round(x, 3) for x in data[i].color))
    print("mesh_import: %s: %d color attributes, %d distinct colors sampled" % (ext, len(colors), len(distinct)))
    if len(distinct) < 10:
        problems.append("%d distinct vertex colors, expected the palette's" % len(distinct))
if problems:
    raise SystemExit("mesh_import: " + ext + ": " + "; ".join(problems))
# Where it landed, in world space (the importer's axis conversion and the object's
# transform applied): mesh_import_test.sh compares the formats' boxes.
world = meshes[0].matrix_world
corners = [world @ v.co for v in bm.verts]
lo = [min(c[a] for c in corners) for a in range(3)]
hi = [max(c[a] for c in corners) for a in range(3)]
print("mesh_import: box %s %.5f %.5f %.5f %.5f %.5f %.5f" % (ext, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]))

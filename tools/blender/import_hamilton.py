"""Import a Hamilton VDB sequence into Blender 3.x and render it headless.

    blender -b --factory-startup --python tools/blender/import_hamilton.py -- \
        --vdb-dir out/vdb [--files julia_0001.vdb julia_0002.vdb ...] \
        --mode surface|fog --camera-position 0 0 -3.2 --look-at 0 0 0 --up 0 1 0 \
        --fov 40 --width 640 --height 480 --frame 1 [2 ...] --output out/blender.####.png

What it builds (one .blend worth of objects; --save-blend keeps it for an artist):
- One volume object holding the whole sequence. Blender 3.4 detects a sequence only
  when the importer is given the list of files, so every file of the sequence is
  passed to bpy.ops.object.volume_import. The importer sets frame_offset = (first
  file number) - 1 and frame_start = 1 (scene frame 1 would show the first file);
  this script sets frame_start to the first file number, so julia_0007.vdb is shown
  at scene frame 7, Hamilton's frame 7.
- --mode fog: the `density` grid (our fog volume, 0 outside, 1 deep inside) rendered
  with a Principled Volume; --density-scale sets its extinction per world unit.
- --mode surface: Blender does not render level sets, so a mesh object meshes the
  `surface` grid with the Volume to Mesh modifier at threshold 0, resolution "Grid"
  (the voxel size of the file).
- Half a voxel: Hamilton stores the value of voxel (i, j, k) at world (i, j, k) * h
  (voxel centres at integer index coordinates), Blender shows it at (i + 1/2, j + 1/2,
  k + 1/2) * h, in the Volume to Mesh modifier and in Cycles' fog alike (measured with
  a level-set sphere of known centre c, h = 0.05: the mesh and the fog silhouette are
  centred at c + h/2 on every axis). So the volume object is moved by -h/2 on each
  axis; the threshold stays 0. With it the meshed sphere matches the analytic
  silhouette with IoU 0.995 at 400x300; without it 0.92.
- A camera equal to Hamilton's: from --camera-position towards --look-at with --up,
  screen-right = forward x up, vertical field of view --fov. Hamilton's world is +y up
  and Blender's is +z up; nothing is rotated: the camera sits at the same (x, y, z)
  as in the scene file with the same up vector, so both images show the same view
  (Blender's grid floor and "top" view then look sideways; the render does not care).
- Cycles on the CPU with denoising off (Debian's Blender has no OpenImageDenoise),
  transparent film so that the alpha channel is the silhouette.

--report FILE writes what Blender read, as JSON: grid names, voxel size (from each
grid's index-to-object matrix), the sequence length, start and offset, and for every
rendered frame the file Blender loaded. Errors exit non-zero (run Blender with
--python-exit-code 1).
"""

import argparse
import json
import math
import os
import re
import sys

import bpy
from mathutils import Matrix, Vector


def parseArgs(argv):
    p = argparse.ArgumentParser(prog="import_hamilton.py",
                                description="Import a Hamilton VDB sequence into Blender and render it.")
    p.add_argument("--vdb-dir", required=True, help="folder holding the .vdb files")
    p.add_argument("--files", nargs="+", help="file names in --vdb-dir (default: every *.vdb, sorted)")
    p.add_argument("--mode", choices=["fog", "surface"], default="surface")
    p.add_argument("--camera-position", nargs=3, type=float, default=[0.0, 0.0, -3.2], metavar=("X", "Y", "Z"))
    p.add_argument("--look-at", nargs=3, type=float, default=[0.0, 0.0, 0.0], metavar=("X", "Y", "Z"))
    p.add_argument("--up", nargs=3, type=float, default=[0.0, 1.0, 0.0], metavar=("X", "Y", "Z"))
    p.add_argument("--fov", type=float, default=40.0, help="vertical field of view, degrees")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--frame", nargs="+", type=int, default=None,
                   help="scene frame(s) to render (default: the first file's number)")
    p.add_argument("--output", help="image path; '#' runs are replaced by the frame number "
                   "(PNG or EXR by extension, RGBA)")
    p.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    p.add_argument("--engine", choices=["CYCLES", "BLENDER_WORKBENCH"], default="CYCLES")
    p.add_argument("--density-scale", type=float, default=200.0,
                   help="fog mode: extinction per world unit where density = 1 (200: the "
                   "outline of the surface; lower: translucent)")
    p.add_argument("--color", nargs=3, type=float, default=[0.9, 0.6, 0.3], help="base color")
    p.add_argument("--threads", type=int, default=0, help="render threads (0 = all cores)")
    p.add_argument("--no-half-voxel-fix", action="store_true",
                   help="do not move the volume by -voxel/2 (to see Blender's shift)")
    p.add_argument("--report", help="write what Blender read to this JSON file")
    p.add_argument("--save-blend", help="save the scene to this .blend file")
    return p.parse_args(argv)


def sequenceFiles(folder, names):
    """The files of the sequence, sorted by the frame number at the end of the stem."""
    if not names:
        names = [f for f in os.listdir(folder) if f.endswith(".vdb")]
    if not names:
        raise SystemExit("import_hamilton: no .vdb files in %s" % folder)
    for n in names:
        if not os.path.isfile(os.path.join(folder, n)):
            raise SystemExit("import_hamilton: no such file %s" % os.path.join(folder, n))

    names = sorted(names, key=lambda n: (frameNumber(n), n))
    numbers = [frameNumber(n) for n in names]
    if len(names) > 1 and numbers != list(range(numbers[0], numbers[0] + len(names))):
        raise SystemExit("import_hamilton: Blender plays a sequence only when its files are "
                         "numbered without gaps (write every frame, no --frames step): got %s"
                         % ", ".join(names))
    return names


def frameNumber(name):
    """The frame number of a file: the last run of digits in its name, or -1."""
    m = re.search(r"(\d+)\D*$", name)
    return int(m.group(1)) if m else -1


def importSequence(folder, names):
    """One volume object for the whole sequence (bpy needs the explicit file list)."""
    folder = os.path.abspath(folder) + os.sep
    bpy.ops.object.volume_import(directory=folder, files=[{"name": n} for n in names],
                                 align="WORLD", location=(0.0, 0.0, 0.0))
    volumeObject = bpy.context.active_object
    if volumeObject is None or volumeObject.type != "VOLUME":
        raise SystemExit("import_hamilton: Blender did not import %s" % names[0])
    grids = volumeObject.data.grids
    if not grids.load():
        raise SystemExit("import_hamilton: Blender cannot read %s: %s" % (names[0], grids.error_message))
    return volumeObject


def voxelSizeOf(grid):
    """World units per voxel: the length of the first column of index-to-object."""
    m = grid.matrix_object
    return [Vector((m[0][i], m[1][i], m[2][i])).length for i in range(3)]


def worldFromCamera(position, lookAt, up):
    """Blender camera matrix for Hamilton's camera (Blender looks along local -Z, +Y up).

    Hamilton: forward f = normalize(lookAt - position), right = normalize(f x up),
    true up u = right x f. Blender's camera columns are X = right, Y = u, Z = -f,
    a proper rotation because right x u = -f.
    """
    pos = Vector(position)
    forward = (Vector(lookAt) - pos).normalized()
    right = forward.cross(Vector(up))
    if right.length < 1e-9:
        raise SystemExit("import_hamilton: --up is parallel to the viewing direction")
    right.normalize()
    trueUp = right.cross(forward)
    m = Matrix.Identity(4)
    for row in range(3):
        m[row][0] = right[row]
        m[row][1] = trueUp[row]
        m[row][2] = -forward[row]
        m[row][3] = pos[row]
    return m


def makeCamera(scene, args):
    data = bpy.data.cameras.new("HamiltonCamera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(args.fov)
    data.clip_start = 0.001
    data.clip_end = 1000.0
    camera = bpy.data.objects.new("HamiltonCamera", data)
    scene.collection.objects.link(camera)
    camera.matrix_world = worldFromCamera(args.camera_position, args.look_at, args.up)
    scene.camera = camera
    return camera


def makeLights(scene, camera):
    """A key light from above-left of the camera and a dim grey world."""
    sun = bpy.data.lights.new("HamiltonKey", type="SUN")
    sun.energy = 3.0
    key = bpy.data.objects.new("HamiltonKey", sun)
    scene.collection.objects.link(key)
    tilt = Matrix.Rotation(math.radians(-35.0), 4, "X") @ Matrix.Rotation(math.radians(-30.0), 4, "Y")
    key.matrix_world = camera.matrix_world.to_3x3().to_4x4() @ tilt
    world = bpy.data.worlds.new("HamiltonWorld")
    world.use_nodes = False
    world.color = (0.05, 0.05, 0.05)
    scene.world = world


def shaderMaterial(name, shaderType, outputSocket, materialSocket):
    """A node material holding one shader node wired to the material output."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    for n in list(nodes):
        nodes.remove(n)
    out = nodes.new("ShaderNodeOutputMaterial")
    shader = nodes.new(shaderType)
    mat.node_tree.links.new(shader.outputs[outputSocket], out.inputs[materialSocket])
    return mat, shader


def surfaceMaterial(color):
    mat, bsdf = shaderMaterial("HamiltonSurface", "ShaderNodeBsdfPrincipled", "BSDF", "Surface")
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.4
    return mat


def fogMaterial(color, densityScale):
    mat, vol = shaderMaterial("HamiltonFog", "ShaderNodeVolumePrincipled", "Volume", "Volume")
    vol.inputs["Color"].default_value = (*color, 1.0)
    vol.inputs["Density"].default_value = densityScale
    vol.inputs["Density Attribute"].default_value = "density"
    return mat


def makeSurface(scene, volumeObject, color):
    """Mesh the `surface` level set at its zero crossing with the file's voxel size."""
    mesh = bpy.data.meshes.new("HamiltonSurface")
    surface = bpy.data.objects.new("HamiltonSurface", mesh)
    scene.collection.objects.link(surface)
    mod = surface.modifiers.new("VolumeToMesh", "VOLUME_TO_MESH")
    mod.object = volumeObject
    mod.grid_name = "surface"
    mod.threshold = 0.0
    mod.resolution_mode = "GRID"
    mod.adaptivity = 0.0
    mod.use_smooth_shade = True
    surface.data.materials.append(surfaceMaterial(color))
    volumeObject.hide_render = True
    volumeObject.hide_viewport = True
    return surface


def setupRender(scene, args):
    r = scene.render
    r.engine = args.engine
    r.resolution_x = args.width
    r.resolution_y = args.height
    r.resolution_percentage = 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.film_transparent = True
    if args.threads > 0:
        r.threads_mode = "FIXED"
        r.threads = args.threads
    if args.engine == "CYCLES":
        scene.cycles.device = "CPU"
        scene.cycles.samples = args.samples
        scene.cycles.use_adaptive_sampling = False
        scene.cycles.use_denoising = False          # Debian's Blender has no OpenImageDenoise
        scene.cycles.use_preview_denoising = False
        scene.cycles.seed = 0
        for layer in scene.view_layers:
            layer.cycles.use_denoising = False
    scene.view_settings.view_transform = "Standard"
    ext = os.path.splitext(args.output or "")[1].lower()
    if ext == ".exr":
        r.image_settings.file_format = "OPEN_EXR"
        r.image_settings.color_depth = "32"
    else:
        r.image_settings.file_format = "PNG"
        r.image_settings.color_depth = "16"
    r.image_settings.color_mode = "RGBA"


def framePath(pattern, frame):
    """Replace the last run of '#' with the zero-padded frame (Hamilton's convention)."""
    m = list(re.finditer(r"#+", pattern))
    if not m:
        return pattern
    run = m[-1]
    return pattern[:run.start()] + str(frame).zfill(run.end() - run.start()) + pattern[run.end():]


def main(argv):
    args = parseArgs(argv)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene

    names = sequenceFiles(args.vdb_dir, args.files)
    volumeObject = importSequence(args.vdb_dir, names)
    volume = volumeObject.data
    grids = volume.grids
    if len(names) > 1 and (not volume.is_sequence or volume.frame_duration != len(names)):
        raise SystemExit("import_hamilton: Blender did not read %s ... %s as one sequence of %d"
                         % (names[0], names[-1], len(names)))
    gridNames = [g.name for g in grids]
    voxel = voxelSizeOf(grids[0])
    if not args.no_half_voxel_fix:
        volumeObject.location = Vector(voxel) * -0.5

    if args.mode == "surface":
        if "surface" not in gridNames:
            raise SystemExit("import_hamilton: no grid 'surface' in %s (grids: %s)" % (names[0], gridNames))
        makeSurface(scene, volumeObject, args.color)
    else:
        if "density" not in gridNames:
            raise SystemExit("import_hamilton: no grid 'density' in %s (grids: %s)" % (names[0], gridNames))
        volumeObject.data.materials.append(fogMaterial(args.color, args.density_scale))

    camera = makeCamera(scene, args)
    makeLights(scene, camera)
    setupRender(scene, args)

    # The importer sets frame_start = 1 and frame_offset = (first file number) - 1, so
    # scene frame 1 would show the first file. Blender shows file
    #   scene_frame - frame_start + 1 + frame_offset   (nothing outside the clip),
    # so frame_start = first file number makes scene frame N show file N, which is
    # Hamilton's frame N.
    importedFrameStart = volume.frame_start
    first = volume.frame_offset + 1
    volume.frame_start = first
    frames = args.frame or [first]
    scene.frame_start = first
    scene.frame_end = first + volume.frame_duration - 1

    report = {
        "files": names,
        "grids": sorted(gridNames),
        "grid_classes": {g.name: g.data_type for g in grids},
        "voxel_size": voxel,
        "is_sequence": bool(volume.is_sequence),
        "frame_duration": volume.frame_duration,
        "imported_frame_start": importedFrameStart,
        "frame_start": volume.frame_start,
        "frame_offset": volume.frame_offset,
        "sequence_mode": volume.sequence_mode,
        "volume_location": list(volumeObject.location),
        "frames": [],
    }
    for frame in frames:
        scene.frame_set(frame)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        evaluated = volumeObject.evaluated_get(depsgraph).data.grids
        evaluated.load()
        if not evaluated.frame_filepath:
            raise SystemExit("import_hamilton: frame %d is outside the sequence (frames %d-%d)"
                             % (frame, scene.frame_start, scene.frame_end))
        entry = {"frame": frame, "file": os.path.basename(evaluated.frame_filepath),
                 "grid_frame": evaluated.frame}
        if args.output:
            path = os.path.abspath(framePath(args.output, frame))
            scene.render.filepath = path
            bpy.ops.render.render(write_still=True)
            entry["image"] = path
        report["frames"].append(entry)
        print("import_hamilton: frame %d shows %s" % (frame, entry["file"]), file=sys.stderr)

    if args.report:
        with open(args.report, "w") as f:
            json.dump(report, f, indent=2)
    if args.save_blend:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save_blend))


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(argv)

"""Intersection-over-union of alpha silhouettes, computed in Blender's own Python.

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/silhouette_iou.py -- \
        --threshold 0.5 --pair NAME A.exr B.png [--pair NAME2 C D ...] [--json OUT.json]

Each image is loaded with bpy.data.images.load (no extra Python package needed) and
its alpha channel (the 4th) thresholded: a pixel is inside where alpha > threshold.
IoU = |A and B| / |A or B| over the pixels; both images must have the same size.
Prints one line per pair, `iou NAME VALUE insideA insideB`, on stdout, and writes the
same as JSON with --json. Hamilton's multi-channel EXR cannot be loaded as a plain
image by Blender (it reads N.X, P.X ... as render layers), so the test first copies
its A channel into a 4-channel EXR with oiiotool.
"""

import argparse
import array
import json
import sys

import bpy


def alphaMask(path, threshold):
    image = bpy.data.images.load(path, check_existing=False)
    width, height = image.size
    if width == 0 or height == 0:
        raise SystemExit("silhouette_iou: Blender read no pixels from %s" % path)
    if image.channels != 4:
        raise SystemExit("silhouette_iou: %s has %d channels, expected RGBA" % (path, image.channels))
    pixels = array.array("f", [0.0]) * (width * height * 4)
    image.pixels.foreach_get(pixels)
    mask = bytes(1 if pixels[4 * i + 3] > threshold else 0 for i in range(width * height))
    bpy.data.images.remove(image)
    return (width, height), mask


def iou(a, b):
    inter = sum(1 for x, y in zip(a, b) if x and y)
    union = sum(1 for x, y in zip(a, b) if x or y)
    return (inter / union if union else 1.0), sum(a), sum(b)


def main(argv):
    p = argparse.ArgumentParser(prog="silhouette_iou.py")
    p.add_argument("--pair", nargs=3, action="append", required=True, metavar=("NAME", "A", "B"))
    p.add_argument("--threshold", type=float, default=0.5)
    p.add_argument("--json")
    args = p.parse_args(argv)
    results = {}
    for name, pathA, pathB in args.pair:
        sizeA, maskA = alphaMask(pathA, args.threshold)
        sizeB, maskB = alphaMask(pathB, args.threshold)
        if sizeA != sizeB:
            raise SystemExit("silhouette_iou: %s is %dx%d but %s is %dx%d"
                             % (pathA, *sizeA, pathB, *sizeB))
        value, insideA, insideB = iou(maskA, maskB)
        results[name] = {"iou": value, "inside_a": insideA, "inside_b": insideB}
        print("iou %s %.4f %d %d" % (name, value, insideA, insideB))
    sys.stdout.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])

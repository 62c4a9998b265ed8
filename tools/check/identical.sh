#!/usr/bin/env bash
# Proves that two builds make the same files: pixels bit for bit (idiff -fail 0 on
# every channel of every EXR, and on the 8-bit PNGs), VDB files byte for byte apart
# from the UUID every OpenVDB file gets anew (bytes 22-57 of the header), meshes byte
# for byte. For refactors that promise "pixels and grids bitwise unchanged".
#   tools/check/identical.sh OLD_HAMILTON NEW_HAMILTON [WORKDIR]
# OLD_HAMILTON and NEW_HAMILTON are `hamilton` executables (each with its
# hamilton-engine and libhamilton_oiio.so beside it). Exits 1 on the first
# difference, naming the file.
set -euo pipefail
old=$1 new=$2
work=${3:-$(mktemp -d)}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
scenes=$here/scenes
small=(--set render.width=240 --set render.height=136)
cases=(
  "classic|$scenes/classic.toml|--frames 1|exr"
  "classic-direct|$scenes/classic.toml|--frames 1 --direct|exr"
  "classic-streamed|$scenes/classic.toml|--frames 1 --set render.adaptive_threshold=0|exr"
  "classic-png|$scenes/classic.toml|--frames 1|png"
  "turntable|$scenes/turntable.toml|--frames 1,60|exr"
  "slice-sweep|$scenes/slice-sweep.toml|--frames 40|exr"
  "c-orbit|$scenes/c-orbit.toml|--frames 1|exr"
  "gimbal|$scenes/gimbal.toml|--frames 1|exr"
)
status=0
for build in old new; do
  exe=$old; [ $build = new ] && exe=$new
  for c in "${cases[@]}"; do
    IFS='|' read -r name scene args ext <<<"$c"
    # shellcheck disable=SC2086
    "$exe" render "$scene" $args "${small[@]}" --output "$work/$build/$name.####.$ext" 2>/dev/null
  done
  "$exe" volume "$scenes/classic.toml" --set volume.voxel_size=0.02 --output "$work/$build/classic.vdb" 2>/dev/null
  for ext in ply obj stl; do
    "$exe" mesh "$scenes/classic.toml" --set volume.voxel_size=0.02 --normals --output "$work/$build/classic.$ext" 2>/dev/null
  done
done
compared=0
for f in "$work"/old/*; do
  name=$(basename "$f") other=$work/new/$name
  [ -f "$other" ] || { echo "identical: $name: missing from the new build" >&2; exit 1; }
  case "$name" in
    *.exr|*.png)
      idiff -fail 0 -failpercent 0 -warn 0 "$f" "$other" >/dev/null || { echo "identical: $name: pixels differ" >&2; status=1; } ;;
    *.vdb)
      cmp -s <(head -c 21 "$f"; tail -c +58 "$f") <(head -c 21 "$other"; tail -c +58 "$other") ||
        { echo "identical: $name: bytes differ" >&2; status=1; } ;;
    *)
      cmp -s "$f" "$other" || { echo "identical: $name: bytes differ" >&2; status=1; } ;;
  esac
  compared=$((compared + 1))
done
[ $status = 0 ] && echo "identical: $compared files, the same pixels, grids and meshes ($work)"
exit $status

#!/bin/sh
# Segmentation throughput (issue #5): voxelising + normals + region growing on a generated room scan
# at two densities (memory per point should stay flat) and on the PCL tutorial room scan, each
# against PCL's stock pipeline in the same process. Usage: bench/segment_throughput.sh [BUILD_DIR]
set -e
BUILD=${1:-build}
BIN=$BUILD/bench/bench_segment
[ -x "$BIN" ] || { echo "segment_throughput: $BIN not built (cmake --build $BUILD --target bench_segment)" >&2; exit 6; }
for s in 0.02 0.01; do
  echo "== generated room scan, spacing $s m"
  "$BIN" --spacing $s --threads 2 --repeat 3
done
ROOM=$(dirname "$0")/../../shared/data/pcl_room_scan/room_scan1.pcd
if [ -f "$ROOM" ]; then
  echo "== pcl_room_scan/room_scan1.pcd"
  "$BIN" --cloud "$ROOM" --threads 2 --repeat 3
else
  echo "== pcl_room_scan absent: skipped"
fi

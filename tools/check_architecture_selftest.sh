#!/usr/bin/env bash
# The architecture check must fail on a violation: plant three in a copy of the tree (another
# folder's private header, an undeclared dependency, PCL outside its folders) and expect each named.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp -r "$root/src" "$root/include" "$root/docs" "$root/tests" "$root/tools" "$tmp/"
printf '#include "../dense/mvs.hpp"\n' >> "$tmp/src/align/camera_up.cpp"
printf '#include "metricsfm/refine.hpp"\n' >> "$tmp/src/scale/combine.cpp"
printf '#include <pcl/point_types.h>\n' >> "$tmp/src/dense/views.cpp"
set +e
out=$(python3 "$tmp/tools/check_architecture.py" "$tmp")
rc=$?
set -e
fail=0
[ $rc -eq 1 ] || { echo "expected exit 1, got $rc"; fail=1; }
for want in "src/align/camera_up.cpp:.*another folder's private header" \
            "src/scale/combine.cpp:.*does not declare metricsfm_refine" \
            "src/dense/views.cpp:.*PCL is not allowed in dense"; do
  echo "$out" | grep -q "$want" || { echo "not reported: $want"; fail=1; }
done
[ $fail -eq 0 ] && echo "check_architecture: all three planted violations reported"
exit $fail

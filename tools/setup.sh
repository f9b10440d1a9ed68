#!/usr/bin/env bash
# Installs the Debian packages metricsfm needs, then configures and builds into build/.
# Idempotent: packages already present are not reinstalled, an existing build/ is reused.
# Usage: tools/setup.sh            (as root, or with sudo available)
#        METRICSFM_SKIP_APT=1 tools/setup.sh   to only build
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config ninja-build
  colmap
  libopencv-dev libceres-dev libpcl-dev libeigen3-dev
  libgtest-dev libgmock-dev libsqlite3-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libexiv2-dev libheif-dev libdxflib-dev libtbb-dev
  libheif-examples ffmpeg
  clang
  chromium libjs-three
  slurm-wlm munge
  python3
  povray
)

missing=()
if [ "${METRICSFM_SKIP_APT:-0}" != 1 ]; then
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  if [ -z "$(ls -A /var/lib/apt/lists 2>/dev/null | grep -v -e lock -e partial -e auxfiles)" ] \
     || ! apt-cache show colmap >/dev/null 2>&1; then
    $SUDO apt-get update -q
  fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

BUILD_TYPE="${METRICSFM_BUILD_TYPE:-Release}"
JOBS="${METRICSFM_JOBS:-$(nproc)}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" >/dev/null
cmake --build build -j "$JOBS"
echo "setup: built build/metricsfm ($("build/metricsfm" --version))"

#!/usr/bin/env bash
# Installs every Debian 12 package defectmap needs to build, test and benchmark. Idempotent: a package that
# is already installed is skipped, and apt is not touched when nothing is missing. Run as root (or with sudo
# available). Enables bookworm-backports for Mesa 25 lavapipe (Vulkan 1.4, faster) and Catch2 3.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# Packages from bookworm itself.
BASE=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev vulkan-validationlayers vulkan-tools
  glslang-tools glslang-dev spirv-tools
  libeigen3-dev libopencv-dev libflann-dev liblz4-dev libxxhash-dev
  colmap
  nlohmann-json3-dev libcli11-dev libspdlog-dev libyaml-cpp-dev libbenchmark-dev
  libopen3d-dev  # benchmark peer only (DBSCAN); the build works without it
  python3-jsonschema  # the tests validate defects.json against its schema
  pybind11-dev python3-pybind11 python3-dev python3-numpy  # the Python module (host/python)
  python3-pytest  # its tests
  chromium  # the report's tests in a headless browser (tests/support/report_check/browser_check.sh)
)
# Node runs web-ifc, the IFC parser the tests check defects.ifc with; Debian's unless a node is already there.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then BASE+=(nodejs npm); fi
# Packages taken from bookworm-backports (newer versions matter for these).
BACKPORTS=(mesa-vulkan-drivers libcatch2-dev)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

missing_base=()
for p in "${BASE[@]}"; do installed "$p" || missing_base+=("$p"); done
missing_bp=()
for p in "${BACKPORTS[@]}"; do installed "$p" || missing_bp+=("$p"); done
# bookworm's own Mesa (22.3) counts as missing: the backport is faster and supports Vulkan 1.4.
if installed mesa-vulkan-drivers; then
  v=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)
  if dpkg --compare-versions "$v" lt 24; then missing_bp+=(mesa-vulkan-drivers); fi
fi

# From the npm registry, each pinned by its folder's package-lock.json (into its node_modules/): the tests'
# independent readers (web-ifc for defects.ifc, loaders.gl's LAS loader for points.las) and three.js for the
# report's 3D view.
npm_install() {  # DIR WHAT: npm ci in DIR unless what is installed there came from its current package-lock.json
  local dir="$1" what="$2"
  if ! cmp -s "$dir/package-lock.json" "$dir/node_modules/.defectmap-installed-lock"; then
    echo "setup: installing $what (npm)"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$dir/package-lock.json" "$dir/node_modules/.defectmap-installed-lock"
  fi
}
npm_setup() {
  local root
  root="$(cd "$(dirname "$0")" && pwd)"
  npm_install "$root/tests/support/ifc_check" "web-ifc for the IFC tests"
  npm_install "$root/tests/support/las_check" "@loaders.gl/las for the LAS tests"
  # three.js for the report's 3D view, built into the program (host/CMakeLists.txt): before the build.
  npm_install "$root/host/report/viewer" "three.js for the report's 3D view"
}

if [ ${#missing_base[@]} -eq 0 ] && [ ${#missing_bp[@]} -eq 0 ]; then
  echo "setup: all packages present"
  npm_setup
  exit 0
fi

if [ ${#missing_bp[@]} -gt 0 ] && ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  echo "setup: enabling bookworm-backports"
  printf 'Types: deb\nURIs: http://deb.debian.org/debian\nSuites: bookworm-backports\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' |
    $SUDO tee /etc/apt/sources.list.d/defectmap-backports.sources >/dev/null
fi

export DEBIAN_FRONTEND=noninteractive
echo "setup: installing ${missing_base[*]} ${missing_bp[*]}"
$SUDO apt-get update -qq
if [ ${#missing_base[@]} -gt 0 ]; then
  $SUDO apt-get install -y -qq --no-install-recommends "${missing_base[@]}"
fi
if [ ${#missing_bp[@]} -gt 0 ]; then
  $SUDO apt-get install -y -qq --no-install-recommends -t bookworm-backports "${missing_bp[@]}"
fi
npm_setup
echo "setup: done"

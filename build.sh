#!/usr/bin/env bash
# Fountain's set-up, build and entry points. Idempotent: a second run only
# installs what is missing and builds incrementally.
#   bash build.sh run    install + build + run the reference fountain scene
#   bash build.sh test   install + build + run every test (ctest, pytest,
#                        the out-of-tree plugin example, a build without
#                        the optional outputs and with only the portable
#                        kernels, compared with the full build's outputs)
#   bash build.sh build  install + build only
#   bash build.sh render OUT [fountain-render options]
#                        install + build + Blender, then finished frames of
#                        the output folder OUT (docs/rendering.md)

#   bash build.sh sanitize  the core, plugins and tests under AddressSanitizer
#                        and UndefinedBehaviorSanitizer (no optional outputs,
#                        no Python) in ./build-sanitize; any report fails it
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
ROOT=$PWD
MODE=${1:-run}
shift || true
BUILD=${FOUNTAIN_BUILD_DIR:-$ROOT/build}
JOBS=${FOUNTAIN_JOBS:-$(nproc)}

APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libbullet-dev libopenvdb-dev libboost-iostreams-dev
  libassimp-dev libosmesa6-dev libyaml-cpp-dev libcli11-dev libspdlog-dev
  libfmt-dev nlohmann-json3-dev libpng-dev libtbb-dev libgtest-dev
  libgmock-dev libbenchmark-dev python3 python3-venv python3-dev
)

# Only for finished frames (fountain-render) and its tests, never the core
# build: Debian 12's Blender 3.4 (Cycles, OpenVDB) and numpy for its Python.
RENDER_APT_PACKAGES=(blender python3-numpy)

install_system_packages() {
  local missing=()
  for p in "${@:-${APT_PACKAGES[@]}}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "== installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

setup_venv() {
  # Debian's python3 on purpose: the venv must not depend on whatever
  # interpreter happens to be first on PATH.
  if [ ! -x .venv/bin/python ]; then
    /usr/bin/python3 -m venv .venv
  fi
  local stamp=.venv/.requirements.stamp
  if [ ! -f "$stamp" ] || [ requirements-dev.txt -nt "$stamp" ]; then
    .venv/bin/python -m pip install -q --upgrade pip
    .venv/bin/python -m pip install -q -r requirements-dev.txt
    touch "$stamp"
  fi
}

configure_and_build() {
  local pybind11_dir
  pybind11_dir=$(.venv/bin/python -m pybind11 --cmakedir)
  # ccache, where a developer has it, shares objects between build folders.
  local launcher=()
  if command -v ccache > /dev/null; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  if [ ! -f "$BUILD/build.ninja" ]; then
    cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DPython_EXECUTABLE="$ROOT/.venv/bin/python" -Dpybind11_DIR="$pybind11_dir" \
      -DCMAKE_INSTALL_PREFIX="$BUILD/_install" "${launcher[@]}" "$@"
  fi
  cmake --build "$BUILD" -j "$JOBS"
}

# AddressSanitizer + UndefinedBehaviorSanitizer, halting at the first report.
sanitize() {
  local san=${FOUNTAIN_SANITIZE_DIR:-$ROOT/build-sanitize}
  local flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
  local launcher=()
  if command -v ccache > /dev/null; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  if [ ! -f "$san/build.ninja" ]; then
    # -O1: the usual trade for sanitizers (fast enough to run, cheaper to build); asserts on.
    cmake -S . -B "$san" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE=-O1 \
      -DCMAKE_CXX_FLAGS_RELEASE=-O1 -DFOUNTAIN_WITH_PREVIEW=OFF \
      -DFOUNTAIN_WITH_OPENVDB=OFF -DFOUNTAIN_WITH_PYTHON=OFF -DFOUNTAIN_BUILD_BENCH=OFF \
      -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
      -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" "${launcher[@]}"
  fi
  cmake --build "$san" -j "$JOBS"
  ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1 \
    UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    ctest --test-dir "$san" --output-on-failure -j "$JOBS"
}

install_system_packages
if [ "$MODE" = sanitize ]; then
  sanitize
  exit 0
fi
setup_venv
configure_and_build

case "$MODE" in
  build) ;;
  run)
    scene=${FOUNTAIN_SCENE:-scenes/wedge_fountain.yaml}
    out=${FOUNTAIN_OUT:-out/$(basename "$scene" .yaml)}
    "$BUILD/bin/fountain-engine" --out "$out" "$@" "$scene"
    echo "== frames and stats written to $out/ (preview/frame_NNNN.png, stats.jsonl)"
    ;;
  render)
    install_system_packages "${RENDER_APT_PACKAGES[@]}"
    "$BUILD/bin/fountain-render" "$@"
    ;;
  test)
    install_system_packages "${RENDER_APT_PACKAGES[@]}"
    export MESA_SHADER_CACHE_DISABLE=true
    ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS"
    echo "== pytest"
    PYTHONPATH="$BUILD/python" .venv/bin/python -m pytest -q tests/python
    echo "== out-of-tree plugin example against the installed SDK"
    cmake --install "$BUILD" > /dev/null
    cmake -S examples/plugins -B "$BUILD/example-plugin" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$BUILD/_install" > /dev/null
    cmake --build "$BUILD/example-plugin"
    "$BUILD/bin/fountain-engine" --plugins "$BUILD/example-plugin" --check examples/plugins/scene.yaml
    echo "== a build without the optional outputs (preview, OpenVDB, Python), portable kernels only"
    bash tests/minimal_build/run.sh "$BUILD-minimal" "$JOBS" "$BUILD/bin/fountain-engine"
    ;;
  *)
    echo "usage: bash build.sh run|test|build|sanitize" >&2
    exit 2
    ;;
esac

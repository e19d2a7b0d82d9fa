#!/usr/bin/env bash
# Builds benches/pinocchio/bench against the Pinocchio of a Python environment (`pip install
# pin==4.1.0 cmeel-eigen cmeel-urdfdom-headers`: its headers, its libraries, Eigen and the URDF
# headers). Usage: build.sh [--native] PYTHON [OUT]   (OUT defaults to benches/pinocchio/bench)
#
# By default the algorithms are those of the wheel's own libraries
# (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION), built for a generic x86-64 (SSE2). With --native
# they are compiled here from the headers with -O3 -march=native, and OUT is a script that writes
# the model with export_model.py (PYTHON's pinocchio) and times it with OUT.bin: see README.md.
set -euo pipefail
native=0
if [ "${1:-}" = "--native" ]; then native=1; shift; fi
python="${1:?usage: build.sh [--native] PYTHON [OUT]}"
out="${2:-$(dirname "$0")/bench}"
here="$(cd "$(dirname "$0")" && pwd)"
prefix="$("$python" -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))')"
prefix="$(cd "$prefix" && pwd)"
version="$("$python" -c 'import pinocchio; print(pinocchio.__version__)')"
# The definitions of Pinocchio's CMake targets (lib/cmake/pinocchio/pinocchioTargets.cmake).
defines=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
  -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
if [ "$native" = 1 ]; then
  compiler="$(g++ -dumpfullversion)"
  # -Wno-stringop-overread: GCC 12 warns of Eigen's 8-wide AVX-512 stores of 6-vectors, which are masked.
  g++ -std=c++17 -O3 -march=native -DNDEBUG -Wno-stringop-overread -DBENCH_MODEL_TEXT "${defines[@]}" \
    -DBENCH_BUILD="\"Pinocchio $version, headers, -O3 -march=native (GCC $compiler)\"" \
    -I"$prefix/include" -I"$prefix/include/eigen3" \
    "$here/bench.cpp" -o "$out.bin"
  cat > "$out" <<EOS
#!/bin/sh
# URDF TIP [SECONDS] (chains only: --tree is refused): Pinocchio's reduced model of URDF, written by export_model.py, timed by
# $out.bin (built by benches/pinocchio/build.sh --native).
set -e
model="\$(mktemp)"
trap 'rm -f "\$model"' EXIT
"$python" "$here/export_model.py" "\$1" "\$2" "\$model"
"$out.bin" "\$model" "\$2" "\${3:-1}"
EOS
  chmod +x "$out"
  echo "built $out (and $out.bin) from $prefix's headers (Pinocchio $version, -march=native)"
  exit 0
fi
g++ -std=c++17 -O3 -DNDEBUG \
  -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION -DPINOCCHIO_WITH_URDFDOM "${defines[@]}" \
  -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
  -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
  -DBENCH_BUILD="\"Pinocchio $version, pip wheel (generic x86-64)\"" \
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  "$(dirname "$0")/bench.cpp" -o "$out" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
  -lpinocchio_default -lpinocchio_parsers -lboost_filesystem -lurdfdom_model -lconsole_bridge
echo "built $out against $prefix (Pinocchio $version)"

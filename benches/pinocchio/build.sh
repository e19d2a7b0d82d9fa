#!/usr/bin/env bash
# Builds benches/pinocchio/bench against the Pinocchio of a Python environment (`pip install
# pin==4.1.0 cmeel-eigen cmeel-urdfdom-headers`: its headers, its libraries, Eigen and the URDF
# headers). Usage: build.sh PYTHON [OUT]   (OUT defaults to benches/pinocchio/bench)
#
# The algorithms are those of the wheel's own libraries (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION),
# built for a generic x86-64 (SSE2): see README.md for why not -march=native from the headers.
set -euo pipefail
python="${1:?usage: build.sh PYTHON [OUT]}"
out="${2:-$(dirname "$0")/bench}"
prefix="$("$python" -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))')"
prefix="$(cd "$prefix" && pwd)"
version="$("$python" -c 'import pinocchio; print(pinocchio.__version__)')"
# The definitions of Pinocchio's CMake targets (lib/cmake/pinocchio/pinocchioTargets.cmake).
g++ -std=c++17 -O3 -DNDEBUG \
  -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION -DPINOCCHIO_WITH_URDFDOM \
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
  -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
  -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
  -DBENCH_BUILD="\"Pinocchio $version, pip wheel (generic x86-64)\"" \
  -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers" -I"$prefix/include/urdfdom" \
  "$(dirname "$0")/bench.cpp" -o "$out" \
  -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
  -lpinocchio_default -lpinocchio_parsers -lboost_filesystem -lurdfdom_model -lconsole_bridge
echo "built $out against $prefix (Pinocchio $version)"

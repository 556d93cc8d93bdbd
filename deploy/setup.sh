#!/usr/bin/env bash
# One entry point for a new machine (Debian 12, as root) and for CI:
#   bash deploy/setup.sh demo   install what is missing, build, run the demo
#   bash deploy/setup.sh test   install what is missing, build, run every test (ctest)
#   bash deploy/setup.sh deps   only install what is missing (Debian packages, test npm packages)
#   bash deploy/setup.sh build  install what is missing and build
# Environment: NEXTVIEW_BUILD_DIR (default build), NEXTVIEW_JOBS (default: all cores),
# CI=true turns compiler warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-}
case "$mode" in demo|test|deps|build) ;; *) echo "usage: bash deploy/setup.sh demo|test|deps|build" >&2; exit 2 ;; esac
shift || true

build_dir=${NEXTVIEW_BUILD_DIR:-build}
jobs=${NEXTVIEW_JOBS:-$(nproc)}

# 1. Debian packages: only the missing ones, from the one list in deploy/debian-packages.txt.
missing=()
while read -r pkg cmd _; do
  [ -n "$pkg" ] || continue
  if [ -n "${cmd:-}" ] && command -v "$cmd" >/dev/null 2>&1; then continue; fi
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
done < <(sed 's/#.*//' deploy/debian-packages.txt)
if [ ${#missing[@]} -gt 0 ]; then
  echo "nextview setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "nextview setup: these packages are missing and installing them needs root: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

install_npm_packages() {
  # Foxglove's readers, the independent decoders the wire tests check us against.
  # Node.js trusts only its bundled CAs; add the system's (a proxy's or company's CA installed
  # with update-ca-certificates then works for npm too).
  if [ -z "${NODE_EXTRA_CA_CERTS:-}" ] && [ -f /etc/ssl/certs/ca-certificates.crt ]; then
    export NODE_EXTRA_CA_CERTS=/etc/ssl/certs/ca-certificates.crt
  fi
  (cd tests/interop/js && npm ci --no-audit --no-fund --loglevel=error)
}
if [ "$mode" = deps ]; then
  install_npm_packages
  exit 0
fi

# 2. Configure and build (Release; warnings are errors under CI).
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DNEXTVIEW_WERROR=$werror
cmake --build "$build_dir" -j "$jobs"

# 3. Run.
case "$mode" in
  demo)
    exec "$build_dir/nextview" demo "$@"
    ;;
  test)
    install_npm_packages
    cd "$build_dir"
    exec ctest --output-on-failure --timeout 600 -j "$jobs" "$@"
    ;;
esac

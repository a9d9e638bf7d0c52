#!/usr/bin/env bash
# Installs exactly the Debian 12 packages that carenav's build, tests and
# evaluations need. Idempotent: when everything is present it changes nothing.
# Used by scripts/run-demo.sh, scripts/run-tests.sh and .ci/run.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkgconf git   # toolchain and build
  libeigen3-dev                       # linear algebra (core, estimation, planning)
  libopencv-dev                       # distance transforms, image I/O for maps and PNG reports
  libyaml-cpp-dev                     # configuration and map_server YAML
  libboost-dev                        # header-only utilities (lock-free building blocks)
  nlohmann-json3-dev                  # JSON summaries
  libccd-dev                          # convex collision tests (planning, later issues)
  libopenni2-dev                      # depth cameras (OpenNI2; its Dummy device in tests)
  libsystemd-dev                      # sd_notify / watchdog for the boot service
  libzstd-dev                         # MCAP chunk compression
  zlib1g-dev                          # gzip-compressed recorded laser scans
  systemd                             # systemd-analyze verify in the service tests
  clang libclang-rt-14-dev            # libFuzzer targets (fuzz preset)
  libgtest-dev libgmock-dev           # unit and integration tests
  libbenchmark-dev                    # microbenchmarks
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  echo "setup: done"
fi

# --- mcap-validate (tools/mcap-validate): node packages for the MCAP validator ctests ---
# Installs node/npm from Debian only when missing; runs `npm ci` only when
# node_modules is missing or older than the lockfile. Quiet when nothing to do.
mcap_validate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tools/mcap-validate"
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  mcap_sudo=""
  if [ "$(id -u)" -ne 0 ]; then mcap_sudo="sudo"; fi
  echo "setup: installing nodejs npm"
  $mcap_sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $mcap_sudo apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [ ! -d "$mcap_validate_dir/node_modules" ] ||
   [ "$mcap_validate_dir/package-lock.json" -nt "$mcap_validate_dir/node_modules" ]; then
  echo "setup: npm ci --prefix tools/mcap-validate"
  npm ci --prefix "$mcap_validate_dir" --no-audit --no-fund --loglevel=error >/dev/null
  touch "$mcap_validate_dir/node_modules"
fi
# --- end mcap-validate ---

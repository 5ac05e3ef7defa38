#!/usr/bin/env bash
# Installs every Debian 12 package ftc needs to build, test and report. Idempotent.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PACKAGES=(
  build-essential cmake ninja-build git pkg-config clang-format clang-tidy dpkg-dev
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libnlopt-dev libnlopt-cxx-dev libopenmpi-dev openmpi-bin
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless libssl-dev openssl
  cyclonedds-dev cyclonedds-tools
  iproute2 nftables procps openssh-server openssh-client python3 python3-matplotlib python3-numpy python3-jsonschema chromium
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
# Packages must not start services (openssh-server would start sshd): only the tests start
# the daemons they need, in their own network namespaces, and stop them.
policy=/usr/sbin/policy-rc.d
made_policy=0
if [ ! -e "$policy" ]; then
  printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null && $SUDO chmod 755 "$policy" && made_policy=1
fi
trap '[ "$made_policy" = 1 ] && $SUDO rm -f "$policy"' EXIT
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"

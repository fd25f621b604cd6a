#!/usr/bin/env bash
# The Debian packages cpgmlp needs beyond its Python packages: Mesa's OSMesa for offscreen
# rendering on the CPU (the robot picture, the gait videos). Everything else works without them.
# With --test, also Debian's chromium and its driver, for the report's headless-browser test.
# Run as root on Debian, it installs what is missing; otherwise it prints the one command to
# run and exits 0, and only rendering is unavailable. `make test`, `make smoke` and .ci/run call it.
set -euo pipefail

packages=(libosmesa6 libgl1 libglx-mesa0)
[[ ${1:-} == --test ]] && packages+=(chromium chromium-driver)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed' \
    || missing+=("$package")
done
((${#missing[@]})) || exit 0

if [[ $(id -u) == 0 ]] && command -v apt-get > /dev/null; then
  echo "system-packages: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
else
  echo "system-packages: rendering needs ${missing[*]}: run \`sudo apt-get install ${missing[*]}\`" >&2
fi

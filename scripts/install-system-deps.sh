#!/usr/bin/env bash
# System libraries that gmsh's wheel (libgmsh) and VTK's off-screen renderer load.
# They ship with the usual Debian image; a bare Debian needs them from apt.
# Installs only what is missing, so on a provisioned machine it costs nothing.
set -euo pipefail
pkgs=(libglu1-mesa libgl1 libegl1 libxcursor1 libxft2 libxinerama1 libxrender1 libfontconfig1 libgomp1)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "installing system packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

#!/bin/sh
# Install the Debian packages vislight needs when they are missing:
# Xvfb for the Qt views and tests, the xcb libraries Qt's platform plugin
# loads, Mesa's EGL/GL drivers for off-screen rendering, and python3-venv.
# Runs apt-get as root, or through sudo; otherwise says what to install.
set -eu

PKGS="xvfb xauth libxcb-icccm4 libxcb-keysyms1 libxcb-image0 libxcb-render-util0 libxcb-shape0
libxcb-xkb1 libxcb-cursor0 libxcb-randr0 libxcb-xfixes0 libxcb-sync1 libxcb-xinerama0 libxkbcommon0
libxkbcommon-x11-0 libfontconfig1 libdbus-1-3 libegl1 libgl1 libegl-mesa0 libglx-mesa0 libgl1-mesa-dri
glslang-tools spirv-tools"

if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "sysdeps: not a Debian system; make sure Xvfb, Qt's xcb libraries and Mesa EGL are installed" >&2
    exit 0
fi

missing=""
for p in $PKGS; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done
if ! python3 -c 'import ensurepip, venv' >/dev/null 2>&1; then
    ver=$(python3 -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
    missing="$missing python$ver-venv"
fi
[ -z "$missing" ] && exit 0

echo "sysdeps: installing missing Debian packages:$missing"
if [ "$(id -u)" = 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo"
else
    echo "sysdeps: run as root (or with sudo): apt-get install$missing" >&2
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
echo "sysdeps: done"

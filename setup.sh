#!/usr/bin/env bash
# Set up taperchain on Debian (as root): apt packages, a venv on the system
# Python with its site packages (so Debian's numpy, scipy, dolfinx are used),
# and the project installed editable into it. Idempotent; quick when done.
#
#   bash setup.sh            # everything this machine can have
#   TAPERCHAIN_REQUIRE_FEM=1 bash setup.sh   # fail (exit 3) without dolfinx >= 0.9
#
# FEM needs python3-dolfinx >= 0.9 (Debian 13). On an older Debian the FEM
# stack is not installed (an old dolfinx is never built on): set-up says so,
# records it in .venv/fem-unavailable, and the discrete tools still work.
set -euo pipefail
cd "$(dirname "$0")"
HERE=$(pwd)
VENV="$HERE/.venv"
STAMP="$VENV/.setup-stamp"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"

need_hash=$(cat setup.sh pyproject.toml | sha256sum | cut -c1-16)
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$need_hash" ] && "$VENV/bin/python" -c "import discrete, numba" 2>/dev/null; then
    echo "setup: already done ($VENV)"
    exit 0
fi

export DEBIAN_FRONTEND=noninteractive
APT_BASE=(python3-venv python3-pip python3-numpy python3-scipy python3-matplotlib python3-mpi4py
          openmpi-bin g++)
# run-time libraries of the gmsh and VTK wheels (offscreen rendering: OSMesa or EGL);
# installed where the release has them (names differ between Debian releases)
APT_RENDER=(libglu1-mesa libxcursor1 libxft2 libxinerama1 libxrender1 libosmesa6 libegl1 libgl1)
echo "setup: apt packages"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq "${APT_BASE[@]}" >/dev/null
render=()
for pkg in "${APT_RENDER[@]}"; do
    if apt-cache show "$pkg" >/dev/null 2>&1; then render+=("$pkg"); else echo "setup: no $pkg in this release (skipped)"; fi
done
[ ${#render[@]} -eq 0 ] || $SUDO apt-get install -y -qq "${render[@]}" >/dev/null

# ---- FEM stack: python3-dolfinx >= 0.9 only (Debian 13) ----
fem_msg=""
cand=$(apt-cache policy python3-dolfinx 2>/dev/null | awk '/Candidate:/ {print $2}')
ver=$(echo "${cand:-none}" | sed -E 's/^[0-9]+://; s/[-+~].*$//')
if [ -n "$cand" ] && [ "$cand" != "(none)" ] && dpkg --compare-versions "$ver" ge 0.9; then
    echo "setup: python3-dolfinx $cand"
    $SUDO apt-get install -y -qq python3-dolfinx >/dev/null
else
    fem_msg="FEM unavailable: this machine is Debian $(cat /etc/debian_version 2>/dev/null || echo '?') and apt offers python3-dolfinx ${cand:-none} (< 0.9); taperchain needs dolfinx 0.9 (Debian 13) and does not build on an older one. Discrete tools are installed; FEM work is blocked."
    echo "setup: $fem_msg" >&2
    if [ "${TAPERCHAIN_REQUIRE_FEM:-0}" = "1" ]; then exit 3; fi
fi

echo "setup: venv $VENV"
[ -x "$VENV/bin/python" ] || /usr/bin/python3 -m venv --system-site-packages "$VENV"
# Keep Debian's numpy (dolfinx is built against it): pin it for pip.
"$VENV/bin/python" -c "import numpy; print('numpy==' + numpy.__version__)" > "$VENV/constraints.txt"
PIP=("$VENV/bin/python" -m pip install -q --disable-pip-version-check -c "$VENV/constraints.txt")
"${PIP[@]}" "numba>=0.57" "pytest>=7" "gmsh>=4.11" "meshio>=5.3" "vtk>=9.4" "pyvista>=0.46"
"${PIP[@]}" --no-deps --config-settings editable_mode=compat -e "$HERE"
if [ -n "$fem_msg" ]; then echo "$fem_msg" > "$VENV/fem-unavailable"; else rm -f "$VENV/fem-unavailable"; fi
echo "$need_hash" > "$STAMP"
echo "setup: done"

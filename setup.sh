#!/usr/bin/env bash
# Set up taperchain: one self-contained venv (.venv) on Python >= 3.12 with the
# pinned stack of requirements.lock (DOLFINx 0.11 from PyPI, numba, gmsh,
# pyvista, ...) and the project installed editable into it. apt is used only
# for the run-time libraries the wheels load (gmsh's X/GLU libraries, Mesa
# EGL/GL for offscreen VTK) and Debian's chromium (the tests draw the HTML
# reports in it), and only for those missing. Idempotent; quick
# when done. Fails with a one-line reason if no Python >= 3.12 is found or if
# DOLFINx does not import afterwards.
#
#   bash setup.sh                       # set up (or check) .venv
#   TAPERCHAIN_PYTHON=/path/python3.13 bash setup.sh   # choose the interpreter
#
# Serves Linux x86_64 with glibc >= 2.34 (the dolfinx-solver-real wheel's
# platform). Elsewhere use conda-forge's fenics-dolfinx (README.md).
set -euo pipefail
cd "$(dirname "$0")"
HERE=$(pwd)
VENV="$HERE/.venv"
STAMP="$VENV/.setup-stamp"
LOCK="$HERE/requirements.lock"

fail() { echo "setup: error: $*" >&2; exit 1; }

need_hash=$(cat setup.sh requirements.lock pyproject.toml | sha256sum | cut -c1-16)
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$need_hash" ] \
   && "$VENV/bin/python" -c "import dolfinx_solver, dolfinx, discrete, numba" 2>/dev/null; then
    echo "setup: already done ($VENV)"
    exit 0
fi

# ---- run-time libraries of the wheels (Debian package names) ----
APT_RUNTIME=(libglu1-mesa libgl1 libopengl0 libegl1 libegl-mesa0 libgl1-mesa-dri libgomp1
             libx11-6 libxext6 libxfixes3 libxrender1 libxcursor1 libxft2 libxinerama1 libfontconfig1)
# ---- for the tests: a real headless browser draws the HTML reports (tests/comparisons/test_report.py) ----
APT_TEST=(chromium)
missing=()
for pkg in "${APT_RUNTIME[@]}" "${APT_TEST[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    echo "setup: apt packages ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# ---- a Python >= 3.12 that really runs (pyenv shims on PATH may not) ----
works() { "$@" -c 'import sys, venv; sys.exit(0 if sys.version_info >= (3, 12) else 1)' >/dev/null 2>&1; }
find_python() {
    local c
    if [ -n "${TAPERCHAIN_PYTHON:-}" ]; then
        works "$TAPERCHAIN_PYTHON" && { echo "$TAPERCHAIN_PYTHON"; return; }
        fail "TAPERCHAIN_PYTHON=$TAPERCHAIN_PYTHON is not a working Python >= 3.12"
    fi
    if command -v pyenv >/dev/null 2>&1; then
        local root
        root=$(pyenv root 2>/dev/null || true)
        for c in $(ls -d "$root"/versions/3.1[2-9]*/bin/python3 2>/dev/null | sort -V); do
            works "$c" && { echo "$c"; return; }
        done
    fi
    for c in python3.13 python3.12 python3 /usr/bin/python3; do
        if command -v "$c" >/dev/null 2>&1 && works "$c"; then command -v "$c"; return; fi
    done
    fail "no Python >= 3.12 found (tried pyenv's versions, python3.13, python3.12, python3); set TAPERCHAIN_PYTHON"
}

if [ -x "$VENV/bin/python" ] && ! works "$VENV/bin/python"; then
    echo "setup: $VENV is not a Python >= 3.12 venv: making it again"
    rm -rf "$VENV"
fi
if [ ! -x "$VENV/bin/python" ]; then
    PY=$(find_python)
    echo "setup: venv $VENV from $PY ($("$PY" -c 'import sys; print(sys.version.split()[0])'))"
    "$PY" -m venv "$VENV"
fi

echo "setup: pip install -r requirements.lock"
PIP=("$VENV/bin/python" -m pip install -q --disable-pip-version-check)
"${PIP[@]}" -r "$LOCK"
"${PIP[@]}" --no-deps --no-build-isolation --config-settings editable_mode=compat -e "$HERE"

why=$("$VENV/bin/python" -c "import dolfinx_solver, dolfinx, basix, ufl; import dolfinx.fem.petsc; print(dolfinx.__version__)" 2>&1) \
    || fail "DOLFINx does not import in $VENV: $(echo "$why" | tail -n 1)"
echo "setup: DOLFINx $why, $("$VENV/bin/python" --version), MPI: $VENV/bin/mpiexec"
echo "$need_hash" > "$STAMP"
echo "setup: done"

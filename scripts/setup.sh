#!/usr/bin/env bash
# nutshake set-up, idempotent: installs the missing Debian packages (debian-packages.txt) and a
# Python virtual environment in .venv with the pinned packages (environment.txt) and nutshake
# itself. A second call with nothing missing does nothing but check.
set -euo pipefail
cd "$(dirname "$0")/.."

# A Debian package counts as present when dpkg has it, or when what it brings is already there:
# an engine on PATH or named by NUTSHAKE_LIGGGHTS / NUTSHAKE_LAMMPS / NUTSHAKE_YADE (a cluster's
# environment modules), mpirun, a Python that makes virtual environments, ParaView's pvpython
# (for the snapshots' picture; optional) and a virtual display for it, or a display. Without root and
# without sudo, what is still missing is reported and the Python side is installed alone.
provided() {
  case "$1" in
    liggghts) command -v "${NUTSHAKE_LIGGGHTS:-liggghts}" >/dev/null 2>&1 ;;
    lammps) command -v "${NUTSHAKE_LAMMPS:-lmp}" >/dev/null 2>&1 ;;
    yade) command -v "${NUTSHAKE_YADE:-yade}" >/dev/null 2>&1 ;;
    openmpi-bin) command -v mpirun >/dev/null 2>&1 ;;
    python3-venv) "${PYTHON:-python3}" -c 'import ensurepip, venv' >/dev/null 2>&1 ;;
    python3-paraview) command -v pvpython >/dev/null 2>&1 ;;
    xvfb) command -v Xvfb >/dev/null 2>&1 || [[ -n "${DISPLAY:-}" ]] ;;
    *) return 1 ;;
  esac
}
# Root, or a sudo that needs no password: Debian packages can be installed.
rootless=0
if [[ "$(id -u)" -ne 0 ]] && ! { command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; }; then
  rootless=1
fi
missing=()
while read -r pkg _; do
  [[ -z "${pkg}" || "${pkg}" == \#* ]] && continue
  dpkg-query -W -f='${Status}' "${pkg}" 2>/dev/null | grep -q "install ok installed" && continue
  provided "${pkg}" && continue
  missing+=("${pkg}")
done < debian-packages.txt
if ((${#missing[@]})); then
  sudo=""
  if [[ "$(id -u)" -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
      sudo="sudo"
    else
      echo "nutshake setup: not root and no sudo: not installing ${missing[*]}; install them" \
           "or put the engines on PATH (or NUTSHAKE_LIGGGHTS=/path/to/liggghts ...);" \
           "installing the Python side only" >&2
      missing=()
    fi
  fi
fi
if ((${#missing[@]})); then
  echo "nutshake setup: installing Debian packages: ${missing[*]}"
  ${sudo} apt-get update -qq
  DEBIAN_FRONTEND=noninteractive ${sudo} apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

python="${PYTHON:-python3}"
"${python}" -c 'import sys; assert sys.version_info >= (3, 11), sys.version' \
  || { echo "nutshake setup: Python 3.11 or newer is needed (set PYTHON=...)" >&2; exit 1; }
stamp="$(cat environment.txt pyproject.toml | sha256sum | cut -d' ' -f1)"
if [[ ! -x .venv/bin/python || "$(cat .venv/.nutshake-stamp 2>/dev/null)" != "${stamp}" ]]; then
  echo "nutshake setup: installing Python packages into .venv"
  [[ -x .venv/bin/python ]] || "${python}" -m venv .venv
  .venv/bin/python -m pip install -q --disable-pip-version-check -r environment.txt
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -e .
  echo "${stamp}" > .venv/.nutshake-stamp
fi

# Without root or sudo, and no LAMMPS on PATH (or named by NUTSHAKE_LAMMPS), pip can bring one engine: the PyPI lammps package
# (LAMMPS 22 Jul 2025, with the GRANULAR package, and the MPICH it links) into .venv, where
# nutshake finds .venv/bin/lmp (engine: lammps). NUTSHAKE_PIP_LAMMPS=1 asks for it anyway,
# NUTSHAKE_PIP_LAMMPS=0 never.
if [[ "${NUTSHAKE_PIP_LAMMPS:-auto}" == 1 || ( "${NUTSHAKE_PIP_LAMMPS:-auto}" == auto \
      && "${rootless:-0}" == 1 ) ]] && ! provided lammps && [[ ! -x .venv/bin/lmp ]]; then
  echo "nutshake setup: installing LAMMPS from PyPI into .venv (lammps, mpich: no root needed)"
  .venv/bin/python -m pip install -q --disable-pip-version-check "lammps==2025.7.22.4.0" "mpich==5.0.2"
  echo "nutshake setup: .venv/bin/lmp is LAMMPS $(.venv/bin/lmp -h 2>/dev/null | grep -o '[0-9]* [A-Z][a-z][a-z] [0-9]*' | head -1): run with engine: lammps"
fi

#!/usr/bin/env bash
# nutshake set-up, idempotent: installs the missing Debian packages (debian-packages.txt) and a
# Python virtual environment in .venv with the pinned packages (environment.txt) and nutshake
# itself. A second call with nothing missing does nothing but check.
set -euo pipefail
cd "$(dirname "$0")/.."

missing=()
while read -r pkg _; do
  [[ -z "${pkg}" || "${pkg}" == \#* ]] && continue
  dpkg-query -W -f='${Status}' "${pkg}" 2>/dev/null | grep -q "install ok installed" || missing+=("${pkg}")
done < debian-packages.txt
if ((${#missing[@]})); then
  echo "nutshake setup: installing Debian packages: ${missing[*]}"
  sudo=""
  [[ "$(id -u)" -ne 0 ]] && sudo="sudo"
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

#!/usr/bin/env bash
# Installs what RoSi3D needs to build and test on Debian 12 (run as root; idempotent: installs
# only what is missing). Used by `make demo` and `make test`.
set -euo pipefail

need_pkgs=(
  g++ pkg-config
  # OpenCASCADE 7.6 for STEP/IGES import (the C++ bridge of crates/rosi_cad).
  libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev
  libocct-data-exchange-dev
  # The web app's front end (Vite build) and its browser tests (headless Chromium).
  chromium
)

missing=()
for p in "${need_pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: missing Debian packages: ${missing[*]}" >&2
    echo "install-deps: run as root, or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if ! command -v cargo >/dev/null 2>&1; then
  for d in "$HOME/.cargo/bin" /usr/local/cargo/bin; do
    [ -x "$d/cargo" ] && export PATH="$d:$PATH"
  done
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "install-deps: no Rust toolchain found (cargo). Install Rust (rustup) first." >&2
  exit 1
fi
# rapidchecker (PyPI, AGPL, called as an external tool only) checks the generated RAPID in the
# rosi_rapid tests; they look for it in this venv and skip with a note when it is missing.
venv="$HOME/.cache/rosi3d/venv"
if ! "$venv/bin/python" -m rapidchecker --help >/dev/null 2>&1; then
  if command -v python3 >/dev/null 2>&1 && python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "install-deps: installing rapidchecker into $venv"
    { python3 -m venv "$venv" && "$venv/bin/pip" install -q rapidchecker==0.1.5; } \
      || echo "install-deps: rapidchecker could not be installed; its tests will be skipped" >&2
  else
    echo "install-deps: python >= 3.11 not found; rapidchecker tests will be skipped" >&2
  fi
fi
# Node.js + npm for the front end (web/): Debian's nodejs/npm unless a Node.js is already there.
if ! command -v npm >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-deps: npm is missing; run as root, or: sudo apt-get install nodejs npm" >&2
    exit 1
  fi
  echo "install-deps: installing nodejs npm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi
# The front end's packages, exactly as locked (web/node_modules is git-ignored).
web_dir="$(dirname "$0")/../web"
if [ -f "$web_dir/package-lock.json" ] && \
   { [ ! -d "$web_dir/node_modules" ] || [ "$web_dir/package-lock.json" -nt "$web_dir/node_modules/.package-lock.json" ]; }; then
  echo "install-deps: npm ci in web/"
  (cd "$web_dir" && npm ci --no-audit --no-fund --loglevel=error)
fi
echo "install-deps: ok ($(cargo --version), node $(node --version))"

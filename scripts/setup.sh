#!/usr/bin/env bash
# Installs what Homeward's build and tests need on Debian 12 (as root), skipping whatever is
# already there, so a second run takes seconds. Called by scripts/run.sh and scripts/test.sh.
#   apt:    AVR cross compiler + libc, simavr (+ headers for the test harness), Chromium and
#           ChromeDriver for browser tests, sqlite3 (scripts/sqlx-prepare.sh), Direwolf (its
#           gen_packets and KISS TCP port in server/tests/tracker_direwolf.rs), python3-eccodes
#           (ECMWF's GRIB decoder for scripts/gfs_independent.py, server/tests/gfs_independent.rs)
#   rustup: wasm32 target, rustfmt and clippy on stable; the AVR firmware's pinned nightly
#           (firmware/avr/rust-toolchain.toml) + rust-src (-Zbuild-std)
#   cargo:  wasm-bindgen-cli, pinned to the wasm-bindgen version in Cargo.lock
#   npm:    frontend/package-lock.json (Leaflet, binaryen's wasm-opt)
#   pip:    pymavlink (independent MAVLink ground station in firmware tests)
set -euo pipefail
cd "$(dirname "$0")/.."
log() { echo "setup: $*"; }
die() { echo "setup: ERROR: $*" >&2; exit 1; }
export PATH="$HOME/.cargo/bin:/usr/local/bin:$PATH"
export DEBIAN_FRONTEND=noninteractive

WASM_BINDGEN_VERSION=$(awk '/^name = "wasm-bindgen"$/ {getline; gsub(/[^0-9.]/, ""); print; exit}' Cargo.lock)
PYMAVLINK_VERSION=2.4.50

# ---- Debian packages
APT_PKGS=(gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev pkg-config gcc
          chromium chromium-driver sqlite3 direwolf python3-eccodes)
command -v node >/dev/null && command -v npm >/dev/null || APT_PKGS+=(nodejs npm)
missing=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || die "missing Debian packages (${missing[*]}); run as root or install them"
  log "apt-get install ${missing[*]}"
  apt-get update -qq || die "apt-get update failed"
  apt-get install -y -q "${missing[@]}" >/dev/null || die "apt-get install ${missing[*]} failed"
fi

# ---- Rust toolchains
command -v rustup >/dev/null || die "rustup not found: install Rust with rustup first"
if [ ! -d "$(rustc +stable --print sysroot)/lib/rustlib/wasm32-unknown-unknown/lib" ]; then
  log "rustup target add wasm32-unknown-unknown"
  rustup target add --toolchain stable wasm32-unknown-unknown >/dev/null
fi
# The firmware's pinned nightly (firmware/avr/rust-toolchain.toml) with rust-src for -Zbuild-std.
AVR_NIGHTLY=$(sed -n 's/^channel = "\(.*\)"$/\1/p' firmware/avr/rust-toolchain.toml)
[ -n "$AVR_NIGHTLY" ] || die "cannot read the channel from firmware/avr/rust-toolchain.toml"
if [ ! -d "$(rustc "+$AVR_NIGHTLY" --print sysroot 2>/dev/null)/lib/rustlib/src/rust/library/core" ]; then
  log "rustup toolchain install $AVR_NIGHTLY (rust-src)"
  rustup toolchain install "$AVR_NIGHTLY" --profile minimal --component rust-src >/dev/null \
    || die "rustup toolchain install $AVR_NIGHTLY failed"
fi
# rustfmt and clippy on stable: scripts/test.sh checks formatting and lints.
for c in rustfmt clippy; do
  if ! rustup component list --toolchain stable --installed 2>/dev/null | grep -q "^$c"; then
    log "rustup component add $c (stable)"
    rustup component add --toolchain stable "$c" >/dev/null || die "rustup component add $c failed"
  fi
done

# ---- wasm-bindgen-cli, same version as the library in Cargo.lock
[ -n "$WASM_BINDGEN_VERSION" ] || die "cannot read the wasm-bindgen version from Cargo.lock"
if [ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen $WASM_BINDGEN_VERSION" ]; then
  log "cargo install wasm-bindgen-cli $WASM_BINDGEN_VERSION (a few minutes, once)"
  # Its own lock file names a crate version the registry may not serve: fall back to a fresh resolve.
  cargo +stable install -q wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --locked 2>/dev/null \
    || cargo +stable install -q --force wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" \
    || die "cargo install wasm-bindgen-cli $WASM_BINDGEN_VERSION failed"
fi

# ---- npm packages of the console
if [ ! -f frontend/node_modules/.package-lock.json ] || ! cmp -s frontend/package-lock.json frontend/node_modules/.homeward-lock; then
  log "npm ci (frontend)"
  (cd frontend && npm ci --no-audit --no-fund --loglevel=error >/dev/null) || die "npm ci in frontend/ failed"
  cp frontend/package-lock.json frontend/node_modules/.homeward-lock
fi

# ---- Python: pymavlink as an independent MAVLink implementation for tests
if ! python3 -c "import pymavlink" 2>/dev/null; then
  log "pip install pymavlink==$PYMAVLINK_VERSION"
  python3 -m pip install -q "pymavlink==$PYMAVLINK_VERSION" || die "pip install pymavlink failed"
fi
log "ok"

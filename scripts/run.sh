#!/usr/bin/env bash
# Installs what is missing, builds the console and the server, and serves on
# http://127.0.0.1:8080/ with the flight store in ./data. With no --tracker, a demo flight
# is generated and read through a pseudo-terminal. Extra arguments go to `homeward`
# (e.g. --tracker /dev/ttyUSB0:9600, --bind 0.0.0.0:8080, --data-dir DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build-frontend.sh
export PATH="$HOME/.cargo/bin:$PATH"
exec cargo +stable run -q -p homeward-server --bin homeward -- --static-dir static "$@"

#!/usr/bin/env bash
# Regenerates .sqlx/ (the offline query data sqlx's macros check against) after a query or
# a migration changed. Needs only sqlite3: the schema comes from migrations/ as at run time.
set -euo pipefail
cd "$(dirname "$0")/.."
db=$(mktemp -d)/prepare.sqlite
for m in migrations/*.sql; do sqlite3 "$db" < "$m"; done
rm -rf .sqlx && mkdir .sqlx
cargo clean -p homeward-server -q
SQLX_OFFLINE=false DATABASE_URL="sqlite://$db" SQLX_OFFLINE_DIR="$PWD/.sqlx" cargo check -p homeward-server --all-targets -q
echo "sqlx-prepare: $(ls .sqlx | wc -l) queries in .sqlx/"

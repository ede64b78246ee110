#!/usr/bin/env bash
# Fuzzes every decoder and parser (issue 16 item 9) with cargo-fuzz (libFuzzer, nightly):
# each target in fuzz/ runs for SECONDS (default 180) with one job, seeded with the real
# captures in ../shared/data (read in place, copied into a git-ignored corpus under
# target/fuzz/corpus/). A crash stops the script and leaves the input in
# target/fuzz/artifacts/<target>/; keep it as an ordinary test in the crate it broke.
# Not part of scripts/test.sh. Needs: rustup toolchain nightly, cargo install cargo-fuzz.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
seconds="${1:-180}"
shift || true
shared="${HOMEWARD_SHARED_DATA:-$(pwd)/../shared/data}"
work="$(pwd)/target/fuzz"
all=(nmea mavlink_server aprs_tnc2 aprs_kiss ukhas json_sources firmware_link firmware_gps
     scenario_toml wind_text grib2 import)
targets=("${@:-${all[@]}}")

# Seeds per target: files of the shared data whose format it reads. A target whose first
# input byte is a selector or piece size gets each seed with a zero byte in front.
seeds() {
  case "$1" in
    nmea|firmware_gps) echo "$shared"/flights/*.nmea "$shared"/nmea/*/* ;;
    aprs_tnc2) echo "$shared"/aprs/*.txt ;;
    ukhas) echo "$shared"/ukhas/*.txt ;;
    json_sources) echo "$shared"/nmea/receivers-gpsd/* "$shared"/tawhiri/*.json ;;
    scenario_toml) echo planner/scenarios/*.toml ;;
    wind_text) echo "$shared"/wind/*.txt planner/scenarios/*.csv "$shared"/flights/*.nmea ;;
    grib2) echo "$shared"/grib/*.grib2 ;;
    import) echo "$shared"/flights/* "$shared"/aprs/*.txt "$shared"/ukhas/* ;;
    *) ;;
  esac
}

mkdir -p "$work/corpus"
cargo +nightly fuzz build --fuzz-dir fuzz -s none --target-dir "$work/build"
for t in "${targets[@]}"; do
  corpus="$work/corpus/$t"
  mkdir -p "$corpus" "$work/artifacts/$t"
  for f in $(seeds "$t"); do
    [ -f "$f" ] || continue
    # Large captures are cut: libFuzzer mutates small inputs best (GRIB2 files stay whole).
    name="$(basename "$f")"
    [ "$t" = grib2 ] && max=$((8 << 20)) || max=8192
    head -c "$max" "$f" > "$corpus/$name"
    { printf '\0'; head -c $((max - 1)) "$f"; } > "$corpus/0-$name"
  done
  echo "== $t: ${seconds} s, one job"
  [ "$t" = grib2 ] && max=$((8 << 20)) || max=8192
  # One process, one job (no -jobs: that would fork workers and log to fuzz-N.log).
  # A crash is a new file in the artifacts: older ones (kept there after their fix) are not.
  stamp="$work/artifacts/$t.start"
  touch "$stamp"
  cargo +nightly fuzz run --fuzz-dir fuzz -s none --target-dir "$work/build" "$t" "$corpus" -- \
    -max_total_time="$seconds" -max_len="$max" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$work/artifacts/$t/" -print_final_stats=1 2>&1 \
    | grep -E "^(#[0-9]+ +(INITED|DONE)|stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb)|==[0-9]+==|SUMMARY|thread .* panicked|Test unit written|.*deadly signal)" || true
  new="$(find "$work/artifacts/$t" -type f -newer "$stamp")"
  [ -z "$new" ] || { echo "$t: crash: $new" >&2; exit 1; }
done

#!/usr/bin/env bash
# Builds the autopilot for both chips and the simavr harness, then prints the budgets:
# flash and static SRAM (avr-size), the stack peak and the guidance-step cycle count, both
# measured in the emulator over sim/bench-nmea.txt (an ascent) and sim/bench-descent-nmea.txt
# (a descent under canopy, booted from sim/bench-descent-eeprom.bin into SPIRAL).
# Outputs: target/firmware/homeward-atmega2560.elf, homeward-atmega1280.elf, simavr-harness
# (relative to the repository root). Exits non-zero on any failure or a blown 1280 budget.
# FORCE_DEBIAN_RUST=1 skips the rustup nightly route (the pinned one in rust-toolchain.toml).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/target/firmware"
mkdir -p "$out"

# Route: rustup's pinned nightly (rust-toolchain.toml here) with rust-src (preferred), else
# Debian rustc-web with RUSTC_BOOTSTRAP.
nightly=$(sed -n 's/^channel = "\(.*\)"$/\1/p' "$here/rust-toolchain.toml")
if [ -z "${FORCE_DEBIAN_RUST:-}" ] &&
  [ -d "$(rustc "+$nightly" --print sysroot 2>/dev/null)/lib/rustlib/src/rust/library/core" ]; then
  cargo_cmd=(cargo "+$nightly")
  route="rustup $nightly"
elif [ -x /usr/bin/rustc ] && [ -d /usr/lib/rustlib/src/rust/library/core ]; then
  cargo_cmd=(env RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc RUSTC_BOOTSTRAP=1 /usr/bin/cargo)
  route="Debian rustc-web (RUSTC_BOOTSTRAP)"
else
  echo "firmware: no AVR-capable Rust: run 'rustup toolchain install $nightly --component rust-src'" \
    "or 'apt-get install rustc-web cargo-web rust-web-src'" >&2
  exit 1
fi
echo "firmware: building with $route"

for mcu in atmega2560 atmega1280; do
  # One target dir per chip: the rustflags differ, so sharing one would rebuild every time.
  (cd "$here" && "${cargo_cmd[@]}" build --release --quiet \
      --config "build.rustflags=[\"-C\",\"target-cpu=$mcu\"]" \
      --target-dir "$here/target/$mcu")
  elf="$here/target/$mcu/avr-none/release/homeward-avr.elf"
  if ! cmp -s "$elf" "$out/homeward-$mcu.elf"; then cp "$elf" "$out/homeward-$mcu.elf"; fi
done

# No function may read arguments passed on the stack: the AVR back end addresses them as if
# the return address took 2 bytes, and on the ATmega2560 (3-byte PC) it takes 3, so such a
# function reads garbage (issue 11: a wrong cos(latitude), or a crash). A load Y+k above the
# frame (≤ 63 B, set up by `sbiw r28`) and the saved registers is such a read.
stack_args='
/^[0-9a-f]+ <.*>:$/ { fn = $2; pushes = 0; frame = 0; st = 0; next }
st == 0 && /\tpush\t/ { pushes++; next }
st == 0 && /\tin\tr29, 0x3e/ { st = 1; next }
st == 1 {
  st = 2
  if ($0 ~ /\tsbiw\tr28, 0x/) frame = hex($NF)
  else if ($0 ~ /\tsubi\tr28, /) st = 3
}
st == 2 && /\tldd\t.*Y\+[0-9]+/ {
  k = $0; sub(/.*Y\+/, "", k); sub(/[^0-9].*/, "", k)
  if (k + 0 > frame + pushes && !(fn in seen)) { seen[fn] = 1; print fn }
}
function hex(s,   i, v) {
  v = 0; s = tolower(s); sub(/^0x/, "", s)
  for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
  return v
}'
for mcu in atmega2560 atmega1280; do
  bad="$(avr-objdump -d "$out/homeward-$mcu.elf" | awk "$stack_args")"
  if [ -n "$bad" ]; then
    echo "firmware: $mcu: these read arguments from the stack (misread on the ATmega2560):" $bad >&2
    exit 1
  fi
done

harness="$out/simavr-harness"
if [ ! -x "$harness" ] || [ "$here/../sim/harness.c" -nt "$harness" ]; then
  # shellcheck disable=SC2046
  gcc -O2 -Wall -o "$harness" "$here/../sim/harness.c" $(pkg-config --cflags --libs simavr)
fi

# Budgets (hard limits from issue 5, checked on the ATmega1280 build).
flash_max=65536
sram_max=4096
step_max_cycles=32000 # 2 ms at 16 MHz
status=0
printf '%-11s %10s %16s %12s %18s %15s\n' chip "flash (B)" "static SRAM (B)" "stack (B)" "step median (cyc)" "step max (cyc)"
for mcu in atmega2560 atmega1280; do
  elf="$out/homeward-$mcu.elf"
  # avr-size (Berkeley): flash = text + data (initialisers live in flash), static SRAM = data + bss.
  read -r text data bss _ < <(avr-size "$elf" | awk 'NR == 2')
  flash=$((text + data))
  sram=$((data + bss))
  run="$("$harness" "$mcu" "$elf" 6 --gps "$here/../sim/bench-nmea.txt")"
  descent="$("$harness" "$mcu" "$elf" 30 --gps "$here/../sim/bench-descent-nmea.txt" \
    --eeprom-in "$here/../sim/bench-descent-eeprom.bin")"
  steps="$(printf '%s\n%s\n' "$run" "$descent" | awk '$1 == "step" { print $3 }' | sort -n)"
  stack="$(echo "$run" | awk '$1 == "end" { for (i = 1; i <= NF; i++) if ($i ~ /^stack_peak=/) { sub("stack_peak=", "", $i); print $i } }')"
  if [ -z "$steps" ]; then
    echo "firmware: no guidance step was timed on $mcu (marker pin PC0 never pulsed)" >&2
    exit 1
  fi
  n=$(echo "$steps" | wc -l)
  median=$(echo "$steps" | sed -n "$(((n + 1) / 2))p")
  max=$(echo "$steps" | tail -n 1)
  printf '%-11s %10d %16d %12d %18d %15d   (%d steps; max %.3f ms at 16 MHz)\n' \
    "$mcu" "$flash" "$sram" "$stack" "$median" "$max" "$n" "$(awk "BEGIN { print $max / 16000 }")"
  if [ "$mcu" = atmega1280 ]; then
    if [ "$flash" -gt "$flash_max" ]; then echo "firmware: flash $flash B > $flash_max B budget" >&2; status=1; fi
    if [ "$sram" -gt "$sram_max" ]; then echo "firmware: static SRAM $sram B > $sram_max B budget" >&2; status=1; fi
    if [ "$max" -gt "$step_max_cycles" ]; then echo "firmware: guidance step $max cycles > $step_max_cycles" >&2; status=1; fi
    if [ $((sram + stack)) -gt 8192 ]; then echo "firmware: static SRAM + stack peak $((sram + stack)) B > 8 KiB" >&2; status=1; fi
  fi
done
exit $status

#!/usr/bin/env bash
# Figures of the onboard step on the emulated STM32F405 (docs/performance.md, "Onboard"):
# flash and RAM (arm-none-eabi-size), stack high-water mark (painting), emulated instructions per
# step (SysTick under QEMU -icount shift=0: instructions = ticks / 0.168), time at 168 MHz, and the
# agreement figures, for the README's certified mission, against the issue's targets.
# Usage: bench/firmware_figures.sh [BUILD_DIR]   (default: build; runs `ctest -L firmware` there
# unless BUILD_DIR/firmware/summary.json is newer than the ELF). Set OPT=-Os (or -O3) to rebuild
# the firmware with another optimisation level into BUILD_DIR/firmware/arm$OPT and fly it again.
set -euo pipefail
build="${1:-build}"
fw="$build/firmware"
here="$(cd "$(dirname "$0")/.." && pwd)"
if [ ! -f "$fw/summary.json" ] || [ "$fw/arm/tw_fly.elf" -nt "$fw/summary.json" ]; then
  (cd "$build" && ctest -L firmware --output-on-failure) >/dev/null
fi
arm="$fw/arm"
log="$fw/emulated.log"
if [ -n "${OPT:-}" ]; then
  arm="$fw/arm$OPT"
  log="$fw/emulated$OPT.log"
  cmake -DSOURCE_DIR="$here" -DBUILD_DIR="$arm" -DEXPORT_DIR="$fw/export" -DEIGEN_DIR=/usr/include/eigen3 \
        -DTOOLCHAIN="$here/cmake/arm-none-eabi.cmake" -DOPTIMIZE="$OPT" -P "$here/tests/firmware/build_firmware.cmake" >/dev/null
  qemu-system-arm -M netduinoplus2 -nographic -monitor none -chardev "file,id=sh,path=$log" \
    -semihosting-config enable=on,target=native,chardev=sh -icount shift=0 -kernel "$arm/tw_fly.elf"
fi
read -r text data bss _ < <(arm-none-eabi-size "$arm/tw_fly.elf" | tail -1)
tables=$(arm-none-eabi-nm -S --size-sort "$arm/tw_fly.elf" | awk '$4 ~ /^tw_/ && ($3=="R" || $3=="r") {s += strtonum("0x"$2)} END {print s+0}')
read -r samples stack stack_reserved < <(awk '$1=="E"{print $2, $3, $4}' "$log")
awk -v text="$text" -v data="$data" -v bss="$bss" -v tables="$tables" -v stack="$stack" -v sres="$stack_reserved" \
    -v samples="$samples" -v opt="${OPT:--O2}" '
  $1=="S" { t[++n] = $NF / 0.168; it[n] = $5; if ($5 > itmax) itmax = $5 }
  END {
    asort(t); med = t[int((n + 1) / 2)]; p90 = t[int(0.9 * n + 0.5)]; mx = t[n];
    flash = text + data; ram = data + bss + stack;
    printf "onboard step, STM32F405 (QEMU netduinoplus2, -icount shift=0), %s, %d samples\n", opt, samples;
    printf "  flash      %7d B  (code+rodata %d, .data %d; design+reference tables %d)   target <= 131072  %s\n", flash, text, data, tables, flash <= 131072 ? "ok" : "MISSED";
    printf "  RAM        %7d B  (.data %d + .bss %d + stack high-water %d of %d reserved)   target <= 32768  %s\n", ram, data, bss, stack, sres, ram <= 32768 ? "ok" : "MISSED";
    printf "  heap       0 calls (link fails on any malloc/calloc/realloc/free reference)\n";
    printf "  instr/step median %.0f, p90 %.0f, max %.0f   target max <= 300000  %s\n", med, p90, mx, mx <= 300000 ? "ok" : "MISSED";
    printf "  at 168 MHz (1 instruction/cycle, lower bound): median %.3f ms, max %.3f ms of the 40 ms period\n", med / 168e3, mx / 168e3;
    printf "  QP iterations max %d\n", itmax;
  }' "$log"
if [ -z "${OPT:-}" ] && command -v python3 >/dev/null; then
  /usr/bin/python3 - "$fw/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("  agreement: host float bitwise equal %s (max rel diff x %.2g, u %.2g); double TubeMpc max diff u %.2g, (xbar0, ubar0) %.2g"
      % (s["bitwise_equal_to_host"], s["host_float_max_rel_diff_x"], s["host_float_max_rel_diff_u"], s["double_max_diff_u"], s["double_max_diff_qp"]))
print("  closed loop: %d unusable, %d state violations, %d saturations, %d tube exits (max excess %.2g)"
      % (s["unusable_steps"], s["state_violations"], s["input_saturations"], s["tube_exits"], s["tube_max_excess"]))
PY
fi

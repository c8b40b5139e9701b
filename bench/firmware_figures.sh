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
tables=0
while read -r _ size kind name; do
  case "$kind:$name" in  # the exported tables (const data, in the flash .text output section)
    [TtRr]:tw_init | [TtRr]:tw_step | [TtRr]:tw_last_info | [TtRr]:tw_reset) ;;
    [TtRr]:tw_*) tables=$((tables + 16#$size)) ;;
  esac
done < <(arm-none-eabi-nm -S "$arm/tw_fly.elf")
read -r samples flights stack stack_reserved < <(awk '$1=="E"{print $2, $3, $4, $5}' "$log")
flash=$((text + data)); ram=$((data + bss + stack))
echo "onboard step, STM32F405 (QEMU netduinoplus2, -icount shift=0), ${OPT:--O2}, $samples samples x $flights flights"
echo "  flash      $flash B  (code+rodata $text, .data $data; design+reference tables $tables)   target <= 131072: $([ $flash -le 131072 ] && echo ok || echo MISSED)"
echo "  RAM        $ram B  (.data $data + .bss $bss + stack high-water $stack of $stack_reserved reserved)   target <= 32768: $([ $ram -le 32768 ] && echo ok || echo MISSED)"
echo "  heap       0 calls (the link fails on any malloc/calloc/realloc/free reference)"
for f in $(seq 0 $((flights - 1))); do
  awk -v f="$f" '$1=="S" && $2==f { t[++n] = $NF / 0.168; if ($6 > itmax) itmax = $6 }
    END {
      n2 = n; for (i = 2; i <= n; ++i) { v = t[i]; j = i - 1; while (j >= 1 && t[j] > v) { t[j + 1] = t[j]; --j } t[j + 1] = v } med = t[int((n + 1) / 2)]; mx = t[n];
      printf "  flight %d: instructions/step median %.0f, max %.0f (target max <= 300000: %s); at 168 MHz and 1 instruction/cycle: median %.3f ms, max %.3f ms of the 40 ms period; QP iterations max %d\n",
             f, med, mx, mx <= 300000 ? "ok" : "MISSED", med / 168e3, mx / 168e3, itmax;
    }' "$log"
done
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

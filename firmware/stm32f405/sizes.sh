# Sourced by check.sh and report.sh. `sizes ELF` prints two numbers, in bytes: the flash image,
# every section the loader writes (the vector table, code, constants and the initial values
# of .data: objdump's LOAD flag), and the statics in RAM (every allocated section at
# 0x2000_0000 and up: .data, .bss, .uninit).
sizes() {
  local flash=0 ram=0 size="" vma=0 line
  while read -r line; do
    # shellcheck disable=SC2086
    set -- $line
    if [[ ${1:-} =~ ^[0-9]+$ && $# -ge 4 ]]; then
      size=$((16#$3)) vma=$((16#$4))
    elif [ -n "$size" ]; then
      [[ $line == *LOAD* ]] && flash=$((flash + size))
      [[ $line == *ALLOC* ]] && [ "$vma" -ge $((0x20000000)) ] && ram=$((ram + size))
      size=""
    fi
  done < <(arm-none-eabi-objdump -h "$1")
  echo "$flash $ram"
}

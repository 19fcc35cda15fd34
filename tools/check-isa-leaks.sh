#!/usr/bin/env bash
# Checks that code compiled for the AVX-512 and AVX2 kernel backends (nets/avx512, nets/avx2)
# cannot reach generic code, so one binary runs on any x86-64 (nets/backend.h says how it
# could: an inline function or template instantiated in a backend source, whose copy the
# linker keeps for every caller).
#
# Usage: tools/check-isa-leaks.sh NETS_OBJECT_DIR [BINARY]
#   NETS_OBJECT_DIR: the build's nets/CMakeFiles/alvinn_nets.dir. Every symbol a backend
#     object exports must be a plain (not weak, not inline) function of its backend's
#     namespace: no object of a backend can lend code to another object.
#   BINARY (only for a build whose generic code targets baseline x86-64, i.e. without
#     ALVINN_NATIVE or an -march in CMAKE_CXX_FLAGS): no function of the linked binary with
#     external linkage outside the backends' namespaces may use instructions beyond
#     baseline x86-64 (VEX/EVEX encodings, ymm/zmm/mask registers, BMI, SSE3-SSE4.2, ...).
# Exits non-zero, listing each offender.
set -euo pipefail
objects="${1:?usage: check-isa-leaks.sh NETS_OBJECT_DIR [BINARY]}"
binary="${2:-}"
backend_ns='^alvinn::nets::(avx512|avx2)::'
status=0

shopt -s nullglob
backend_objects=("$objects"/avx512/*.o "$objects"/avx2/*.o)
if ((${#backend_objects[@]} == 0)); then
  echo "check-isa-leaks: no backend objects under $objects" >&2
  exit 1
fi
for o in "${backend_objects[@]}"; do
  # nm: "ADDRESS TYPE NAME"; lower-case types are local, except weak ones (w, v) and unique (u).
  while read -r type name; do
    if [[ "$type" =~ ^[TDBR]$ && "$name" =~ $backend_ns ]]; then continue; fi
    # The exception-handling personality pointer (data, libstdc++'s own routine) that an
    # object with landing pads carries, e.g. under ASan: no code of the backend.
    if [[ "$type" == V && "$name" == DW.ref.__gxx_personality_v0 ]]; then continue; fi
    echo "check-isa-leaks: $(basename "$o") exports '$name' (nm type $type):" \
      "backend objects may export only their own functions" >&2
    status=1
  done < <(nm -C --defined-only "$o" | awk '$2 !~ /^[tdbrn]$/ { t = $2; $1 = ""; $2 = ""; sub(/^  /, ""); print t, $0 }')
done

if [[ -n "$binary" ]]; then
  # Functions with external linkage (global or weak), by start address.
  # Then every instruction of each: flag VEX/EVEX mnemonics (v...), vector registers beyond
  # xmm, mask registers, and the non-SSE2 instructions compilers emit.
  report=$(
    {
      nm --defined-only "$binary" | awk '$2 ~ /^[TWVi]$/ { print "SYM", $1 }'
      objdump -d --no-show-raw-insn -C "$binary"
    } | awk -v backend="$backend_ns" '
      $1 == "SYM" { external[sprintf("%016s", $2)] = 1; next }
      /^[0-9a-f]+ <.*>:$/ {
        addr = sprintf("%016s", $1)
        name = $0; sub(/^[0-9a-f]+ </, "", name); sub(/>:$/, "", name)
        checking = (addr in external) && name !~ backend
        next
      }
      checking && /^ *[0-9a-f]+:\t/ {
        split($0, parts, "\t"); insn = parts[2]; mnemonic = insn; sub(/ .*/, "", mnemonic)
        if (mnemonic ~ /^v/ && mnemonic !~ /^ver[rw]$/ || insn ~ /%[yz]mm|%k[0-7]/ ||
            mnemonic ~ /^(andn|bextr|blsi|blsmsk|blsr|bzhi|mulx|pdep|pext|rorx|sarx|shlx|shrx|lzcnt|tzcnt|movbe|popcnt|crc32)$/ ||
            mnemonic ~ /^(pshufb|palignr|phadd|phsub|pmaddubsw|pmulhrsw|pabs|psign|pblend|blendv?p|pmins[bd]|pmaxs[bd]|pminu[wd]|pmaxu[wd]|pmulld|pmuldq|ptest|round[ps][sd]|insertps|extractps|pextr[bdq]|pinsr[bdq]|pmov[sz]x|dpp[sd]|packusdw|pcmpeqq|pcmpgtq|pcmp[ei]str|lddqu|movddup|movs[hl]dup|hadd|hsub|addsub)/) {
          if (!(name in seen)) { seen[name] = 1; print name ": " insn }
        }
      }'
  )
  if [[ -n "$report" ]]; then
    echo "check-isa-leaks: functions of generic code in $binary use instructions beyond" \
      "baseline x86-64 (each with its first such instruction):" >&2
    echo "$report" >&2
    status=1
  fi
fi

if ((status == 0)); then
  echo "check-isa-leaks: ${#backend_objects[@]} backend objects${binary:+ and $binary}: clean"
fi
exit "$status"

#!/usr/bin/env python3
"""Stack frame of every function in a Cortex-M ELF, read from its disassembly.

A frame is what the prologue reserves: `push`/`stmdb sp!` (4 bytes a register), `vpush`
(8 bytes a d register, 4 an s register) and `sub sp` (an immediate, or a register loaded by
movw/movt just before). Prints the largest frames, largest first.

  python3 frames.py ELF [--top K] [--limit BYTES]

With --limit, exits 1 when any frame is larger (the CI check).
"""
import re
import subprocess
import sys


def regs(spec):
    n = 0
    for part in spec.split(","):
        part = part.strip()
        m = re.fullmatch(r"([rsd])(\d+)-[rsd](\d+)", part)
        n += int(m.group(3)) - int(m.group(2)) + 1 if m else 1
    return n


def frames(elf):
    out = subprocess.run(
        ["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", elf],
        check=True, capture_output=True, text=True).stdout
    result, name, seen, size, movs = {}, None, 0, 0, {}
    for line in out.splitlines():
        head = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if head:
            if name is not None:
                result[name] = max(result.get(name, 0), size)
            name, seen, size, movs = head.group(1), 0, 0, {}
            continue
        ins = re.match(r"^\s*[0-9a-f]+:\s+(\S+)\s*(.*)$", line)
        if not ins or name is None or seen >= 16:
            continue
        seen += 1
        op, args = ins.group(1), ins.group(2).split("@")[0].split(";")[0].strip()
        if op.startswith("push") or (op.startswith("stmdb") and args.startswith("sp!")):
            size += 4 * regs(args[args.index("{") + 1:args.index("}")])
        elif op.startswith("vpush"):
            spec = args[args.index("{") + 1:args.index("}")]
            size += (8 if "d" in spec else 4) * regs(spec)
        elif op.startswith(("movw", "movt", "mov.w")):
            m = re.fullmatch(r"(\w+), #(\d+)", args)
            if m:
                v = int(m.group(2))
                movs[m.group(1)] = (movs.get(m.group(1), 0) & 0xFFFF) | (v << 16) if op.startswith("movt") else v
        elif op.startswith(("sub", "subw")) and args.startswith("sp"):
            m = re.search(r"#(\d+)$", args)
            if m:
                size += int(m.group(1))
            else:
                r = args.split(",")[-1].strip()
                size += movs.get(r, 0)
    if name is not None:
        result[name] = max(result.get(name, 0), size)
    return result


def main():
    elf = sys.argv[1]
    top = int(sys.argv[sys.argv.index("--top") + 1]) if "--top" in sys.argv else 8
    limit = int(sys.argv[sys.argv.index("--limit") + 1]) if "--limit" in sys.argv else None
    f = sorted(frames(elf).items(), key=lambda kv: -kv[1])
    for name, size in f[:top]:
        print(f"{size} {name[:110]}")
    if limit is not None and f and f[0][1] > limit:
        print(f"largest frame {f[0][1]} bytes > {limit}", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()

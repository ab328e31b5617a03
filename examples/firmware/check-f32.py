#!/usr/bin/env python3
"""No double-precision work in the f32 step of the firmware example.

Reads `llvm-objdump -d -r` of the firmware's thumbv7em-none-eabihf objects
(the firmware crate, fsmc-runtime, libm) and walks the call graph from the
f32 step (`single::control_step_f32`): every function it can reach by a
direct call or tail call. Fails when any of them

* executes a double-precision FPU instruction (a mnemonic with `.f64`,
  among them the promotions `vcvt.f64.f32` / `vcvt.f32.f64`) — saving the
  callee-saved registers (`vpush {d8-d15}`) is no arithmetic and is allowed;
* calls a soft-float double routine (`__aeabi_d*`, `__aeabi_f2d`,
  `__aeabi_d2f`, `__aeabi_*2d`, `__adddf3`-style `*df*` names);
* calls a double libm function (any `libm::math::*` but the single-precision
  ones it is allowed: `sqrtf`, which is integer arithmetic or `vsqrt.f32`).

Usage: check-f32.py [--root NAME] OBJDUMP_TEXT...   (prints the reached
functions; exit 1 on a finding, 2 when the root is not found; `--root`
starts elsewhere, e.g. at the f64 step, which must fail). See
docs/precision.md.
"""
import re
import sys

ROOT = "control_step_f32"
HEADER = re.compile(r"^[0-9a-f]+ <(?P<name>[^>]+)>:$")
RELOC = re.compile(r"R_ARM_THM_(?:CALL|JUMP24)\s+(?P<sym>\S+)")
BRANCH = re.compile(r"\s(?:bl|blx|b|b\.w)\s+0x[0-9a-f]+ <(?P<sym>[^>+]+)(?:\+0x[0-9a-f]+)?>")
SOFT_DOUBLE = re.compile(r"^__aeabi_(d|f2d|d2f|[il]2d|ul2d|ui2d)|df[23]$|^__(extendsfdf2|truncdfsf2)$")
ALLOWED_LIBM = {"sqrtf"}


def functions(texts):
    """name -> (instruction lines, callees)."""
    funcs = {}
    for text in texts:
        name = None
        for line in text.splitlines():
            m = HEADER.match(line)
            if m:
                n = m.group("name")
                if n.startswith("$"):  # mapping symbols ($t, $d) inside a function
                    continue
                name = n
                funcs.setdefault(name, ([], set()))
                continue
            if name is None or not line.strip():
                continue
            insts, callees = funcs[name]
            r = RELOC.search(line)
            if r:
                callees.add(r.group("sym"))
                continue
            insts.append(line)
            b = BRANCH.search(line)
            if b and b.group("sym") != name and not b.group("sym").startswith("$"):
                callees.add(b.group("sym"))
    return funcs


def libm_function(sym):
    """`_ZN4libm4math4sqrt5sqrtf17h…E` -> `sqrtf`; None for other symbols."""
    prefix = "_ZN4libm4math"
    if not sym.startswith(prefix):
        return None
    rest, segs = sym[len(prefix):], []
    while rest and rest[0].isdigit():
        digits = re.match(r"\d+", rest).group()
        n = int(digits)
        segs.append(rest[len(digits):len(digits) + n])
        rest = rest[len(digits) + n:]
    if segs and re.fullmatch(r"h[0-9a-f]{16}", segs[-1]):
        segs.pop()
    return segs[-1] if segs else None


def main(args):
    root = ROOT
    if args[:1] == ["--root"]:
        root, args = args[1], args[2:]
    texts = [open(p, encoding="utf-8", errors="replace").read() for p in args]
    funcs = functions(texts)
    roots = [n for n in funcs if root in n]
    if not roots:
        print(f"check-f32: no function named *{root}* in the objects", file=sys.stderr)
        return 2
    seen, todo, findings = set(), list(roots), []
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        if SOFT_DOUBLE.search(f):
            findings.append(f"calls the soft-float double routine {f}")
            continue
        lm = libm_function(f)
        if lm is not None and lm not in ALLOWED_LIBM:
            findings.append(f"calls the double libm function {lm} ({f})")
            continue
        if f not in funcs:
            continue  # a leaf outside these objects (memcpy, panics, compiler builtins)
        insts, callees = funcs[f]
        for line in insts:
            fields = line.split("\t")
            mnemonic = fields[1].strip() if len(fields) > 1 else ""
            if ".f64" in mnemonic:
                findings.append(f"{f}: double-precision instruction: {line.strip()}")
        todo.extend(sorted(callees))
    print(f"check-f32: {len(seen)} functions reachable from the f32 step:")
    for f in sorted(seen):
        print(f"  {f}")
    if findings:
        print(f"check-f32: {len(findings)} double-precision finding(s):", file=sys.stderr)
        for x in findings[:50]:
            print(f"  {x}", file=sys.stderr)
        return 1
    print("check-f32: no double-precision instruction, no soft-float double call, no double libm")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

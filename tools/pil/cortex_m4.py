#!/usr/bin/env python3
"""Processor-in-the-loop runner for `fsmc pil` (docs/pil.md).

Loads a bare-metal thumbv7em-none-eabihf ELF built by `fsmc pil` into an
emulated Cortex-M4F (unicorn, CPU model UC_CPU_ARM_CORTEX_M4) and, over its
standard input and output, runs one controller step per request:

  host -> runner  b'S' + state[15] + reference[10] + dt       (floats, LE)
  runner -> host  command[14] + u32 held + u32 instructions + u32 cycles
                  + u32 stack bytes + f64 emulation seconds
  host -> runner  b'R'   reset the controller   -> u32 0
  host -> runner  b'Q'   quit

Floats are the image's precision (f64 or f32, `--precision`). Before the
loop it prints one JSON line (`text_bytes`, the image's facts) on stdout;
any failure is one line on stderr and exit status 3. `--probe` only checks
that unicorn and capstone import (exit 2 and what to install when not).

Counting is per basic block: each block unicorn executes is disassembled
once with capstone (cached by address) and priced with the timing table of
docs/pil.md; a taken branch pays its pipeline refill when the next block is
not the fall-through. The stack is painted with 0xA5 before each step; the
lowest overwritten word gives that step's stack use.
"""
import json
import struct
import sys
import time

PROBE_HINT = "pip install unicorn capstone"

try:
    import unicorn
    from unicorn import arm_const as uca
    import capstone
    from capstone import arm_const as csa
except ImportError as e:  # pragma: no cover - reported to the host
    print(
        "the Python packages unicorn and capstone are missing (%s): %s"
        % (e, PROBE_HINT),
        file=sys.stderr,
    )
    sys.exit(2)

if "--probe" in sys.argv:
    print(json.dumps({"unicorn": unicorn.__version__, "capstone": capstone.__version__}))
    sys.exit(0)

STATE, REFERENCE, COMMAND = 15, 10, 14
UNPRICED = {}  # instruction name -> how often priced by the fallback
PAINT = 0xA5
# Where `bx lr` of the step lands: inside mapped flash, never executed
# (emulation stops when the PC reaches it).
FLASH, FLASH_SIZE = 0x08000000, 0x100000
RAM, RAM_SIZE = 0x20000000, 0x20000
MAGIC_RETURN = FLASH + FLASH_SIZE - 0x10

# --- Cortex-M4 timing table (docs/pil.md "Timing table") -------------------
REFILL = 2  # P: pipeline refill after a taken branch or a write to PC
ALU = {
    "adc", "add", "addw", "adr", "and", "asr", "bfc", "bfi", "bic", "clz", "cmn",
    "cmp", "eor", "lsl", "lsr", "mov", "movs", "movt", "movw", "mvn", "neg", "orn",
    "orr", "rbit", "rev", "rev16", "revsh", "ror", "rrx", "rsb", "sbc", "sbfx",
    "sel", "ssat", "sub", "subs", "subw", "sxtab", "sxtah", "sxtb", "sxth", "teq",
    "tst", "ubfx", "usat", "uxtab", "uxtah", "uxtb", "uxth", "nop", "it", "pkhbt",
    "pkhtb", "qadd", "qsub", "uadd8", "usub8", "uqadd8", "uqsub8", "mrs", "msr",
    "dmb", "dsb", "isb", "hint", "yield", "sev", "clrex",
}
MUL = {
    "mul", "mla", "mls", "smull", "umull", "smlal", "umlal", "umaal", "smulbb",
    "smulbt", "smultb", "smultt", "smulwb", "smulwt", "smlabb", "smlabt",
    "smlatb", "smlatt", "smlawb", "smlawt", "smmul", "smmla", "smmls", "smlad",
    "smuad", "smusd", "smlsd",
}
DIV = {"sdiv", "udiv"}  # 2..12, data dependent: priced at the worst, 12
LOAD1 = {"ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "ldrex", "ldrexb", "ldrexh", "ldrt", "ldrbt", "ldrht"}
STORE1 = {"str", "strb", "strh", "strex", "strexb", "strexh", "strt", "strbt", "strht"}
MULTI = {"ldm", "ldmdb", "ldmia", "stm", "stmdb", "stmia", "push", "pop"}
BRANCH = {"b", "bl", "bx", "blx", "cbz", "cbnz", "tbb", "tbh"}
FP1 = {
    "vadd", "vsub", "vmul", "vnmul", "vabs", "vneg", "vcmp", "vcmpe", "vcvt",
    "vcvtr", "vcvtb", "vcvtt", "vmrs", "vmsr", "vsel", "vmaxnm", "vminnm",
    # capstone's names for VMRS APSR_nzcv, FPSCR and VMOV.F32/F64 #imm
    "fmstat", "fconsts", "fconstd",
}
FP3 = {"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}
FP14 = {"vdiv", "vsqrt"}
FPMULTI = {"vldmia", "vldmdb", "vstmia", "vstmdb", "vpush", "vpop", "vldm", "vstm"}


def words_of(insn, op):
    """32-bit words a register operand moves (a D register is two)."""
    name = insn.reg_name(op.reg)
    return 2 if name.startswith("d") else 1


def price(insn):
    """(cycles when not taken, extra cycles when it transfers control)."""
    name = insn.insn_name().lower()
    regs = [op for op in insn.operands if op.type == csa.ARM_OP_REG]
    writes_pc = any(op.reg == csa.ARM_REG_PC for op in regs)
    if name in BRANCH:
        return 1, REFILL + (1 if name in ("tbb", "tbh") else 0)
    if name in ALU:
        # A data-processing write to PC (mov pc, add pc) refills the pipeline.
        dest_pc = bool(regs) and regs[0].reg == csa.ARM_REG_PC and name not in ("cmp", "cmn", "tst", "teq")
        return 1, (REFILL if dest_pc else 0)
    if name in MUL:
        return 1, 0
    if name in DIV:
        return 12, 0
    if name in LOAD1:
        return 2, (REFILL if regs and regs[0].reg == csa.ARM_REG_PC else 0)
    if name in STORE1:
        return 1, 0
    if name in ("ldrd", "strd", "ldrexd", "strexd"):
        return 3, 0
    if name in MULTI:
        n = len(regs) - (0 if name in ("push", "pop") else 1)
        return 1 + n, (REFILL if name.startswith(("ldm", "pop")) and writes_pc else 0)
    if name in FP1:
        return 1, 0
    if name in FP3:
        return 3, 0
    if name in FP14:
        return 14, 0
    if name == "vmov":
        core = sum(1 for op in regs if insn.reg_name(op.reg).startswith("r") or op.reg in (csa.ARM_REG_SB, csa.ARM_REG_SL, csa.ARM_REG_FP, csa.ARM_REG_IP, csa.ARM_REG_LR))
        # Two core registers to/from a D or two S registers: two transfers.
        return (2 if core == 2 else 1), 0
    if name in ("vldr", "vstr"):
        return 1 + sum(words_of(insn, op) for op in regs[:1]), 0
    if name in FPMULTI:
        return 1 + sum(words_of(insn, op) for op in regs if not insn.reg_name(op.reg).startswith(("r", "sp"))), 0
    UNPRICED[name] = UNPRICED.get(name, 0) + 1
    return 1, 0


def block_cost(md, code, address):
    """One executed basic block, priced once: (instructions, cycles when it
    falls through, extra cycles when its last instruction branches away,
    fall-through address). Instructions an IT block skips are counted: the
    core still issues them."""
    count = cycles = extra = 0
    end = address
    for insn in md.disasm(code, address):
        base, extra = price(insn)
        count += 1
        cycles += base
        end = insn.address + insn.size
    if end < address + len(code):  # undecodable tail: one per halfword
        rest = (address + len(code) - end) // 2
        count += rest
        cycles += rest
        extra = 0
    return (count, cycles, extra, address + len(code))


def read_elf(data):
    """Sections, loadable segments and symbols of a 32-bit LE ELF."""
    if data[:4] != b"\x7fELF" or data[4] != 1 or data[5] != 1:
        raise ValueError("not a 32-bit little-endian ELF")
    (phoff, shoff) = struct.unpack_from("<II", data, 28)
    (phentsize, phnum, shentsize, shnum, shstrndx) = struct.unpack_from("<HHHHH", data, 42)
    segments = []
    for i in range(phnum):
        p_type, p_offset, p_vaddr, _p_paddr, p_filesz, p_memsz, _f, _a = struct.unpack_from("<8I", data, phoff + i * phentsize)
        if p_type == 1:
            segments.append((p_vaddr, data[p_offset : p_offset + p_filesz], p_memsz))
    sections = []
    for i in range(shnum):
        sections.append(struct.unpack_from("<10I", data, shoff + i * shentsize))
    names_off = sections[shstrndx][4]

    def cstr(off):
        return data[off : data.index(b"\0", off)].decode()

    by_name = {cstr(names_off + s[0]): s for s in sections}
    symbols = {}
    symtab = by_name.get(".symtab")
    if symtab:
        strtab_off = sections[symtab[6]][4]
        for k in range(symtab[5] // 16):
            st_name, st_value, st_size, _info, _other, _shndx = struct.unpack_from("<IIIBBH", data, symtab[4] + 16 * k)
            if st_name:
                symbols[cstr(strtab_off + st_name)] = (st_value, st_size)
    return by_name, segments, symbols


class Target:
    """The emulated Cortex-M4F with the image loaded."""

    def __init__(self, elf_path, precision):
        with open(elf_path, "rb") as f:
            sections, segments, symbols = read_elf(f.read())
        for needed in ("fsmc_pil_step", "fsmc_pil_reset", "FSMC_PIL_IO", "_stack_bottom", "_stack_top"):
            if needed not in symbols:
                raise ValueError("%s: no symbol %s" % (elf_path, needed))
        self.float = "d" if precision == "f64" else "f"
        self.size = 8 if precision == "f64" else 4
        self.step_addr = symbols["fsmc_pil_step"][0] & ~1
        self.reset_addr = symbols["fsmc_pil_reset"][0] & ~1
        self.io = symbols["FSMC_PIL_IO"][0]
        self.stack_bottom = symbols["_stack_bottom"][0]
        self.stack_top = symbols["_stack_top"][0]
        self.text_bytes = sections[".text"][5] if ".text" in sections else 0
        uc = unicorn.Uc(unicorn.UC_ARCH_ARM, unicorn.UC_MODE_THUMB | unicorn.UC_MODE_MCLASS)
        uc.ctl_set_cpu_model(uca.UC_CPU_ARM_CORTEX_M4)
        uc.mem_map(FLASH, FLASH_SIZE)
        uc.mem_map(RAM, RAM_SIZE)
        for vaddr, content, memsz in segments:
            uc.mem_write(vaddr, content + b"\0" * (memsz - len(content)))
        # The startup code's FPU enable: CP10 and CP11 full access in CPACR
        # (0xE000ED88, bits 20-23); lazy stacking (FPCCR) only matters for
        # exceptions, which a step never takes. Round to nearest, no
        # flush-to-zero, no default NaN: the IEEE defaults Rust assumes.
        uc.reg_write(uca.UC_ARM_REG_C1_C0_2, uc.reg_read(uca.UC_ARM_REG_C1_C0_2) | (0xF << 20))
        uc.reg_write(uca.UC_ARM_REG_FPSCR, 0)
        self.uc = uc
        self.md = capstone.Cs(capstone.CS_ARCH_ARM, capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS)
        self.md.detail = True
        self.paint(self.stack_bottom)
        self.tally = [0, 0, None]  # instructions, cycles, previous block
        self.hook = block_hook(uc, self.md, self.tally)

    def paint(self, low):
        self.uc.mem_write(low, bytes([PAINT]) * (self.stack_top - low))

    def call(self, address, setup):
        uc = self.uc
        tally = self.tally
        tally[0] = tally[1] = 0
        tally[2] = (0, 0, 0, address)  # entered by the caller's branch
        uc.reg_write(uca.UC_ARM_REG_SP, self.stack_top)
        uc.reg_write(uca.UC_ARM_REG_LR, MAGIC_RETURN | 1)
        setup(uc)
        uc.emu_start(address | 1, MAGIC_RETURN)
        tally[1] += tally[2][2]  # the return itself branches away
        self.count, self.cycles = tally[0], tally[1]
        data = bytes(uc.mem_read(self.stack_bottom, self.stack_top - self.stack_bottom))
        first = len(data) - len(data.lstrip(bytes([PAINT])))
        if first == 0:
            raise RuntimeError("stack overflow: the step used all %d bytes" % len(data))
        low = self.stack_bottom + (first & ~3)
        self.paint(low)
        return self.stack_top - low

    def step(self, inputs, dt):
        f, n = self.float, self.size
        self.uc.mem_write(self.io, struct.pack("<%d%s" % (STATE + REFERENCE, f), *inputs))
        state, reference = self.io, self.io + STATE * n
        command = self.io + (STATE + REFERENCE) * n

        def setup(uc):
            uc.reg_write(uca.UC_ARM_REG_R0, state)
            uc.reg_write(uca.UC_ARM_REG_R1, reference)
            uc.reg_write(uca.UC_ARM_REG_R2, command)
            bits = struct.unpack("<Q" if n == 8 else "<I", struct.pack("<" + f, dt))[0]
            uc.reg_write(uca.UC_ARM_REG_D0 if n == 8 else uca.UC_ARM_REG_S0, bits)

        started = time.perf_counter()
        stack = self.call(self.step_addr, setup)
        elapsed = time.perf_counter() - started
        held = self.uc.reg_read(uca.UC_ARM_REG_R0) & 0xFF
        out = bytes(self.uc.mem_read(command, COMMAND * n))
        return out + struct.pack("<IIIId", held, self.count, self.cycles, stack, elapsed)

    def reset(self):
        self.call(self.reset_addr, lambda uc: None)


def block_hook(uc, md, tally):
    """Installs the per-block hook that adds each block's cached price to
    `tally`. It is registered straight with the unicorn library when the
    binding's internals are the 2.1 ones (the Python wrapper around each
    callback costs as much as the callback), else through `hook_add`."""
    blocks = {}

    def on_block(_handle, address, size, _key):
        block = blocks.get(address)
        if block is None:
            block = block_cost(md, bytes(uc.mem_read(address, size)), address)
            blocks[address] = block
        prev = tally[2]
        tally[0] += block[0]
        tally[1] += block[1] + (prev[2] if address != prev[3] else 0)
        tally[2] = block

    try:
        import ctypes
        from unicorn.unicorn_py3.unicorn import uclib, uc_hook_h, HOOK_CODE_CFUNC

        callback = HOOK_CODE_CFUNC(on_block)
        handle = uc_hook_h()
        status = uclib.uc_hook_add(
            uc._uch, ctypes.byref(handle), unicorn.UC_HOOK_BLOCK, callback,
            None, ctypes.c_uint64(1), ctypes.c_uint64(0),
        )
        if status != 0:
            raise unicorn.UcError(status)
        return callback  # kept alive with the target
    except (ImportError, AttributeError):
        return uc.hook_add(unicorn.UC_HOOK_BLOCK, lambda _uc, a, s, _d: on_block(None, a, s, None))


def read_exact(stream, n):
    data = b""
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    precision = "f32" if "--precision=f32" in sys.argv else "f64"
    target = Target(args[0], precision)
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    stdout.write((json.dumps({"text_bytes": target.text_bytes}) + "\n").encode())
    stdout.flush()
    request = (STATE + REFERENCE + 1) * target.size
    while True:
        op = read_exact(stdin, 1)
        if op is None or op == b"Q":
            break
        if op == b"R":
            target.reset()
            stdout.write(struct.pack("<I", 0))
        elif op == b"S":
            data = read_exact(stdin, request)
            if data is None:
                break
            values = struct.unpack("<%d%s" % (STATE + REFERENCE + 1, target.float), data)
            stdout.write(target.step(values[:-1], values[-1]))
        else:
            raise ValueError("unknown request %r" % op)
        stdout.flush()
    if UNPRICED:
        print("note: priced at 1 cycle (not in the table): %s" % json.dumps(UNPRICED), file=sys.stderr)


if __name__ == "__main__":
    try:
        main()
    except (unicorn.UcError, RuntimeError, ValueError, OSError, IndexError) as e:
        print("emulated Cortex-M4F: %s" % e, file=sys.stderr)
        sys.exit(3)

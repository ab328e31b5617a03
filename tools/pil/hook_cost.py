#!/usr/bin/env python3
"""What counting costs in the emulator (docs/pil.md, "Counting"): the same
steps of a PIL image timed side by side with the per-block hook of
cortex_m4.py and with a per-instruction hook, and their ratio.

  python3 tools/pil/hook_cost.py ELF [--precision=f32] [--steps=N]

ELF is an image `fsmc pil` built (its path is in its report). Every step
gets the same input: level flight at 25 m/s, 100 m up, on the reference.
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cortex_m4 as m  # noqa: E402

STATE = [0, 0, -100, 25, 0, 1, 0, 0.05, 0, 0, 0, 0, 25, 0.04, 0]
REFERENCE = [0, 0, -100, 25, 0, 0, 0, 0, 0, 0]


def per_step(target, steps):
    target.reset()
    for _ in range(20):  # translate and price every block first
        target.step(STATE + REFERENCE, 0.001)
    started = time.perf_counter()
    for _ in range(steps):
        target.step(STATE + REFERENCE, 0.001)
    return (time.perf_counter() - started) / steps


def main():
    elf = next(a for a in sys.argv[1:] if not a.startswith("--"))
    precision = "f32" if "--precision=f32" in sys.argv else "f64"
    steps = next((int(a.split("=")[1]) for a in sys.argv if a.startswith("--steps=")), 200)
    block = m.Target(elf, precision)
    t_block = per_step(block, steps)
    counted = [0]

    def on_insn(_uc, _address, _size, _data):
        counted[0] += 1

    insn = m.Target(elf, precision)
    insn.uc.hook_add(m.unicorn.UC_HOOK_CODE, on_insn)
    t_insn = per_step(insn, steps)
    print("instructions per step: %d by blocks, %d by the per-instruction hook (it misses what IT skips)"
          % (block.count, counted[0] // (steps + 20)))
    print("per-block hook        %.3f ms per step" % (1e3 * t_block))
    print("per-instruction hook  %.3f ms per step (with the block hook)" % (1e3 * t_insn))
    print("ratio                 %.1f x" % (t_insn / t_block))


if __name__ == "__main__":
    main()

#!/usr/bin/env sh
# No double-precision work in the firmware's f32 step (docs/precision.md):
# builds the firmware for thumbv7em-none-eabihf (release, without LTO, so the
# rlibs hold machine code), disassembles it and its dependencies with
# llvm-objdump, and walks the f32 step's call graph (check-f32.py). As a
# control, the f64 step must be found doing double work. Skips (exit 0) when
# the target or llvm-objdump cannot be installed.
set -u
cd "$(dirname "$0")/../.." || exit 2
TARGET=thumbv7em-none-eabihf
if ! rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
    rustup target add "$TARGET" || { echo "skip: could not install target $TARGET"; exit 0; }
fi
OBJDUMP=$(command -v llvm-objdump || true)
if [ -z "$OBJDUMP" ]; then
    rustup component add llvm-tools >/dev/null 2>&1 || true
    OBJDUMP=$(find "$(rustc --print sysroot)" -name llvm-objdump -type f 2>/dev/null | head -n 1)
fi
if [ -z "$OBJDUMP" ]; then
    echo "skip: no llvm-objdump (apt-get install llvm, or rustup component add llvm-tools)"
    exit 0
fi
CARGO_PROFILE_RELEASE_LTO=false cargo build -p fsmc-example-firmware --target "$TARGET" --release --quiet || exit 1
DEPS="${CARGO_TARGET_DIR:-target}/$TARGET/release/deps"
WORK=$(mktemp -d) || exit 2
trap 'rm -rf "$WORK"' EXIT
for lib in fsmc_example_firmware fsmc_runtime libm; do
    # The newest rlib of each (older builds may linger in deps/).
    rlib=$(ls -t "$DEPS"/lib"$lib"-*.rlib | head -n 1)
    "$OBJDUMP" -d -r --no-show-raw-insn "$rlib" > "$WORK/$lib.txt" || exit 1
done
python3 examples/firmware/check-f32.py "$WORK"/*.txt || exit 1
if python3 examples/firmware/check-f32.py --root fsmc_example_firmware13AerosondeFsmc4step \
    "$WORK"/*.txt > /dev/null 2>&1; then
    echo "check-f32: the control failed: the f64 step shows no double work, so the check sees nothing"
    exit 1
fi
echo "check-f32: control ok (the f64 step is found doing double work)"

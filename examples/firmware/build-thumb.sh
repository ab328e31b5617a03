#!/usr/bin/env sh
# Cross-builds the no_std example firmware for a Cortex-M4F/M7F
# (thumbv7em-none-eabihf). Prints a skip message and exits 0 when the target
# cannot be installed (offline machine, no rustup).
set -u
cd "$(dirname "$0")/../.." || exit 2
TARGET=thumbv7em-none-eabihf
if ! command -v rustup >/dev/null 2>&1; then
    echo "skip: rustup not found, cannot install $TARGET"
    exit 0
fi
if ! rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
    if ! rustup target add "$TARGET"; then
        echo "skip: could not install target $TARGET"
        exit 0
    fi
fi
exec cargo build -p fsmc-example-firmware --target "$TARGET" "$@"

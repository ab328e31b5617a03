#!/usr/bin/env sh
# Generates the C of specs/aerosonde_fsmc.fsmc (fsmc gen --lang c), compiles
# it with the example's main.c under the strictest flags the C backend
# promises (docs/c-backend.md), and flies a few steps. FSMC names the fsmc
# binary (default: `cargo run -q -p fsmc --`); CC the C compiler (default cc).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out="$here/out"
cd "$root"
if [ -n "${FSMC:-}" ]; then
    "$FSMC" gen specs/aerosonde_fsmc.fsmc --lang c -o "$out"
else
    cargo run -q -p fsmc -- gen specs/aerosonde_fsmc.fsmc --lang c -o "$out"
fi
"${CC:-cc}" -std=c99 -Wall -Wextra -Werror -pedantic -ffp-contract=off -O2 \
    -I "$out" "$here/main.c" "$out/aerosonde_fsmc.c" "$out/fsmc_runtime.c" -o "$out/fly"
"$out/fly"

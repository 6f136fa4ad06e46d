#!/bin/sh
# test_fuzz.sh - the fuzz targets (fuzz/, `make fuzz`) build and run: each over
# its committed corpus and 20 000 inputs more, with ASan and UBSan, no finding.
# The corpora hold the inputs that once broke something (the UDP allocation
# bomb among them), so this is their regression test too. Skips (77) without
# clang's libFuzzer (apt-get install clang libclang-rt-dev).
set -u
cd "$(dirname "$0")/../.." || exit 1
command -v clang >/dev/null 2>&1 || { echo "test_fuzz: SKIP: clang not installed (apt-get install clang libclang-rt-dev)"; exit 77; }
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' >"$probe/p.c"
clang -fsanitize=fuzzer "$probe/p.c" -o "$probe/p" 2>/dev/null ||
    { echo "test_fuzz: SKIP: clang has no libFuzzer (apt-get install libclang-rt-dev)"; exit 77; }
make -s fuzz FUZZ_RUNS=${FUZZ_RUNS:-20000}

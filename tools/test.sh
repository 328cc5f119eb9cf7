#!/usr/bin/env bash
# The README's second command (and CI's): installs what is missing, then builds and runs
# every test twice: a normal optimised build (build/) and an AddressSanitizer +
# UndefinedBehaviorSanitizer build (build-asan/); then the tests that run threads (ctest label
# tsan, tests/CMakeLists.txt) in a ThreadSanitizer build (build-tsan/, only the targets they
# need); then compiles the release build set-up uses. Fails on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
jobs=$(nproc)

echo "== normal build =="
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
ninja -C build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs" --timeout 1200)

echo "== sanitizer build (ASan + UBSan) =="
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSPHEAR_SANITIZE=ON >/dev/null
ninja -C build-asan -j"$jobs"
(cd build-asan && ctest --output-on-failure -j"$jobs" --timeout 2400)
echo "== ThreadSanitizer build (the threaded tests: ctest -L tsan) =="
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPHEAR_TSAN=ON >/dev/null
ninja -C build-tsan -j"$jobs" tsan-tests
(cd build-tsan && ctest --output-on-failure -j"$jobs" --timeout 1800 -L tsan)
echo "== release build of sphear-gen (what tools/setup.sh builds: -O3 warnings differ) =="
cmake -S . -B build-release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C build-release -j"$jobs" sphear-gen
echo "all tests passed (normal, ASan+UBSan, TSan)"

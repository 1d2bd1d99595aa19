#!/usr/bin/env bash
# Installs the system packages that dhgen's tests need (Debian/Ubuntu), idempotently:
# nothing is installed when every tool is already present.
set -euo pipefail
need=()
command -v gcc >/dev/null 2>&1 || need+=(gcc)
command -v g++ >/dev/null 2>&1 || need+=(g++)
command -v clang >/dev/null 2>&1 || need+=(clang libclang-rt-dev)
command -v make >/dev/null 2>&1 || need+=(make)
command -v cmake >/dev/null 2>&1 || need+=(cmake)
# the sanitizer runtimes for clang (ASan/UBSan) come with libclang-rt / compiler-rt
if command -v clang >/dev/null 2>&1; then
  if ! echo 'int main(void){return 0;}' | clang -x c -fsanitize=address,undefined -o /dev/null - >/dev/null 2>&1; then
    need+=(libclang-rt-dev)
  fi
fi
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "install-system-deps: installing ${need[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# libclang-rt-dev is a virtual name on some releases; fall back to the versioned package
if ! $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null; then
  version=$(clang --version 2>/dev/null | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -1)
  fallback=("${need[@]/libclang-rt-dev/libclang-rt-${version:-14}-dev}")
  $SUDO apt-get install -y -qq --no-install-recommends "${fallback[@]}" >/dev/null
fi

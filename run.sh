#!/usr/bin/env bash
# The two commands of the README, on a fresh Debian 12 machine:
#
#   ./run.sh demo [OUT.png]   install what is missing, build, render the built-in demo scene
#   ./run.sh test             install what is missing, run the whole test suite on lavapipe
#
# "What is missing" is: Mesa's Vulkan drivers (lavapipe) and the Vulkan loader, the validation
# layer (for the tests), shaderc's glslc (the shader compiler build.rs drives), a C compiler,
# and a Rust toolchain (rustup, if no cargo is found). Packages come from apt, as root or
# through sudo.
set -euo pipefail
cd "$(dirname "$0")"

usage() {
    echo "usage: $0 demo [OUT.png] | test [cargo test args...]" >&2
    exit 2
}

missing_packages() {
    local need=()
    ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1 ' || need+=(libvulkan1)
    ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need+=(mesa-vulkan-drivers)
    command -v glslc >/dev/null || need+=(glslc)
    command -v cc >/dev/null || need+=(gcc libc6-dev)
    command -v pkg-config >/dev/null || need+=(pkg-config)
    if [ "$1" = test ]; then
        ls /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json >/dev/null 2>&1 \
            || need+=(vulkan-validationlayers)
    fi
    echo "${need[@]:-}"
}

install_packages() {
    local need
    need=$(missing_packages "$1")
    [ -z "$need" ] && return 0
    echo "run.sh: installing $need" >&2
    local sudo=""
    if [ "$(id -u)" != 0 ]; then
        command -v sudo >/dev/null || { echo "run.sh: need root or sudo to install: $need" >&2; exit 1; }
        sudo=sudo
    fi
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    # shellcheck disable=SC2086 # word splitting of the package list is intended
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $need >/dev/null
}

install_rust() {
    if ! command -v cargo >/dev/null && [ -x "$HOME/.cargo/bin/cargo" ]; then
        export PATH="$HOME/.cargo/bin:$PATH"
    fi
    command -v cargo >/dev/null && return 0
    echo "run.sh: no cargo found; installing Rust with rustup" >&2
    command -v curl >/dev/null || install_packages_named curl ca-certificates
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal -c clippy,rustfmt
    export PATH="$HOME/.cargo/bin:$PATH"
}

install_packages_named() {
    local sudo=""
    [ "$(id -u)" != 0 ] && sudo=sudo
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}

[ $# -ge 1 ] || usage
command=$1
shift
case "$command" in
    demo)
        install_packages demo
        install_rust
        out=${1:-demo.png}
        cargo run --release --quiet -- render -o "$out"
        ;;
    test)
        install_packages test
        install_rust
        # The tests run on lavapipe with the validation layer on; they never skip.
        cargo test --release "$@"
        ;;
    *)
        usage
        ;;
esac

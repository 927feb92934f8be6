#!/usr/bin/env bash
# The two commands of the README, on a fresh Debian 12 machine:
#
#   ./run.sh demo [OUT.png]   install what is missing, build, render the built-in demo scene
#   ./run.sh test             install what is missing, run the whole test suite on lavapipe
#
# "What is missing" is: Mesa's Vulkan drivers (lavapipe) and the Vulkan loader, the validation
# layer (for the tests), shaderc's libraries (the shader compiler build.rs links: libshaderc-dev,
# glslang-dev, spirv-tools, and g++ to link them), a C compiler, and a Rust toolchain at least as new as Cargo.toml's
# rust-version (through rustup, into ~/.cargo, if the one found is missing or older). Packages
# come from apt, as root or through sudo; a user who already has them is never asked for root.
# Without root, and with shaderc's `glslc` program installed, the shaders are compiled by glslc.
set -euo pipefail
cd "$(dirname "$0")"

usage() {
    echo "usage: $0 demo [OUT.png] | test [cargo test args...]" >&2
    exit 2
}

# Whether a file matching the glob exists (no pipes: under pipefail, `ldconfig -p | grep -q`
# fails with SIGPIPE whenever grep exits before ldconfig has written everything).
have_file() {
    compgen -G "$1" >/dev/null
}

have_vulkan_loader() {
    local libs
    libs=$(ldconfig -p 2>/dev/null || /sbin/ldconfig -p 2>/dev/null || true)
    [[ $libs == *"libvulkan.so.1 "* ]] || have_file '/usr/lib/*-linux-gnu/libvulkan.so.1'
}

# The packages the shaderc crate needs (see build-support/shaderc-link).
shaderc_packages() {
    local need=()
    have_file /usr/include/shaderc/shaderc.h || need+=(libshaderc-dev)
    have_file /usr/include/glslang/Public/ShaderLang.h || need+=(glslang-dev)
    have_file '/usr/lib/*-linux-gnu/libSPIRV-Tools.a' || need+=(spirv-tools)
    # The crate's build (link-cplusplus) and glslang's C++ archives need a C++ compiler.
    command -v c++ >/dev/null || need+=(g++)
    echo "${need[@]:-}"
}

missing_packages() {
    local need=()
    have_vulkan_loader || need+=(libvulkan1)
    have_file '/usr/share/vulkan/icd.d/lvp_icd*.json' || need+=(mesa-vulkan-drivers)
    # shellcheck disable=SC2207 # the package names have no spaces
    need+=($(shaderc_packages))
    command -v cc >/dev/null || need+=(gcc libc6-dev)
    command -v pkg-config >/dev/null || need+=(pkg-config)
    if [ "$1" = test ]; then
        have_file /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json \
            || need+=(vulkan-validationlayers)
    fi
    echo "${need[@]:-}"
}

# Cargo feature flags for the build: the shaderc crate (the default) where its libraries are
# installed, else glslc (set by install_packages).
cargo_features=()

install_packages() {
    local need
    need=$(missing_packages "$1")
    [ -z "$need" ] && return 0
    local sudo=""
    if [ "$(id -u)" != 0 ]; then
        if ! command -v sudo >/dev/null; then
            # Without root, glslc can stand in for the shaderc libraries.
            local rest=" $need "
            for p in $(shaderc_packages); do rest=${rest/ $p / }; done
            rest=$(echo $rest)
            if [ -z "$rest" ] && command -v glslc >/dev/null; then
                echo "run.sh: shaderc's libraries are not installed ($need) and there is no root or sudo; compiling the shaders with glslc" >&2
                cargo_features=(--no-default-features)
                return 0
            fi
            echo "run.sh: missing packages: $need" >&2
            echo "run.sh: install them as root: apt-get install $need" >&2
            exit 1
        fi
        sudo=sudo
    fi
    echo "run.sh: installing $need" >&2
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    # shellcheck disable=SC2086 # word splitting of the package list is intended
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $need >/dev/null
}

# The rust-version of Cargo.toml, e.g. 1.85.
required_rust() {
    sed -n 's/^rust-version = "\(.*\)"/\1/p' Cargo.toml
}

# Whether version $1 >= $2 (dotted numbers).
version_at_least() {
    [ "$(printf '%s\n%s\n' "$2" "$1" | sort -V | head -n 1)" = "$2" ]
}

cargo_version() {
    cargo --version 2>/dev/null | sed -n 's/^cargo \([0-9][0-9.]*\).*/\1/p'
}

install_rust() {
    local need
    need=$(required_rust)
    if [ -x "$HOME/.cargo/bin/cargo" ]; then
        export PATH="$HOME/.cargo/bin:$PATH"
    fi
    if command -v cargo >/dev/null; then
        local have
        have=$(cargo_version)
        version_at_least "$have" "$need" && return 0
        if command -v rustup >/dev/null; then
            echo "run.sh: cargo $have is older than this project's rust-version $need; installing the stable toolchain with rustup" >&2
            rustup toolchain install stable --profile minimal -c clippy,rustfmt
            export RUSTUP_TOOLCHAIN=stable
            return 0
        fi
        echo "run.sh: cargo $have ($(command -v cargo)) is older than this project's rust-version $need; installing Rust with rustup into ~/.cargo" >&2
    else
        echo "run.sh: no cargo found; installing Rust with rustup into ~/.cargo" >&2
    fi
    command -v curl >/dev/null || install_packages_named curl ca-certificates
    curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal -c clippy,rustfmt
    export PATH="$HOME/.cargo/bin:$PATH"
    version_at_least "$(cargo_version)" "$need" || { echo "run.sh: rustup did not give cargo >= $need" >&2; exit 1; }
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
        # Not --quiet: the first build takes minutes, and cargo shows its progress.
        cargo run --release "${cargo_features[@]}" -- render -o "$out"
        ;;
    test)
        install_packages test
        install_rust
        # The tests run on lavapipe with the validation layer on; they never skip.
        cargo test --release "${cargo_features[@]}" "$@"
        ;;
    *)
        usage
        ;;
esac

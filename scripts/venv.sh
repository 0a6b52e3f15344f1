# Sourced by the other scripts: create the pinned Python venv on first use, then activate it.
# Re-installs when python/requirements.txt or constraints.txt change (their hash is kept in the venv).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
req="$root/python/requirements.txt"
constraints="$root/python/constraints.txt"  # every transitive package pinned (pip freeze)
stamp="$root/.venv/.requirements.sha256"
want="$(cat "$req" "$constraints" | sha256sum | cut -d' ' -f1)"
if [ ! -x "$root/.venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "==> creating Python venv .venv from python/requirements.txt"
    python3 -m venv "$root/.venv"
    "$root/.venv/bin/pip" install --quiet --upgrade pip
    "$root/.venv/bin/pip" install --quiet -r "$req" -c "$constraints"
    echo "$want" > "$stamp"
fi
# shellcheck disable=SC1091
source "$root/.venv/bin/activate"
# cargo-zigbuild (pinned) lets `cargo fmu` link the library against glibc 2.17 with the venv's
# ziglang (python/requirements.txt); see docs/portability.md. Installed once into ~/.cargo/bin.
zigbuild_version=0.24.1
if [ "$(cargo-zigbuild -V 2>/dev/null)" != "cargo-zigbuild $zigbuild_version" ]; then
    echo "==> installing cargo-zigbuild $zigbuild_version (cargo install --locked)"
    cargo install --quiet --locked --version "$zigbuild_version" cargo-zigbuild
fi
# The Rust standard library for x86_64-pc-windows-gnu: `cargo fmu` cross-builds the win64 DLL
# with it (docs/portability.md). Without it (no network to rustup's server), `cargo fmu` packs
# linux64 only and the Windows tests skip with a WARNING.
if command -v rustup >/dev/null 2>&1 && ! rustup target list --installed 2>/dev/null | grep -qx x86_64-pc-windows-gnu; then
    echo "==> installing the Rust target x86_64-pc-windows-gnu (rustup target add)"
    rustup target add x86_64-pc-windows-gnu \
        || echo "WARNING: rustup target add x86_64-pc-windows-gnu failed: the FMUs will carry linux64 only" >&2
fi

//! Builds the cdylib for this host's platform: on x86-64 Linux with cargo-zigbuild against
//! glibc 2.17, so the binary loads on any Linux from RHEL 7 on (docs/portability.md); on other
//! hosts, or with `--native`, with plain `cargo build`.

use super::platform::Platform;
use std::path::{Path, PathBuf};
use std::process::Command;

/// cargo-zigbuild's target: the host triple with the glibc version to link against.
const GLIBC_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
/// The folder cargo puts that target's output in (without the glibc suffix).
const GLIBC_TARGET_DIR: &str = "x86_64-unknown-linux-gnu";

pub struct Library {
    pub platform: Platform,
    pub path: PathBuf,
    /// Linked against glibc 2.17 with zig (false: the build machine's C library).
    pub portable: bool,
}

pub fn build(root: &Path, native: bool) -> Result<Library, String> {
    let platform = Platform::host()?;
    let portable = platform == Platform::Linux64 && !native;
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root);
    if portable {
        cmd.args(["zigbuild", "--lib", "--quiet", "--target", GLIBC_TARGET]);
        // cargo-zigbuild runs zig as `python3 -m ziglang`: use the venv's Python if there is one.
        let venv_bin = root.join(".venv").join("bin");
        if venv_bin.is_dir() {
            let path = std::env::var_os("PATH").unwrap_or_default();
            let joined =
                std::env::join_paths(std::iter::once(venv_bin).chain(std::env::split_paths(&path)))
                    .map_err(|e| e.to_string())?;
            cmd.env("PATH", joined);
        }
    } else {
        cmd.args(["build", "--lib", "--quiet"]);
    }
    if profile == "release" {
        cmd.arg("--release");
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(if portable {
            "cargo zigbuild failed: `source scripts/venv.sh` installs cargo-zigbuild and ziglang; \
             `cargo fmu --native` links against this machine's glibc instead"
                .into()
        } else {
            "cargo build --lib failed".into()
        });
    }
    let target_dir = target_dir()?;
    let dir = if portable {
        target_dir.join(GLIBC_TARGET_DIR).join(profile)
    } else {
        target_dir.join(profile)
    };
    let file = format!(
        "{}tsfuzzy_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let path = dir.join(file);
    if !path.is_file() {
        return Err(format!("{} was not built", path.display()));
    }
    Ok(Library {
        platform,
        path,
        portable,
    })
}

/// `target/` (or CARGO_TARGET_DIR): this executable lives in `<target>/<profile>/`.
fn target_dir() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .ok_or_else(|| "cannot locate the target directory".into())
}

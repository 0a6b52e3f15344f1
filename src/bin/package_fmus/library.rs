//! Builds the cdylib: for this host's platform (on x86-64 Linux with cargo-zigbuild against
//! glibc 2.17, so the binary loads on any Linux from RHEL 7 on; on other hosts, or with
//! `--native`, with plain `cargo build`), and on Linux also the Windows DLL of the same source,
//! cross-built with cargo-zigbuild when the target's standard library is installed
//! (docs/portability.md).

use super::platform::Platform;
use std::path::{Path, PathBuf};
use std::process::Command;

/// cargo-zigbuild's target: the host triple with the glibc version to link against.
const GLIBC_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
/// The folder cargo puts that target's output in (without the glibc suffix).
const GLIBC_TARGET_DIR: &str = "x86_64-unknown-linux-gnu";
/// The Windows target cross-built from Linux: the GNU ABI links with zig, no MSVC needed; its
/// imports are Windows system DLLs only (tests/python/test_windows.py reads them).
const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";

pub struct Library {
    pub platform: Platform,
    pub path: PathBuf,
    /// Linked with zig: against glibc 2.17 on Linux, cross-built for Windows (false: a plain
    /// `cargo build` for the build machine).
    pub portable: bool,
}

fn profile() -> &'static str {
    if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    }
}

/// `cargo zigbuild --lib --target TARGET`, with zig taken from the venv's Python if there is one
/// (cargo-zigbuild runs zig as `python3 -m ziglang`).
fn zigbuild(root: &Path, target: &str) -> Result<Command, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args(["zigbuild", "--lib", "--quiet", "--target", target]);
    let venv_bin = root.join(".venv").join("bin");
    if venv_bin.is_dir() {
        let path = std::env::var_os("PATH").unwrap_or_default();
        let joined =
            std::env::join_paths(std::iter::once(venv_bin).chain(std::env::split_paths(&path)))
                .map_err(|e| e.to_string())?;
        cmd.env("PATH", joined);
    }
    Ok(cmd)
}

fn run(mut cmd: Command, failure: &str) -> Result<(), String> {
    if profile() == "release" {
        cmd.arg("--release");
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(failure.into())
    }
}

fn built(platform: Platform, path: PathBuf, portable: bool) -> Result<Library, String> {
    if !path.is_file() {
        return Err(format!("{} was not built", path.display()));
    }
    Ok(Library {
        platform,
        path,
        portable,
    })
}

pub fn build(root: &Path, native: bool) -> Result<Library, String> {
    let platform = Platform::host()?;
    let portable = platform == Platform::Linux64 && !native;
    let target_dir = target_dir()?;
    let file = format!(
        "{}tsfuzzy_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    if portable {
        run(
            zigbuild(root, GLIBC_TARGET)?,
            "cargo zigbuild failed: `source scripts/venv.sh` installs cargo-zigbuild and ziglang; \
             `cargo fmu --native` links against this machine's glibc instead",
        )?;
        let dir = target_dir.join(GLIBC_TARGET_DIR).join(profile());
        return built(platform, dir.join(file), true);
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root).args(["build", "--lib", "--quiet"]);
    run(cmd, "cargo build --lib failed")?;
    built(platform, target_dir.join(profile()).join(file), false)
}

/// On Linux (zig builds only): the win64 DLL of the same source, or `None` with the reason in
/// one line when it cannot be built here.
pub fn build_windows(root: &Path, native: bool) -> Result<Option<Library>, String> {
    if Platform::host()? != Platform::Linux64 {
        return Ok(None);
    }
    let skip = |why: &str| {
        println!("cargo fmu: no win64 binary: {why}; packing linux64 only");
        Ok(None)
    };
    if native {
        return skip("--native does not cross-build (the Windows DLL is linked with zig)");
    }
    if !std_installed(root, WINDOWS_TARGET) {
        return skip(
            "the Rust standard library for x86_64-pc-windows-gnu is not installed \
             (`rustup target add x86_64-pc-windows-gnu`)",
        );
    }
    run(
        zigbuild(root, WINDOWS_TARGET)?,
        "cargo zigbuild --target x86_64-pc-windows-gnu failed (`source scripts/venv.sh` installs \
         cargo-zigbuild and ziglang)",
    )?;
    let dir = target_dir()?.join(WINDOWS_TARGET).join(profile());
    built(Platform::Win64, dir.join("tsfuzzy_fmu.dll"), true).map(Some)
}

/// Is `<sysroot>/lib/rustlib/<target>/lib` there for the toolchain that builds in `root`?
fn std_installed(root: &Path, target: &str) -> bool {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc)
        .current_dir(root)
        .args(["--print", "sysroot"])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let sysroot = String::from_utf8_lossy(&o.stdout).trim().to_string();
            Path::new(&sysroot)
                .join("lib")
                .join("rustlib")
                .join(target)
                .join("lib")
                .is_dir()
        }
        _ => false,
    }
}

/// `target/` (or CARGO_TARGET_DIR): this executable lives in `<target>/<profile>/`.
fn target_dir() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    exe.parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .ok_or_else(|| "cannot locate the target directory".into())
}

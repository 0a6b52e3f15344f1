//! What Python makes from the packed FMUs: the reference results inside each `.fmu`
//! (python/reference_results.py, simulated with fmpy) and then the SSP of the controller +
//! plant loop, fmu/FlexibleJointLoop.ssp (python/ssp.py), which carries the final FMUs.

use std::path::{Path, PathBuf};
use std::process::Command;

const SCRIPTS: [&str; 2] = ["reference_results.py", "ssp.py"];

pub fn run(root: &Path, out_dir: &Path) -> Result<(), String> {
    let python = python(root);
    for script in SCRIPTS {
        let status = Command::new(&python)
            .arg(root.join("python").join(script))
            .arg("--fmu-dir")
            .arg(out_dir)
            .status()
            .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
        if !status.success() {
            return Err(format!(
                "python/{script} failed (it needs fmpy: `source scripts/venv.sh`, or set PYTHON)"
            ));
        }
    }
    Ok(())
}

/// $PYTHON, else the project's venv, else `python3` from PATH.
fn python(root: &Path) -> PathBuf {
    if let Some(p) = std::env::var_os("PYTHON") {
        return p.into();
    }
    let venv = if cfg!(windows) {
        root.join(".venv").join("Scripts").join("python.exe")
    } else {
        root.join(".venv").join("bin").join("python")
    };
    if venv.is_file() {
        venv
    } else {
        "python3".into()
    }
}

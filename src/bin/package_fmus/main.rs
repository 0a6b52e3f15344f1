//! `cargo fmu`: packs fmu/<ModelIdentifier>.fmu for every model: the generated
//! modelDescription.xml, this build's shared library as binaries/linux64/<id>.so, and
//! documentation/index.html.

use std::io::Write;
use std::path::{Path, PathBuf};
use tsfuzzy_fmu::fmi::Interface;
use tsfuzzy_fmu::models::{documentation, registry};
use zip::write::SimpleFileOptions;

/// `cargo run` builds the library only as an rlib: build the cdylib explicitly, same profile.
fn build_library(root: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = std::process::Command::new(cargo);
    cmd.current_dir(root).args(["build", "--lib", "--quiet"]);
    if !cfg!(debug_assertions) {
        cmd.arg("--release");
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err("cargo build --lib failed".into())
    }
}

fn library_path() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let dir = exe.parent().ok_or("executable has no directory")?;
    let lib = dir.join("libtsfuzzy_fmu.so");
    if lib.exists() {
        Ok(lib)
    } else {
        Err(format!(
            "{} not found: build with `cargo build --release` first",
            lib.display()
        ))
    }
}

fn pack(root: &Path, out_dir: &Path, lib: &[u8], iface: &Interface) -> Result<PathBuf, String> {
    let id = iface.model_identifier;
    let xml = std::fs::read_to_string(root.join("modelDescription").join(format!("{id}.xml")))
        .map_err(|e| format!("{id}.xml: {e}"))?;
    let guid = registry::guid_of(id);
    if !xml.contains(&format!("guid=\"{guid}\"")) {
        return Err(format!("{id}: modelDescription/{id}.xml is stale (GUID differs from the binary's {guid}); rebuild"));
    }
    let path = out_dir.join(format!("{id}.fmu"));
    let file = std::fs::File::create(&path).map_err(|e| e.to_string())?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("binaries/linux64/{id}.so"), lib),
        (
            "documentation/index.html".into(),
            documentation::index_html(iface, guid).into_bytes().leak(),
        ),
    ];
    for (name, data) in entries {
        zip.start_file(name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(path)
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out_dir = root.join("fmu");
    let result = (|| -> Result<(), String> {
        std::fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
        build_library(root)?;
        let lib = std::fs::read(library_path()?).map_err(|e| e.to_string())?;
        for spec in registry::MODELS {
            let path = pack(root, &out_dir, &lib, (spec.interface)())?;
            println!("wrote {}", path.display());
        }
        Ok(())
    })();
    if let Err(e) = result {
        eprintln!("package_fmus: {e}");
        std::process::exit(1);
    }
}

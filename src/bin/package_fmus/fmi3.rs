//! `fmu/fmi3/<ModelIdentifier>.fmu`: the FMI 3.0 Co-Simulation archive of every model, with the
//! FMI 3.0 modelDescription.xml written from the same declarations (instantiation token = the
//! FMI 2.0 GUID) and the same library under the FMI 3.0 platform tuple folders.

use super::platform::Platform;
use super::Binary;
use std::io::Write;
use std::path::{Path, PathBuf};
use tsfuzzy_fmu::fmi::Interface;
use tsfuzzy_fmu::fmi3::model_description;
use tsfuzzy_fmu::models::registry;
use zip::write::SimpleFileOptions;

/// FMI 3.0 names binary folders by platform tuple.
fn folder(p: Platform) -> &'static str {
    match p {
        Platform::Linux64 => "x86_64-linux",
        Platform::Win64 => "x86_64-windows",
        Platform::Darwin64 => "x86_64-darwin",
    }
}

/// `fmu/fmi3/<Id>.fmu` (Co-Simulation, and Model Exchange for the plant), and for a sampled-data
/// model also `fmu/fmi3/scheduled/<Id>.fmu` (Scheduled Execution with its periodic clock).
pub fn pack(
    out_dir: &Path,
    binaries: &[Binary],
    iface: &Interface,
) -> Result<Vec<PathBuf>, String> {
    let guid = registry::guid_of(iface.model_identifier);
    let dir = out_dir.join("fmi3");
    let mut out = vec![write(
        &dir,
        binaries,
        iface,
        &model_description::generate(iface, guid),
    )?];
    if let Some(xml) = model_description::generate_scheduled(iface, guid) {
        out.push(write(&dir.join("scheduled"), binaries, iface, &xml)?);
    }
    Ok(out)
}

fn write(dir: &Path, binaries: &[Binary], iface: &Interface, xml: &str) -> Result<PathBuf, String> {
    let id = iface.model_identifier;
    let html = super::index_html(iface, binaries, folder);
    let mut entries: Vec<(String, &[u8])> = vec![("modelDescription.xml".into(), xml.as_bytes())];
    for b in binaries {
        let name = format!(
            "binaries/{}/{id}.{}",
            folder(b.platform),
            b.platform.extension()
        );
        entries.push((name, &b.data));
    }
    entries.push(("documentation/index.html".into(), html.as_bytes()));
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let path = dir.join(format!("{id}.fmu"));
    let file = std::fs::File::create(&path).map_err(|e| e.to_string())?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(path)
}

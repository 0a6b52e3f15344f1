//! `cargo fmu --ts-model FILE.toml`: the controller FMU generated from a TS model file
//! (docs/ts-model.md): `fmu/<name>.fmu` (FMI 2.0 Co-Simulation) and `fmu/fmi3/<name>.fmu`
//! (FMI 3.0 Co-Simulation), each with the modelDescription.xml declared from the file, this
//! build's library named after the model, the file in `resources/ts-model.toml` (the library
//! reads it at instantiation; the GUID is its hash) and documentation/index.html showing it.

use super::platform::Platform;
use super::Binary;
use std::io::Write;
use std::path::{Path, PathBuf};
use tsfuzzy_fmu::fmi::schema;
use tsfuzzy_fmu::models::ts_generated::{Generated, RESOURCE_FILE};
use zip::write::SimpleFileOptions;

/// The model of the file, checked (format and design), or the error naming the key.
pub fn check(file: &Path) -> Result<Generated, String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    Generated::new(&text).map_err(|e| format!("{}: {e}", file.display()))
}

fn fmi3_folder(p: Platform) -> &'static str {
    match p {
        Platform::Linux64 => "x86_64-linux",
        Platform::Win64 => "x86_64-windows",
        Platform::Darwin64 => "x86_64-darwin",
    }
}

/// Writes both archives; returns their paths.
pub fn pack(out_dir: &Path, binaries: &[Binary], g: &Generated) -> Result<Vec<PathBuf>, String> {
    let id = g.interface.model_identifier;
    let xml2 = schema::document(
        &tsfuzzy_fmu::fmi2::model_description::ModelDescription::new(&g.interface, &g.guid),
    );
    let xml3 = tsfuzzy_fmu::fmi3::model_description::generate(&g.interface, &g.guid);
    let mut out = Vec::new();
    for (dir, xml, folder) in [
        (
            out_dir.to_path_buf(),
            xml2,
            Platform::folder as fn(Platform) -> &'static str,
        ),
        (out_dir.join("fmi3"), xml3, fmi3_folder),
    ] {
        let mut html = g.index_html();
        let at = html.rfind("</body>").unwrap_or(html.len());
        html.insert_str(at, &super::platforms_html(binaries, folder));
        let mut entries: Vec<(String, &[u8])> =
            vec![("modelDescription.xml".into(), xml.as_bytes())];
        for b in binaries {
            let name = format!(
                "binaries/{}/{id}.{}",
                folder(b.platform),
                b.platform.extension()
            );
            entries.push((name, &b.data));
        }
        entries.push(("documentation/index.html".into(), html.as_bytes()));
        entries.push((format!("resources/{RESOURCE_FILE}"), g.text.as_bytes()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let path = dir.join(format!("{id}.fmu"));
        let file = std::fs::File::create(&path).map_err(|e| e.to_string())?;
        let mut zip = zip::ZipWriter::new(file);
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, data) in entries {
            zip.start_file(name, opts).map_err(|e| e.to_string())?;
            zip.write_all(data).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        out.push(path);
    }
    Ok(out)
}

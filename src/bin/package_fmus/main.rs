//! `cargo fmu [--native] [--add-binary PLATFORM=PATH]...`: packs `fmu/<ModelIdentifier>.fmu` for
//! every model: the generated modelDescription.xml, this build's shared library as
//! `binaries/<platform>/<id>.<ext>` (on Linux linked against glibc 2.17 by cargo-zigbuild, and the
//! win64 DLL of the same source cross-built with it when the Windows target is installed),
//! libraries built on other hosts (`--add-binary darwin64=libtsfuzzy_fmu.dylib`), and
//! documentation/index.html; the FMI 3.0 archive `fmu/fmi3/<ModelIdentifier>.fmu` of the same
//! library; then the reference results and fmu/FlexibleJointLoop.ssp.

mod extras;
mod fmi3;
mod generated;
mod library;
mod platform;

use platform::Platform;
use std::io::Write;
use std::path::{Path, PathBuf};
use tsfuzzy_fmu::fmi::Interface;
use tsfuzzy_fmu::models::{documentation, registry};
use zip::write::SimpleFileOptions;

const USAGE: &str =
    "usage: cargo fmu [--native] [--add-binary PLATFORM=PATH]... [--ts-model FILE.toml]
  --native                      link against this machine's C library (no cargo-zigbuild,
                                so no cross-built win64 DLL either)
  --add-binary PLATFORM=PATH    also pack PATH, a build of this commit for PLATFORM
                                (linux64, win64, darwin64), into every FMU; win64 replaces
                                the DLL cross-built on Linux
  --ts-model FILE.toml          write only the controller FMU generated from the TS model file
                                (docs/ts-model.md): fmu/<name>.fmu and fmu/fmi3/<name>.fmu";

struct Options {
    native: bool,
    extra: Vec<(Platform, PathBuf)>,
    ts_model: Option<PathBuf>,
}

fn parse_args(args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut o = Options {
        native: false,
        extra: Vec::new(),
        ts_model: None,
    };
    let mut args = args;
    while let Some(a) = args.next() {
        let spec = match a.as_str() {
            "--native" => {
                o.native = true;
                continue;
            }
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            "--ts-model" => {
                let f = args.next().ok_or("--ts-model needs FILE.toml")?;
                o.ts_model = Some(PathBuf::from(f));
                continue;
            }
            "--add-binary" => args.next().ok_or("--add-binary needs PLATFORM=PATH")?,
            _ => match a.strip_prefix("--add-binary=") {
                Some(spec) => spec.to_string(),
                None => return Err(format!("unknown argument {a:?}\n{USAGE}")),
            },
        };
        let (p, path) = spec
            .split_once('=')
            .ok_or_else(|| format!("--add-binary {spec:?}: expected PLATFORM=PATH"))?;
        o.extra.push((Platform::parse(p)?, PathBuf::from(path)));
    }
    Ok(o)
}

/// A binary to pack: its platform, bytes, and whether it is the zig-linked Linux build.
struct Binary {
    platform: Platform,
    data: Vec<u8>,
    note: &'static str,
}

/// Reads a library built elsewhere and checks it is one of this commit for that platform.
fn extra_binary(platform: Platform, path: &Path, built: Platform) -> Result<Binary, String> {
    let shown = path.display();
    if platform == built {
        return Err(format!(
            "--add-binary {}: this host builds that platform itself",
            platform.folder()
        ));
    }
    let data = std::fs::read(path).map_err(|e| format!("{shown}: {e}"))?;
    if !platform.matches(&data) {
        return Err(format!(
            "{shown} is not a 64-bit {} shared library",
            platform.folder()
        ));
    }
    // The GUIDs are compiled in: a library of another commit would refuse this XML at run time.
    for m in registry::MODELS {
        if !data.windows(m.guid.len()).any(|w| w == m.guid.as_bytes()) {
            return Err(format!(
                "{shown} was not built from this commit: it lacks the GUID {} of {}",
                m.guid, m.model_identifier
            ));
        }
    }
    Ok(Binary {
        platform,
        data,
        note: "a build of this commit for that platform, merged with --add-binary",
    })
}

/// A library this host built, with what it runs on.
fn built_binary(lib: &library::Library) -> Result<Binary, String> {
    Ok(Binary {
        platform: lib.platform,
        data: std::fs::read(&lib.path).map_err(|e| format!("{}: {e}", lib.path.display()))?,
        note: match (lib.platform, lib.portable) {
            (Platform::Linux64, true) => {
                "x86-64 Linux with glibc 2.17 or newer (linked against glibc 2.17 with cargo-zigbuild)"
            }
            (Platform::Linux64, false) => "x86-64 Linux with the glibc of the build machine or newer",
            (Platform::Win64, true) => {
                "64-bit Windows 10 or newer (cross-built for x86_64-pc-windows-gnu with \
                 cargo-zigbuild; imports Windows system DLLs only; tested under Wine)"
            }
            (Platform::Win64, false) => "64-bit Windows",
            (Platform::Darwin64, _) => "macOS",
        },
    })
}

/// The "Platforms" section appended to documentation/index.html; `folder` names the binary
/// folder of a platform in the archive's standard.
fn platforms_html(binaries: &[Binary], folder: fn(Platform) -> &'static str) -> String {
    let mut s = String::from("<h2>Platforms</h2>\n<ul>\n");
    for b in binaries {
        s += &format!(
            "<li><code>binaries/{}</code>: {}</li>\n",
            folder(b.platform),
            b.note
        );
    }
    s + "</ul>\n<p>Other platforms (macOS): build the library there from the same commit and \
         merge it (<code>cargo fmu --add-binary darwin64=libtsfuzzy_fmu.dylib</code>; \
         docs/portability.md).</p>\n"
}

/// documentation/index.html of a model, with the "Platforms" section.
fn index_html(
    iface: &Interface,
    binaries: &[Binary],
    folder: fn(Platform) -> &'static str,
) -> String {
    let mut html = documentation::index_html(iface, registry::guid_of(iface.model_identifier));
    let at = html.rfind("</body>").unwrap_or(html.len());
    html.insert_str(at, &platforms_html(binaries, folder));
    html
}

fn pack(
    root: &Path,
    out_dir: &Path,
    binaries: &[Binary],
    iface: &Interface,
) -> Result<PathBuf, String> {
    let id = iface.model_identifier;
    let xml = std::fs::read_to_string(root.join("modelDescription").join(format!("{id}.xml")))
        .map_err(|e| format!("{id}.xml: {e}"))?;
    let guid = registry::guid_of(id);
    if !xml.contains(&format!("guid=\"{guid}\"")) {
        return Err(format!("{id}: modelDescription/{id}.xml is stale (GUID differs from the binary's {guid}); rebuild"));
    }
    let html = index_html(iface, binaries, Platform::folder);
    let mut entries: Vec<(String, &[u8])> = vec![("modelDescription.xml".into(), xml.as_bytes())];
    for b in binaries {
        let name = format!(
            "binaries/{}/{id}.{}",
            b.platform.folder(),
            b.platform.extension()
        );
        entries.push((name, &b.data));
    }
    entries.push(("documentation/index.html".into(), html.as_bytes()));
    let path = out_dir.join(format!("{id}.fmu"));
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

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out_dir = root.join("fmu");
    let result = (|| -> Result<(), String> {
        let opts = parse_args(std::env::args().skip(1))?;
        // A model file is checked before anything is built or written.
        let generated = match &opts.ts_model {
            Some(f) => Some(generated::check(f)?),
            None => None,
        };
        std::fs::create_dir_all(&out_dir).map_err(|e| e.to_string())?;
        let host = Platform::host()?;
        let mut extra: Vec<Binary> = Vec::new();
        for (p, path) in &opts.extra {
            if extra.iter().any(|b| b.platform == *p) {
                return Err(format!("--add-binary {}: given twice", p.folder()));
            }
            extra.push(extra_binary(*p, path, host)?);
        }
        let lib = library::build(root, opts.native)?;
        let mut binaries = vec![built_binary(&lib)?];
        // A DLL given with --add-binary win64 (built on Windows) replaces the cross-build.
        if !extra.iter().any(|b| b.platform == Platform::Win64) {
            if let Some(dll) = library::build_windows(root, opts.native)? {
                binaries.push(built_binary(&dll)?);
            }
        }
        binaries.append(&mut extra);
        if let Some(g) = &generated {
            for path in generated::pack(&out_dir, &binaries, g)? {
                println!("wrote {}", path.display());
            }
            return Ok(());
        }
        for spec in registry::MODELS {
            let path = pack(root, &out_dir, &binaries, (spec.interface)())?;
            println!("wrote {}", path.display());
            for path in fmi3::pack(&out_dir, &binaries, (spec.interface)())? {
                println!("wrote {}", path.display());
            }
        }
        extras::run(root, &out_dir)
    })();
    if let Err(e) = result {
        eprintln!("package_fmus: {e}");
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, data: &[u8]) -> PathBuf {
        let p = std::env::temp_dir().join(format!("package_fmus_{}_{name}", std::process::id()));
        std::fs::write(&p, data).unwrap();
        p
    }

    #[test]
    fn add_binary_accepts_only_a_library_of_this_commit_for_that_platform() {
        let mut good = b"MZ\x90\x00".to_vec();
        for m in registry::MODELS {
            good.extend_from_slice(m.guid.as_bytes());
        }
        let dll = file("good.dll", &good);
        assert!(extra_binary(Platform::Win64, &dll, Platform::Linux64).is_ok());
        let e = extra_binary(Platform::Darwin64, &dll, Platform::Linux64)
            .err()
            .unwrap();
        assert!(e.contains("not a 64-bit darwin64"), "{e}");
        let e = extra_binary(Platform::Win64, &dll, Platform::Win64)
            .err()
            .unwrap();
        assert!(e.contains("builds that platform itself"), "{e}");
        let old = file(
            "old.dll",
            b"MZ\x90\x00{00000000-0000-0000-0000-000000000000}",
        );
        let e = extra_binary(Platform::Win64, &old, Platform::Linux64)
            .err()
            .unwrap();
        assert!(e.contains("not built from this commit"), "{e}");
        for p in [dll, old] {
            std::fs::remove_file(p).unwrap();
        }
    }

    #[test]
    fn arguments() {
        let args = |a: &[&str]| parse_args(a.iter().map(|s| s.to_string()));
        let o = args(&[
            "--native",
            "--add-binary",
            "win64=a.dll",
            "--add-binary=darwin64=b",
        ])
        .unwrap();
        assert!(o.native);
        assert_eq!(
            o.extra,
            vec![
                (Platform::Win64, "a.dll".into()),
                (Platform::Darwin64, "b".into())
            ]
        );
        assert!(args(&["--add-binary"]).is_err());
        assert!(args(&["--add-binary", "win64"]).is_err());
        assert!(args(&["--add-binary", "win32=x.dll"]).is_err());
        assert!(args(&["--bogus"]).is_err());
    }
}

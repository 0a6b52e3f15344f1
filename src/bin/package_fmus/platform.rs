//! FMI 2.0 binary folders: which folder and file extension a shared library goes to, and a
//! check that a file merged with `--add-binary` is a shared library of that platform.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    Darwin64,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

    /// The folder under `binaries/` (FMI 2.0 standard, section 2.1.6).
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// The platform this packager was compiled for, i.e. the target of the library it builds.
    pub fn host() -> Result<Platform, String> {
        match (std::env::consts::OS, std::env::consts::ARCH) {
            ("linux", "x86_64") => Ok(Platform::Linux64),
            ("windows", "x86_64") => Ok(Platform::Win64),
            ("macos", "x86_64" | "aarch64") => Ok(Platform::Darwin64),
            (os, arch) => Err(format!("no FMI 2.0 binary folder for {os}/{arch}")),
        }
    }

    pub fn parse(name: &str) -> Result<Platform, String> {
        Platform::ALL
            .into_iter()
            .find(|p| p.folder() == name)
            .ok_or_else(|| format!("unknown platform {name:?}: use linux64, win64 or darwin64"))
    }

    /// Does `data` start like a 64-bit shared library of this platform (ELF, PE, Mach-O)?
    pub fn matches(self, data: &[u8]) -> bool {
        match self {
            Platform::Linux64 => data.starts_with(b"\x7fELF\x02"),
            Platform::Win64 => data.starts_with(b"MZ"),
            // 64-bit Mach-O (little-endian magic) or a universal ("fat") binary
            Platform::Darwin64 => {
                data.starts_with(&[0xcf, 0xfa, 0xed, 0xfe])
                    || data.starts_with(&[0xca, 0xfe, 0xba, 0xbe])
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Platform;

    #[test]
    fn folders_round_trip_and_magic_numbers_tell_platforms_apart() {
        for p in Platform::ALL {
            assert_eq!(Platform::parse(p.folder()), Ok(p));
        }
        assert!(Platform::parse("win32").is_err());
        assert!(Platform::Linux64.matches(b"\x7fELF\x02\x01\x01"));
        assert!(!Platform::Win64.matches(b"\x7fELF\x02\x01\x01"));
        assert!(Platform::Win64.matches(b"MZ\x90\x00"));
        assert!(Platform::Darwin64.matches(&[0xcf, 0xfa, 0xed, 0xfe, 7, 0, 0, 1]));
        assert!(!Platform::Darwin64.matches(b"MZ"));
    }
}

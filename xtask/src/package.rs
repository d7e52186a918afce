//! The FMU packager: a deterministic zip archive with the model description,
//! the shared libraries (one per platform) and the generated documentation.
//!
//! Where a platform's binary goes inside the FMU depends on the FMI version:
//! [`PLATFORMS`] is that table, keyed by the FMI 3.0 platform tuple (which
//! is also the name `--lib TUPLE=PATH` takes on the command line).

use crate::error::{Context as _, Result, TaskError};
use std::io::{Cursor, Write as _};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The major FMI version of a model description, which decides the names of
/// the platform folders under `binaries/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FmiVersion {
    /// FMI 2.0 (`fmiVersion="2.0"`): `linux64`, `win64`, … .
    #[value(name = "2")]
    Fmi2,
    /// FMI 3.0 (`fmiVersion="3.0"`): platform tuples `x86_64-linux`, … .
    #[value(name = "3")]
    Fmi3,
}

impl FmiVersion {
    /// The version of a model description's `fmiVersion` attribute
    /// (`"2.0"`, `"3.0"`, or a minor release of either such as `"3.0.1"`).
    pub fn parse(fmi_version: &str) -> Result<FmiVersion> {
        match fmi_version.split('.').next() {
            Some("2") => Ok(FmiVersion::Fmi2),
            Some("3") => Ok(FmiVersion::Fmi3),
            _ => Err(TaskError::msg(format!(
                "fmiVersion=\"{fmi_version}\" is neither FMI 2.0 nor FMI 3.0"
            ))),
        }
    }
}

/// The binary format a platform's shared library must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryFormat {
    /// A 64-bit little-endian ELF shared object with this `e_machine`.
    Elf(u16),
    /// A PE/COFF DLL with this COFF `Machine`.
    Pe(u16),
}

/// One platform an FMU can carry a binary for: a row of [`PLATFORMS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The FMI 3.0 platform tuple, the name on the command line.
    pub tuple: &'static str,
    /// The folder under `binaries/` in an FMI 2.0 FMU.
    pub fmi2_folder: &'static str,
    /// The folder under `binaries/` in an FMI 3.0 FMU.
    pub fmi3_folder: &'static str,
    /// The shared-library file extension, without the dot.
    pub extension: &'static str,
    /// What the library must be.
    pub format: BinaryFormat,
    /// The Rust target that builds it (for messages).
    pub rust_target: &'static str,
}

/// `e_machine` of x86-64.
const EM_X86_64: u16 = 62;
/// `e_machine` of AArch64.
const EM_AARCH64: u16 = 183;
/// COFF `Machine` of x86-64 (AMD64).
const IMAGE_FILE_MACHINE_AMD64: u16 = 0x8664;

/// The platforms of the FMUs, by FMI version.
///
/// FMI 2.0 standardizes `linux64` and `win64` for 64-bit *x86* only; for
/// every other platform FMI 2.0.5 says to use the FMI 3.0 platform tuple,
/// hence `aarch64-linux` in both versions (docs/platforms.md: what fmpy and
/// fmusim do on aarch64).
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        tuple: "x86_64-linux",
        fmi2_folder: "linux64",
        fmi3_folder: "x86_64-linux",
        extension: "so",
        format: BinaryFormat::Elf(EM_X86_64),
        rust_target: "x86_64-unknown-linux-gnu",
    },
    Platform {
        tuple: "x86_64-windows",
        fmi2_folder: "win64",
        fmi3_folder: "x86_64-windows",
        extension: "dll",
        format: BinaryFormat::Pe(IMAGE_FILE_MACHINE_AMD64),
        rust_target: "x86_64-pc-windows-gnu",
    },
    Platform {
        tuple: "aarch64-linux",
        fmi2_folder: "aarch64-linux",
        fmi3_folder: "aarch64-linux",
        extension: "so",
        format: BinaryFormat::Elf(EM_AARCH64),
        rust_target: "aarch64-unknown-linux-gnu",
    },
];

impl Platform {
    /// The platform named `name`: its FMI 3.0 tuple or its FMI 2.0 folder name.
    pub fn named(name: &str) -> Option<&'static Platform> {
        PLATFORMS
            .iter()
            .find(|p| p.tuple == name || p.fmi2_folder == name)
    }

    /// The folder under `binaries/` for an FMU of `version`.
    pub fn folder(&self, version: FmiVersion) -> &'static str {
        match version {
            FmiVersion::Fmi2 => self.fmi2_folder,
            FmiVersion::Fmi3 => self.fmi3_folder,
        }
    }

    /// The library's path inside an FMU of `version` whose model identifier is `id`.
    pub fn archive_path(&self, version: FmiVersion, id: &str) -> String {
        format!("binaries/{}/{id}.{}", self.folder(version), self.extension)
    }

    /// Refuses `bytes` (read from `path`) unless they are a shared library for this platform.
    pub fn check_library(&self, path: &Path, bytes: &[u8]) -> Result<()> {
        let not = |what: &str| {
            TaskError::msg(format!(
                "{} is not {what}, so it cannot be the {} binary: pass the release build of \
                 the cdylib for --target {}",
                path.display(),
                self.tuple,
                self.rust_target
            ))
        };
        match self.format {
            BinaryFormat::Elf(machine) => {
                const ET_DYN: u16 = 3;
                if bytes.len() < 20 || &bytes[..4] != b"\x7fELF" {
                    return Err(not("an ELF file"));
                }
                // e_ident: class 2 = 64-bit, data 1 = little endian.
                if bytes[4] != 2 || bytes[5] != 1 {
                    return Err(not("a 64-bit little-endian ELF file"));
                }
                if u16_at(bytes, 16) != Some(ET_DYN) {
                    return Err(not("a shared object"));
                }
                if u16_at(bytes, 18) != Some(machine) {
                    return Err(not(&format!("an ELF file for {}", self.tuple)));
                }
            }
            BinaryFormat::Pe(machine) => {
                const IMAGE_FILE_DLL: u16 = 0x2000;
                if bytes.len() < 0x40 || &bytes[..2] != b"MZ" {
                    return Err(not("a Windows PE file"));
                }
                let pe = u32_at(bytes, 0x3c).map_or(usize::MAX, |o| o as usize);
                if bytes.get(pe..pe.saturating_add(4)) != Some(b"PE\0\0".as_slice()) {
                    return Err(not("a Windows PE file"));
                }
                if u16_at(bytes, pe + 4) != Some(machine) {
                    return Err(not(&format!("a PE file for {}", self.tuple)));
                }
                // COFF header: Machine, NumberOfSections, TimeDateStamp,
                // PointerToSymbolTable, NumberOfSymbols, SizeOfOptionalHeader,
                // then Characteristics at offset 18.
                if u16_at(bytes, pe + 4 + 18).is_none_or(|c| c & IMAGE_FILE_DLL == 0) {
                    return Err(not("a DLL"));
                }
            }
        }
        Ok(())
    }
}

/// The little-endian `u16` at `offset`, if the bytes reach that far.
fn u16_at(bytes: &[u8], offset: usize) -> Option<u16> {
    let b = bytes.get(offset..offset.checked_add(2)?)?;
    Some(u16::from_le_bytes([b[0], b[1]]))
}

/// The little-endian `u32` at `offset`, if the bytes reach that far.
fn u32_at(bytes: &[u8], offset: usize) -> Option<u32> {
    let b = bytes.get(offset..offset.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Where each platform's library goes in one FMU: the table's folder for
/// its FMI version, except that an FMI 2.0 FMU for aarch64 importers only
/// (`--aarch64-in-linux64`) puts the aarch64-linux library in `linux64`,
/// the folder fmpy 0.3, fmusim and the FMI Library load from on any 64-bit
/// Linux (docs/platforms.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placement {
    version: FmiVersion,
    aarch64_in_linux64: bool,
}

impl Placement {
    /// The placement for `version`; `aarch64_in_linux64` only exists in FMI 2.0.
    pub fn new(version: FmiVersion, aarch64_in_linux64: bool) -> Result<Placement> {
        if aarch64_in_linux64 && version != FmiVersion::Fmi2 {
            return Err(TaskError::msg(
                "--aarch64-in-linux64 is for FMI 2.0 FMUs: FMI 3.0 names aarch64-linux itself",
            ));
        }
        Ok(Placement {
            version,
            aarch64_in_linux64,
        })
    }

    /// The path of `platform`'s library in the FMU of model identifier `id`.
    pub fn archive_path(&self, platform: &Platform, id: &str) -> Result<String> {
        if !self.aarch64_in_linux64 {
            return Ok(platform.archive_path(self.version, id));
        }
        match platform.tuple {
            "aarch64-linux" => Ok(format!("binaries/linux64/{id}.{}", platform.extension)),
            "x86_64-linux" => Err(TaskError::msg(
                "--aarch64-in-linux64 puts the aarch64 library in binaries/linux64: \
                 the x86_64-linux one cannot go there too",
            )),
            _ => Ok(platform.archive_path(self.version, id)),
        }
    }
}

/// One `--lib` argument: `PLATFORM=PATH` (a tuple or FMI 2.0 folder name of
/// [`PLATFORMS`]), or a bare `PATH`, which means the x86-64 Linux library
/// (what `--lib` meant before the FMUs carried more than one platform).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LibArg {
    /// The platform the library is for.
    pub platform: &'static Platform,
    /// The library file.
    pub path: PathBuf,
}

impl std::str::FromStr for LibArg {
    type Err = String;

    fn from_str(arg: &str) -> std::result::Result<LibArg, String> {
        let names = || {
            PLATFORMS
                .iter()
                .map(|p| format!("{} (or {})", p.tuple, p.fmi2_folder))
                .collect::<Vec<_>>()
                .join(", ")
        };
        if let Some((name, path)) = arg.split_once('=') {
            let platform = Platform::named(name).ok_or_else(|| {
                format!(
                    "unknown platform {name:?} in --lib {arg}: use one of {}",
                    names()
                )
            })?;
            if path.is_empty() {
                return Err(format!("--lib {arg} names no file"));
            }
            return Ok(LibArg {
                platform,
                path: PathBuf::from(path),
            });
        }
        Ok(LibArg {
            platform: &PLATFORMS[0],
            path: PathBuf::from(arg),
        })
    }
}

/// The libraries of `libs` in table order, refusing a platform given twice.
pub fn by_platform(libs: &[LibArg]) -> Result<Vec<&LibArg>> {
    let mut sorted = Vec::with_capacity(libs.len());
    for platform in &PLATFORMS {
        let given: Vec<&LibArg> = libs
            .iter()
            .filter(|l| l.platform.tuple == platform.tuple)
            .collect();
        if given.len() > 1 {
            return Err(TaskError::msg(format!(
                "--lib gives {} {} times: give each platform once",
                platform.tuple,
                given.len()
            )));
        }
        sorted.extend(given);
    }
    Ok(sorted)
}

/// One file of the archive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// The path inside the archive, with `/` separators.
    pub path: String,
    /// The file contents.
    pub data: Vec<u8>,
    /// Whether the file gets the executable bit (Unix mode 0755 instead of 0644).
    pub executable: bool,
}

/// Builds the zip archive of `entries` in memory.
///
/// The result depends only on the entries: they are sorted by path, every
/// entry (and every parent directory entry, added explicitly) gets the fixed
/// timestamp 1980-01-01 00:00:00 and fixed permissions, and everything is
/// compressed with deflate at the default level.
pub fn build_zip(entries: &[Entry]) -> Result<Vec<u8>> {
    let mut sorted: Vec<&Entry> = entries.iter().collect();
    sorted.sort_by(|a, b| a.path.cmp(&b.path));
    if let Some(pair) = sorted.windows(2).find(|w| w[0].path == w[1].path) {
        return Err(TaskError::msg(format!(
            "the archive would contain {} twice",
            pair[0].path
        )));
    }

    let mut directories: Vec<String> = sorted
        .iter()
        .flat_map(|e| parent_directories(&e.path))
        .collect();
    directories.sort();
    directories.dedup();

    // Directories ("a/") and files interleave in plain byte order of their paths.
    let mut items: Vec<(&str, Option<&Entry>)> = directories
        .iter()
        .map(|d| (d.as_str(), None))
        .chain(sorted.iter().map(|e| (e.path.as_str(), Some(*e))))
        .collect();
    items.sort_by(|a, b| a.0.cmp(b.0));

    let base = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .large_file(false);
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    for (path, entry) in items {
        match entry {
            None => zip
                .add_directory(path, base.unix_permissions(0o755))
                .context(|| format!("cannot add the directory {path} to the archive"))?,
            Some(entry) => {
                let mode = if entry.executable { 0o755 } else { 0o644 };
                zip.start_file(path, base.unix_permissions(mode))
                    .context(|| format!("cannot add {path} to the archive"))?;
                zip.write_all(&entry.data)
                    .context(|| format!("cannot compress {path} into the archive"))?;
            }
        }
    }
    let cursor = zip.finish().context(|| "cannot finish the zip archive")?;
    Ok(cursor.into_inner())
}

/// The directory entries (`"a/"`, `"a/b/"`) above a file path `"a/b/c"`.
fn parent_directories(path: &str) -> Vec<String> {
    path.match_indices('/')
        .map(|(i, _)| path[..=i].to_owned())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read as _;

    fn entries() -> Vec<Entry> {
        vec![
            Entry {
                path: "modelDescription.xml".into(),
                data: b"<xml/>".to_vec(),
                executable: false,
            },
            Entry {
                path: "binaries/linux64/m.so".into(),
                data: vec![0x7f, b'E', b'L', b'F', 0, 1, 2, 3],
                executable: true,
            },
            Entry {
                path: "documentation/index.html".into(),
                data: b"<html></html>".to_vec(),
                executable: false,
            },
        ]
    }

    #[test]
    fn parents_of_nested_path() {
        assert_eq!(parent_directories("a/b/c"), vec!["a/", "a/b/"]);
        assert!(parent_directories("c").is_empty());
    }

    #[test]
    fn archive_is_deterministic_sorted_and_complete() {
        let mut reversed = entries();
        reversed.reverse();
        let a = build_zip(&entries()).unwrap();
        let b = build_zip(&reversed).unwrap();
        assert_eq!(a, b, "the order of the inputs must not matter");

        let mut archive = zip::ZipArchive::new(Cursor::new(a)).unwrap();
        let names: Vec<String> = archive.file_names().map(str::to_owned).collect();
        let mut in_order = Vec::new();
        for i in 0..archive.len() {
            let file = archive.by_index(i).unwrap();
            assert_eq!(file.last_modified(), Some(DateTime::default()));
            if !file.is_dir() {
                assert_eq!(file.compression(), CompressionMethod::Deflated);
            }
            in_order.push(file.name().to_owned());
        }
        assert_eq!(
            in_order,
            [
                "binaries/",
                "binaries/linux64/",
                "binaries/linux64/m.so",
                "documentation/",
                "documentation/index.html",
                "modelDescription.xml"
            ]
        );
        assert_eq!(names.len(), 6);
        for entry in entries() {
            let mut file = archive.by_name(&entry.path).unwrap();
            let mut data = Vec::new();
            file.read_to_end(&mut data).unwrap();
            assert_eq!(data, entry.data);
            let mode = file.unix_mode().unwrap() & 0o777;
            assert_eq!(mode, if entry.executable { 0o755 } else { 0o644 });
        }
    }

    fn platform(tuple: &str) -> &'static Platform {
        Platform::named(tuple).unwrap()
    }

    /// A minimal ELF header: 64-bit little-endian, `e_type`, `e_machine`.
    fn elf(e_type: u16, machine: u16) -> Vec<u8> {
        let mut elf = vec![0u8; 64];
        elf[..4].copy_from_slice(b"\x7fELF");
        elf[4] = 2;
        elf[5] = 1;
        elf[16..18].copy_from_slice(&e_type.to_le_bytes());
        elf[18..20].copy_from_slice(&machine.to_le_bytes());
        elf
    }

    /// A minimal PE header at offset 0x80: `machine`, `characteristics`.
    fn pe(machine: u16, characteristics: u16) -> Vec<u8> {
        let mut pe = vec![0u8; 0x80 + 24];
        pe[..2].copy_from_slice(b"MZ");
        pe[0x3c..0x40].copy_from_slice(&0x80u32.to_le_bytes());
        pe[0x80..0x84].copy_from_slice(b"PE\0\0");
        pe[0x84..0x86].copy_from_slice(&machine.to_le_bytes());
        pe[0x84 + 18..0x84 + 20].copy_from_slice(&characteristics.to_le_bytes());
        pe
    }

    #[test]
    fn platform_folders_follow_the_fmi_version() {
        let id = "m";
        let paths = |v| {
            PLATFORMS
                .iter()
                .map(|p| p.archive_path(v, id))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            paths(FmiVersion::Fmi2),
            [
                "binaries/linux64/m.so",
                "binaries/win64/m.dll",
                "binaries/aarch64-linux/m.so"
            ]
        );
        assert_eq!(
            paths(FmiVersion::Fmi3),
            [
                "binaries/x86_64-linux/m.so",
                "binaries/x86_64-windows/m.dll",
                "binaries/aarch64-linux/m.so"
            ]
        );
        assert_eq!(FmiVersion::parse("2.0").unwrap(), FmiVersion::Fmi2);
        assert_eq!(FmiVersion::parse("3.0.1").unwrap(), FmiVersion::Fmi3);
        assert!(FmiVersion::parse("1.0").is_err());
    }

    #[test]
    fn aarch64_goes_in_linux64_only_when_asked_and_only_in_fmi2() {
        let (x86, arm, win) = (
            platform("x86_64-linux"),
            platform("aarch64-linux"),
            platform("win64"),
        );
        let normal = Placement::new(FmiVersion::Fmi2, false).unwrap();
        assert_eq!(
            normal.archive_path(arm, "m").unwrap(),
            "binaries/aarch64-linux/m.so"
        );
        let arm_only = Placement::new(FmiVersion::Fmi2, true).unwrap();
        assert_eq!(
            arm_only.archive_path(arm, "m").unwrap(),
            "binaries/linux64/m.so"
        );
        assert_eq!(
            arm_only.archive_path(win, "m").unwrap(),
            "binaries/win64/m.dll"
        );
        assert!(arm_only.archive_path(x86, "m").is_err());
        assert!(Placement::new(FmiVersion::Fmi3, true).is_err());
    }

    #[test]
    fn lib_arguments_name_a_platform_or_mean_linux64() {
        let arg: LibArg = "win64=a/b.dll".parse().unwrap();
        assert_eq!(arg.platform.tuple, "x86_64-windows");
        assert_eq!(arg.path, PathBuf::from("a/b.dll"));
        let arg: LibArg = "aarch64-linux=x.so".parse().unwrap();
        assert_eq!(arg.platform.fmi2_folder, "aarch64-linux");
        let arg: LibArg = "target/release/libm.so".parse().unwrap();
        assert_eq!(arg.platform.tuple, "x86_64-linux");
        let err = "arm=x.so".parse::<LibArg>().unwrap_err();
        assert!(err.contains("unknown platform") && err.contains("x86_64-windows"));
        assert!("linux64=".parse::<LibArg>().is_err());

        let twice: Vec<LibArg> = ["linux64=a.so", "x86_64-linux=b.so"]
            .iter()
            .map(|a| a.parse().unwrap())
            .collect();
        assert!(by_platform(&twice)
            .unwrap_err()
            .to_string()
            .contains("2 times"));
        let mixed: Vec<LibArg> = ["aarch64-linux=c.so", "win64=b.dll", "a.so"]
            .iter()
            .map(|a| a.parse().unwrap())
            .collect();
        let order: Vec<&str> = by_platform(&mixed)
            .unwrap()
            .iter()
            .map(|l| l.platform.tuple)
            .collect();
        assert_eq!(order, ["x86_64-linux", "x86_64-windows", "aarch64-linux"]);
    }

    #[test]
    fn library_checks_refuse_another_platforms_binary() {
        let p = Path::new("x");
        let (linux, windows, arm) = (
            platform("linux64"),
            platform("win64"),
            platform("aarch64-linux"),
        );
        let err = linux.check_library(p, b"not an elf").unwrap_err();
        assert!(err.to_string().contains("not an ELF file"));
        linux.check_library(p, &elf(3, 62)).unwrap();
        assert!(
            linux.check_library(p, &elf(2, 62)).is_err(),
            "an executable"
        );
        assert!(linux.check_library(p, &elf(3, 183)).is_err(), "aarch64");
        arm.check_library(p, &elf(3, 183)).unwrap();
        assert!(arm.check_library(p, &elf(3, 62)).is_err());
        windows.check_library(p, &pe(0x8664, 0x2022)).unwrap();
        assert!(
            windows.check_library(p, &pe(0x8664, 0x0022)).is_err(),
            "an .exe"
        );
        assert!(
            windows.check_library(p, &pe(0xaa64, 0x2022)).is_err(),
            "ARM64"
        );
        assert!(windows.check_library(p, &elf(3, 62)).is_err());
        assert!(linux.check_library(p, &pe(0x8664, 0x2022)).is_err());
        let mut truncated = pe(0x8664, 0x2022);
        truncated.truncate(0x82);
        assert!(windows.check_library(p, &truncated).is_err());
    }

    #[test]
    fn duplicate_paths_are_refused() {
        let mut twice = entries();
        twice.push(twice[0].clone());
        let err = build_zip(&twice).unwrap_err();
        assert!(err.to_string().contains("twice"));
    }
}

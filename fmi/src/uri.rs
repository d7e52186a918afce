//! `fmuResourceLocation` URIs: `file:///p`, `file:/p`, `file://localhost/p`,
//! percent-encoded or not, with or without a trailing slash, and plain paths.

use percent_encoding::percent_decode_str;
use std::path::{Path, PathBuf};

/// The file a String parameter names: an absolute path, or a path relative
/// to the FMU's `resources` directory (from `fmuResourceLocation`).
/// `parameter` is the parameter's name, for the error message.
pub fn resource_file(
    parameter: &str,
    name: &str,
    resources: Option<&Path>,
) -> Result<PathBuf, String> {
    let path = Path::new(name);
    if path.is_absolute() {
        Ok(path.to_path_buf())
    } else {
        resources.map(|dir| dir.join(path)).ok_or_else(|| {
            format!(
                "{parameter} \"{name}\" is relative, but the importer gave no usable fmuResourceLocation; give an absolute path"
            )
        })
    }
}

/// The local directory a resource location names, or why it names none.
pub fn resource_directory(location: &str) -> Result<PathBuf, String> {
    let rest = match location.strip_prefix("file:") {
        None if location.contains("://") => {
            return Err(format!(
                "resource location \"{location}\" is not a file: URI"
            ))
        }
        None => location,
        Some(rest) => {
            if let Some(authority_and_path) = rest.strip_prefix("//") {
                match authority_and_path.find('/') {
                    Some(0) => authority_and_path,
                    Some(i) if authority_and_path.get(..i) == Some("localhost") => {
                        authority_and_path.get(i..).unwrap_or("/")
                    }
                    _ => {
                        return Err(format!(
                            "resource location \"{location}\" names a remote host; only local files are supported"
                        ))
                    }
                }
            } else {
                rest
            }
        }
    };
    let decoded = percent_decode_str(rest).decode_utf8().map_err(|_| {
        format!("resource location \"{location}\" is not valid UTF-8 after percent-decoding")
    })?;
    if decoded.is_empty() {
        return Err("resource location is empty".to_string());
    }
    let trimmed = decoded.trim_end_matches('/');
    Ok(PathBuf::from(if trimmed.is_empty() {
        "/"
    } else {
        trimmed
    }))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn understands_the_forms_importers_send() {
        for (uri, path) in [
            ("file:///data/a%20b/resources", "/data/a b/resources"),
            ("file:///data/a%20b/resources/", "/data/a b/resources"),
            ("file:/data/res", "/data/res"),
            ("file://localhost/data/res/", "/data/res"),
            ("/plain/path", "/plain/path"),
            ("relative/dir", "relative/dir"),
        ] {
            assert_eq!(
                resource_directory(uri).unwrap(),
                PathBuf::from(path),
                "{uri}"
            );
        }
    }

    #[test]
    fn refuses_what_is_not_a_local_directory() {
        for uri in ["http://host/x", "file://server/share", "", "file:///%FF%FE"] {
            assert!(resource_directory(uri).is_err(), "{uri}");
        }
    }
}

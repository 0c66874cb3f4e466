//! Turning the importer's resource location into a folder: FMI 2 passes a percent-encoded
//! `file:` URI, FMI 3 a plain path (with or without trailing separator, or NULL).

use std::path::PathBuf;

use percent_encoding::percent_decode_str;

/// The folder named by an FMI 2 `fmuResourceLocation`. Accepts `file:///p`, `file://localhost/p`
/// and `file:/p`; NULL or empty gives `Ok(None)`; other schemes or hosts are an error.
pub fn fmi2_resource_dir(uri: Option<&str>) -> Result<Option<PathBuf>, String> {
    let Some(uri) = uri.filter(|u| !u.is_empty()) else {
        return Ok(None);
    };
    let rest = match uri.get(..5) {
        Some(scheme) if scheme.eq_ignore_ascii_case("file:") => &uri[5..],
        _ => return Err(format!("resource location `{uri}` is not a file: URI")),
    };
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let slash = authority_and_path
                .find('/')
                .unwrap_or(authority_and_path.len());
            let (host, path) = authority_and_path.split_at(slash);
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!(
                    "resource location `{uri}` names a remote host `{host}`"
                ));
            }
            path
        }
        None => rest,
    };
    let decoded = percent_decode_str(path)
        .decode_utf8()
        .map_err(|_| format!("resource location `{uri}` does not decode to UTF-8"))?;
    Ok(Some(windows_drive_fix(&decoded)))
}

/// `/C:/x` (from `file:///C:/x`) is `C:/x` on Windows; elsewhere paths are kept as they are.
fn windows_drive_fix(path: &str) -> PathBuf {
    let bytes = path.as_bytes();
    if cfg!(windows) && bytes.len() >= 3 && bytes[0] == b'/' && bytes[2] == b':' {
        PathBuf::from(&path[1..])
    } else {
        PathBuf::from(path)
    }
}

/// The folder named by an FMI 3 `resourcePath`; NULL or empty gives `None`.
pub fn fmi3_resource_dir(path: Option<&str>) -> Option<PathBuf> {
    path.filter(|p| !p.is_empty()).map(PathBuf::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_fmi2_uris() {
        let p = |u| fmi2_resource_dir(Some(u)).unwrap().unwrap();
        assert_eq!(
            p("file:///tmp/a%20b/resources/"),
            PathBuf::from("/tmp/a b/resources/")
        );
        assert_eq!(p("file://localhost/tmp/x"), PathBuf::from("/tmp/x"));
        assert_eq!(p("file:/tmp/x%2Fy"), PathBuf::from("/tmp/x/y"));
        assert_eq!(p("FILE:///tmp"), PathBuf::from("/tmp"));
        assert_eq!(fmi2_resource_dir(None), Ok(None));
        assert_eq!(fmi2_resource_dir(Some("")), Ok(None));
        assert!(fmi2_resource_dir(Some("http://example/x")).is_err());
        assert!(fmi2_resource_dir(Some("file://server/share")).is_err());
    }

    #[test]
    fn fmi3_paths_are_plain() {
        assert_eq!(
            fmi3_resource_dir(Some("/a b/res")),
            Some(PathBuf::from("/a b/res"))
        );
        assert_eq!(fmi3_resource_dir(None), None);
    }
}

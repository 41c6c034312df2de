//! Interpreting `fmuResourceLocation`: an IETF URI of the unpacked `resources/` folder.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;
use std::path::PathBuf;

/// Turns a resource location into a folder path.
///
/// Accepts `file:///abs/path`, `file://localhost/abs/path` and `file:/abs/path`, with or
/// without a trailing slash, percent-encoded or not. `None` or empty gives `Ok(None)`;
/// any other scheme is an error that names it.
pub fn resource_path(location: Option<&str>) -> Result<Option<PathBuf>, String> {
    let Some(location) = location.filter(|l| !l.is_empty()) else {
        return Ok(None);
    };
    let rest = location
        .strip_prefix("file:")
        .ok_or_else(|| format!("Unsupported resource location '{location}': expected a file: URI"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        // An authority follows: empty or `localhost` is this machine.
        let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "Unsupported resource location '{location}': host '{host}' is not local"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "Unsupported resource location '{location}': the path is not absolute"
        ));
    }
    let mut bytes = percent_decode(path).map_err(|e| format!("Bad resource location '{location}': {e}"))?;
    while bytes.len() > 1 && bytes.last() == Some(&b'/') {
        bytes.pop();
    }
    Ok(Some(PathBuf::from(OsString::from_vec(bytes))))
}

fn percent_decode(s: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(s.len());
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3).ok_or("truncated percent escape")?;
            let hex = std::str::from_utf8(hex).map_err(|_| "bad percent escape")?;
            out.push(u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape %{hex}"))?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> PathBuf {
        resource_path(Some(s)).unwrap().unwrap()
    }

    #[test]
    fn accepts_the_common_spellings() {
        assert_eq!(p("file:///tmp/a%20b/resources/"), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(p("file:///tmp/res"), PathBuf::from("/tmp/res"));
        assert_eq!(p("file:/tmp/res/"), PathBuf::from("/tmp/res"));
        assert_eq!(p("file://localhost/tmp/res"), PathBuf::from("/tmp/res"));
        assert_eq!(p("file:///"), PathBuf::from("/"));
    }

    #[test]
    fn missing_location_is_none() {
        assert_eq!(resource_path(None).unwrap(), None);
        assert_eq!(resource_path(Some("")).unwrap(), None);
    }

    #[test]
    fn rejects_what_it_cannot_read() {
        assert!(resource_path(Some("http://x/y")).unwrap_err().contains("file: URI"));
        assert!(resource_path(Some("file://server/share"))
            .unwrap_err()
            .contains("not local"));
        assert!(resource_path(Some("file:///a%2")).is_err());
        assert!(resource_path(Some("file:relative/path")).is_err());
    }
}

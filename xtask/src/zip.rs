//! The `.fmu` and `.ssp` archives, written by the `zip` crate: deflated entries, fixed
//! timestamps (1980-01-01) so that the same inputs give the same archive, ZIP64 where an
//! entry needs it.

use std::io::{self, Cursor, Write};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// The archive of `entries` (path inside the archive, contents); a path ending in `/` is a
/// folder entry.
pub fn write_zip(entries: &[(String, Vec<u8>)]) -> io::Result<Vec<u8>> {
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, data) in entries {
        if name.ends_with('/') {
            zip.add_directory(name.as_str(), options.unix_permissions(0o755))?;
        } else {
            zip.start_file(name.as_str(), options.large_file(data.len() as u64 >= u32::MAX as u64))?;
            zip.write_all(data)?;
        }
    }
    Ok(zip.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use std::io::Read;

    use super::*;

    fn entries() -> Vec<(String, Vec<u8>)> {
        vec![
            ("modelDescription.xml".into(), b"<x/>".repeat(1000)),
            ("binaries/".into(), Vec::new()),
            (
                "binaries/linux64/A.so".into(),
                (0..=255u8).cycle().take(70_000).collect(),
            ),
        ]
    }

    #[test]
    fn archives_read_back_deflated_and_reproducible() {
        let bytes = write_zip(&entries()).unwrap();
        assert_eq!(bytes, write_zip(&entries()).unwrap(), "same entries, same archive");
        let mut archive = zip::ZipArchive::new(Cursor::new(&bytes)).unwrap();
        assert_eq!(archive.len(), 3);
        for (name, data) in entries() {
            let mut f = archive.by_name(&name).unwrap();
            assert_eq!(f.is_dir(), name.ends_with('/'));
            if !f.is_dir() {
                assert_eq!(f.compression(), CompressionMethod::Deflated);
                assert!(
                    f.compressed_size() < f.size() / 4,
                    "{name}: {} of {}",
                    f.compressed_size(),
                    f.size()
                );
                let mut back = Vec::new();
                f.read_to_end(&mut back).unwrap();
                assert_eq!(back, data);
            }
        }
    }
}

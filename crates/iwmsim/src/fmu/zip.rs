//! A minimal ZIP writer (deflate, no ZIP64): what an FMU archive needs, on the deflate and
//! CRC-32 crates the PNG encoder already brings.

use std::io::Write as _;

use crate::error::{Error, Result};

/// One file of the archive.
#[derive(Debug, Clone)]
pub struct ZipEntry {
    /// Path inside the archive, `/`-separated.
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
    /// Whether it is executable (a shared library), for the Unix permission bits.
    pub executable: bool,
}

fn u16le(out: &mut Vec<u8>, x: u16) {
    out.extend_from_slice(&x.to_le_bytes());
}

fn u32le(out: &mut Vec<u8>, x: u32) {
    out.extend_from_slice(&x.to_le_bytes());
}

/// The archive of `entries`, in order.
pub fn zip(entries: &[ZipEntry]) -> Result<Vec<u8>> {
    let too_big = |what: &str| Error::Input(format!("{what} is too large for a ZIP archive without ZIP64 (4 GiB)"));
    let mut out = Vec::new();
    let mut central = Vec::new();
    // 1980-01-01 00:00, the DOS epoch: the archive does not depend on when it was written.
    let (time, date) = (0u16, (1 << 5) | 1);
    for e in entries {
        let mut enc = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(&e.bytes).map_err(|err| Error::Input(format!("cannot compress {}: {err}", e.name)))?;
        let data = enc.finish().map_err(|err| Error::Input(format!("cannot compress {}: {err}", e.name)))?;
        let crc = crc32fast::hash(&e.bytes);
        let size = u32::try_from(e.bytes.len()).map_err(|_| too_big(&e.name))?;
        let packed = u32::try_from(data.len()).map_err(|_| too_big(&e.name))?;
        let offset = u32::try_from(out.len()).map_err(|_| too_big("the archive"))?;
        let name_len = u16::try_from(e.name.len()).map_err(|_| too_big(&e.name))?;
        // Local file header.
        u32le(&mut out, 0x0403_4b50);
        for x in [20, 0, 8, time, date] {
            u16le(&mut out, x);
        }
        for x in [crc, packed, size] {
            u32le(&mut out, x);
        }
        u16le(&mut out, name_len);
        u16le(&mut out, 0);
        out.extend_from_slice(e.name.as_bytes());
        out.extend_from_slice(&data);
        // Central directory header: made by Unix (3) so the permission bits are read.
        u32le(&mut central, 0x0201_4b50);
        for x in [(3 << 8) | 20, 20, 0, 8, time, date] {
            u16le(&mut central, x);
        }
        for x in [crc, packed, size] {
            u32le(&mut central, x);
        }
        for x in [name_len, 0, 0, 0, 0] {
            u16le(&mut central, x);
        }
        let mode: u32 = if e.executable { 0o100755 } else { 0o100644 };
        u32le(&mut central, mode << 16);
        u32le(&mut central, offset);
        central.extend_from_slice(e.name.as_bytes());
    }
    let count = u16::try_from(entries.len()).map_err(|_| too_big("the number of files"))?;
    let cd_offset = u32::try_from(out.len()).map_err(|_| too_big("the archive"))?;
    let cd_size = u32::try_from(central.len()).map_err(|_| too_big("the central directory"))?;
    out.extend_from_slice(&central);
    u32le(&mut out, 0x0605_4b50);
    for x in [0, 0, count, count] {
        u16le(&mut out, x);
    }
    u32le(&mut out, cd_size);
    u32le(&mut out, cd_offset);
    u16le(&mut out, 0);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use std::io::Read as _;

    use super::*;

    /// Reads the archive back by its central directory (the ZIP format's own layout), inflating
    /// each file and checking its CRC-32.
    fn unzip(bytes: &[u8]) -> Vec<(String, Vec<u8>, u32)> {
        let rd16 = |at: usize| u16::from_le_bytes([bytes[at], bytes[at + 1]]) as usize;
        let rd32 = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let eocd = bytes.len() - 22;
        assert_eq!(rd32(eocd), 0x0605_4b50);
        let (count, mut at) = (rd16(eocd + 10), rd32(eocd + 16));
        let mut files = Vec::new();
        for _ in 0..count {
            assert_eq!(rd32(at), 0x0201_4b50);
            let (crc, packed, size, name_len) = (rd32(at + 16), rd32(at + 20), rd32(at + 24), rd16(at + 28));
            let mode = (rd32(at + 38) >> 16) as u32;
            let local = rd32(at + 42);
            let name = String::from_utf8(bytes[at + 46..at + 46 + name_len].to_vec()).unwrap();
            assert_eq!(rd32(local), 0x0403_4b50);
            let data_at = local + 30 + rd16(local + 26) + rd16(local + 28);
            let mut data = Vec::new();
            flate2::read::DeflateDecoder::new(&bytes[data_at..data_at + packed]).read_to_end(&mut data).unwrap();
            assert_eq!(data.len(), size);
            assert_eq!(crc32fast::hash(&data) as usize, crc, "{name}");
            files.push((name, data, mode));
            at += 46 + name_len;
        }
        files
    }

    #[test]
    fn an_archive_reads_back_to_its_files() {
        let big: Vec<u8> = (0..200_000u32).map(|i| (i * 7 % 251) as u8).collect();
        let entries = vec![
            ZipEntry { name: "modelDescription.xml".into(), bytes: b"<x/>".to_vec(), executable: false },
            ZipEntry { name: "binaries/linux64/a.so".into(), bytes: big.clone(), executable: true },
            ZipEntry { name: "empty.txt".into(), bytes: Vec::new(), executable: false },
        ];
        let files = unzip(&zip(&entries).unwrap());
        assert_eq!(files.len(), 3);
        for ((name, data, mode), e) in files.iter().zip(&entries) {
            assert_eq!((name, data), (&e.name, &e.bytes));
            assert_eq!(*mode, if e.executable { 0o100755 } else { 0o100644 });
        }
    }
}

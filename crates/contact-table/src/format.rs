//! The binary table file: magic bytes, format version, payload length, a bincode (2.0, serde)
//! payload, and an FNV-1a checksum of the payload. All integers little-endian.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "ANISOTBL"
//! 8       4     format version (u32)
//! 12      8     payload length L (u64)
//! 20      L     bincode standard-config encoding of ModulusTable
//! 20+L    8     FNV-1a 64 of the payload (u64)
//! ```
//!
//! The encoding lives only here, so it can be swapped (bincode carries an "unmaintained"
//! advisory; postcard is the usual replacement).

use std::path::Path;

use crate::error::TableError;
use crate::table::{ModulusTable, TableData};

pub const MAGIC: &[u8; 8] = b"ANISOTBL";
/// Bumped whenever the payload layout or the meaning of a field changes.
pub const FORMAT_VERSION: u32 = 1;
const HEADER: usize = 20;

/// FNV-1a, 64-bit.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

pub fn to_bytes(table: &ModulusTable) -> Vec<u8> {
    data_to_bytes(table.data())
}

/// The file bytes of stored table content, valid or not (so tests can write a well-formed file
/// holding inconsistent data).
pub fn data_to_bytes(data: &TableData) -> Vec<u8> {
    let payload = bincode::serde::encode_to_vec(data, bincode::config::standard())
        .expect("a table always encodes");
    let mut out = Vec::with_capacity(HEADER + payload.len() + 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out
}

pub fn from_bytes(bytes: &[u8]) -> Result<ModulusTable, TableError> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(TableError::NotATable {
            found: bytes[..bytes.len().min(8)].to_vec(),
        });
    }
    if bytes.len() < HEADER {
        return Err(TableError::Truncated {
            expected: HEADER as u64,
            found: bytes.len() as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(TableError::Version {
            found: version,
            expected: FORMAT_VERSION,
        });
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().unwrap());
    let have = (bytes.len() - HEADER) as u64;
    if have < len.saturating_add(8) {
        return Err(TableError::Truncated {
            expected: len.saturating_add(8),
            found: have,
        });
    }
    let payload = &bytes[HEADER..HEADER + len as usize];
    let stored = u64::from_le_bytes(
        bytes[HEADER + len as usize..HEADER + len as usize + 8]
            .try_into()
            .unwrap(),
    );
    let found = fnv1a(payload);
    if found != stored {
        return Err(TableError::Checksum {
            expected: stored,
            found,
        });
    }
    if have > len + 8 {
        return Err(TableError::Inconsistent(format!(
            "{} trailing bytes after the checksum",
            have - len - 8
        )));
    }
    let (data, used): (TableData, usize) =
        bincode::serde::decode_from_slice(payload, bincode::config::standard())
            .map_err(|e| TableError::Decode(e.to_string()))?;
    if used != payload.len() {
        return Err(TableError::Decode(format!(
            "{} unread payload bytes",
            payload.len() - used
        )));
    }
    ModulusTable::from_data(data)
}

pub fn write(table: &ModulusTable, path: &Path) -> Result<(), TableError> {
    std::fs::write(path, to_bytes(table)).map_err(|source| TableError::Io {
        path: path.display().to_string(),
        source,
    })
}

pub fn read(path: &Path) -> Result<ModulusTable, TableError> {
    let bytes = std::fs::read(path).map_err(|source| TableError::Io {
        path: path.display().to_string(),
        source,
    })?;
    from_bytes(&bytes)
}

/// The file name of a table: `<material>-<law>.bin`.
pub fn file_name(material: &str, law: crate::table::Law) -> String {
    format!("{material}-{}.bin", law.name())
}

//! The bytes of a bag, read by position: an open file (never held whole, so memory does not
//! grow with the bag's length) or, for tests and in-memory callers, a buffer.
//!
//! Every read is bounded by the caller (a record's declared length, already checked against
//! the file's length and the reader's caps); a read that fails after the open (the file was
//! truncated or swapped under us) is damage at that offset, never a panic.

use std::fs::File;
use std::io;
use std::os::unix::fs::FileExt;

use crate::bag::Damage;

/// Bytes hashed per read when a CRC covers a long range.
const CRC_BLOCK: usize = 1 << 20;

pub(super) enum Source {
    File { file: File, len: u64 },
    Memory(Vec<u8>),
}

impl Source {
    pub(super) fn file(file: File) -> io::Result<Source> {
        let len = file.metadata()?.len();
        Ok(Source::File { file, len })
    }

    /// Length of the file when it was opened.
    pub(super) fn len(&self) -> u64 {
        match self {
            Source::File { len, .. } => *len,
            Source::Memory(bytes) => bytes.len() as u64,
        }
    }

    /// The `len` bytes at `offset`, or the damage of a range past the end or a failed read.
    pub(super) fn read_at(&self, offset: u64, len: usize) -> Result<Vec<u8>, Damage> {
        let end = offset.checked_add(len as u64).filter(|&e| e <= self.len());
        let Some(end) = end else {
            return Err(at(
                offset,
                format!("{len} bytes would run past the end of the file"),
            ));
        };
        match self {
            Source::Memory(bytes) => {
                let range = usize::try_from(offset).ok().zip(usize::try_from(end).ok());
                range
                    .and_then(|(s, e)| bytes.get(s..e))
                    .map(<[u8]>::to_vec)
                    .ok_or_else(|| at(offset, "range outside the buffer".into()))
            }
            Source::File { file, .. } => {
                let mut buf = vec![0; len];
                file.read_exact_at(&mut buf, offset)
                    .map_err(|e| at(offset, format!("cannot read {len} bytes: {e}")))?;
                Ok(buf)
            }
        }
    }

    /// The CRC-32 of the bytes in `[start, end)`, read a block at a time.
    pub(super) fn crc(&self, start: u64, end: u64) -> Result<u32, Damage> {
        let mut hasher = crc32fast::Hasher::new();
        let mut pos = start;
        while pos < end {
            let n = usize::try_from(end - pos)
                .unwrap_or(usize::MAX)
                .min(CRC_BLOCK);
            match self {
                Source::Memory(bytes) => {
                    let s = usize::try_from(pos).unwrap_or(usize::MAX);
                    let block = bytes
                        .get(s..s.saturating_add(n))
                        .ok_or_else(|| at(pos, "range outside the buffer".into()))?;
                    hasher.update(block);
                }
                Source::File { .. } => hasher.update(&self.read_at(pos, n)?),
            }
            pos += n as u64;
        }
        Ok(hasher.finalize())
    }
}

fn at(offset: u64, reason: String) -> Damage {
    Damage { offset, reason }
}

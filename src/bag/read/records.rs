//! Framing MCAP records with checked arithmetic: opcode, length, body, and the check that every
//! length-prefixed string of a record fits it before `mcap::parse_record` sees the bytes.

use mcap::records::{op, Record};

use super::PREFIX;
use crate::bag::Damage;

/// One record of the file: opcode, body, and where it starts and ends.
pub(super) struct Frame<'a> {
    pub(super) opcode: u8,
    pub(super) body: &'a [u8],
    pub(super) end: usize,
}

pub(super) fn damage(offset: usize, reason: impl Into<String>) -> Damage {
    Damage {
        offset: offset as u64,
        reason: reason.into(),
    }
}

pub(super) fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    let b = bytes.get(at..at.checked_add(8)?)?;
    b.try_into().ok().map(u64::from_le_bytes)
}

pub(super) fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    b.try_into().ok().map(u32::from_le_bytes)
}

/// The record starting at `pos`, or the damage that stops reading there.
pub(super) fn frame_at(bytes: &[u8], pos: usize) -> Result<Frame<'_>, Damage> {
    let (Some(&opcode), Some(len)) = (bytes.get(pos), u64_at(bytes, pos + 1)) else {
        return Err(damage(
            pos,
            "file cut off inside a record header (truncated)",
        ));
    };
    let end = usize::try_from(len)
        .ok()
        .and_then(|len| (pos + PREFIX).checked_add(len))
        .filter(|&end| end <= bytes.len());
    let Some(end) = end else {
        let reason = format!(
            "record (opcode 0x{opcode:02x}) of {len} bytes runs past the end of the \
             {}-byte file (truncated, or its length is corrupt)",
            bytes.len()
        );
        return Err(damage(pos, reason));
    };
    Ok(Frame {
        opcode,
        body: &bytes[pos + PREFIX..end],
        end,
    })
}

/// Takes a `u32`-length-prefixed field off the front of `b`.
pub(super) fn take_prefixed<'a>(b: &mut &'a [u8]) -> Option<&'a [u8]> {
    let (len, rest) = b.split_first_chunk::<4>()?;
    let n = usize::try_from(u32::from_le_bytes(*len)).ok()?;
    let field = rest.get(..n)?;
    *b = rest.get(n..)?;
    Some(field)
}

pub(super) fn skip(b: &mut &[u8], n: usize) -> Option<()> {
    *b = b.get(n..)?;
    Some(())
}

/// Whether every length-prefixed field of a schema, channel or chunk-index record lies inside
/// the record, so that parsing it cannot allocate for a corrupt length.
pub(super) fn lengths_fit(opcode: u8, mut b: &[u8]) -> bool {
    let b = &mut b;
    let fits = match opcode {
        op::SCHEMA => skip(b, 2).and_then(|()| {
            take_prefixed(b)?;
            take_prefixed(b)?;
            take_prefixed(b).map(|_| ())
        }),
        op::CHANNEL => skip(b, 4).and_then(|()| {
            take_prefixed(b)?;
            take_prefixed(b)?;
            let mut map = take_prefixed(b)?;
            while !map.is_empty() {
                take_prefixed(&mut map)?;
                take_prefixed(&mut map)?;
            }
            Some(())
        }),
        op::CHUNK_INDEX => skip(b, 32).and_then(|()| {
            take_prefixed(b)?;
            skip(b, 8)?;
            take_prefixed(b)?;
            skip(b, 16)
        }),
        _ => Some(()),
    };
    fits.is_some()
}

/// Whether the records of an uncompressed chunk (its `body`, after opcode and length) each end
/// inside the chunk's records field. The `mcap` reader subtracts a record's length from what
/// is left of the chunk unchecked, so a record that overruns it must not reach the reader.
/// Compressed chunks are bounded by their decompressed size instead.
pub(super) fn chunk_records_fit(body: &[u8]) -> bool {
    let fits = || {
        let mut b = body;
        skip(&mut b, 28)?;
        let compression = take_prefixed(&mut b)?;
        if !compression.is_empty() {
            return Some(());
        }
        let len = usize::try_from(u64_at(b, 0)?).ok()?;
        let records = b.get(8..8usize.checked_add(len)?)?;
        let mut pos = 0;
        while pos < records.len() {
            let record_len = usize::try_from(u64_at(records, pos + 1)?).ok()?;
            pos = pos.checked_add(PREFIX)?.checked_add(record_len)?;
        }
        (pos == records.len()).then_some(())
    };
    fits().is_some()
}

pub(super) fn parse(opcode: u8, body: &[u8]) -> Result<Record<'_>, String> {
    if !lengths_fit(opcode, body) {
        return Err(format!(
            "record (opcode 0x{opcode:02x}) has a field longer than itself"
        ));
    }
    mcap::parse_record(opcode, body).map_err(|e| e.to_string())
}

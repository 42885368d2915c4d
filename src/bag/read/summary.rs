//! The well-formed path: the footer, the summary and data-section CRCs and the summary's chunk
//! indexes, checked before a file is read through its summary.

use mcap::records::{op, ChunkIndex, Record, Statistics};

use super::chunks::ChannelTable;
use super::records::{damage, frame_at, parse, u32_at, u64_at};
use super::{ChunkSpan, Index, DATA_END_RECORD, FOOTER_AND_MAGIC, PREFIX};
use crate::bag::Damage;

/// Why a file is not read through its summary: `Some` damage, or `None` when it simply has
/// no usable summary (written without one, or without chunks).
pub(super) type NotIndexed = Option<Damage>;

pub(super) fn index(bytes: &[u8]) -> Result<Index, NotIndexed> {
    let footer_pos = check_footer(bytes)?;
    let summary_start = summary_start(bytes, footer_pos)?;
    check_summary_crc(bytes, summary_start, footer_pos)?;
    let data_end = check_data_end(bytes, summary_start)?;
    let index = read_summary(bytes, summary_start, footer_pos)?;
    if index.chunks.is_empty() {
        return Err(None);
    }
    for c in &index.chunks {
        let inside = c.offset >= 8
            && c.offset
                .checked_add(c.length)
                .is_some_and(|e| e <= data_end);
        if !inside {
            return Err(Some(damage(
                footer_pos,
                "a chunk index points outside the data section",
            )));
        }
    }
    Ok(index)
}

/// Position of the footer record, after checking the end magic.
pub(super) fn check_footer(bytes: &[u8]) -> Result<usize, NotIndexed> {
    let len = bytes.len();
    let unfinished = "no footer and end magic: the recording was not finished (killed?) \
                      or the file is truncated";
    if len < 8 + FOOTER_AND_MAGIC || !bytes.ends_with(mcap::MAGIC) {
        return Err(Some(damage(len, unfinished)));
    }
    let pos = len - FOOTER_AND_MAGIC;
    if bytes[pos] != op::FOOTER || u64_at(bytes, pos + 1) != Some(20) {
        return Err(Some(damage(pos, "no footer record before the end magic")));
    }
    Ok(pos)
}

pub(super) fn summary_start(bytes: &[u8], footer_pos: usize) -> Result<usize, NotIndexed> {
    let start = u64_at(bytes, footer_pos + PREFIX).unwrap_or(0);
    if start == 0 {
        return Err(None);
    }
    usize::try_from(start)
        .ok()
        .filter(|&s| s >= 8 + DATA_END_RECORD && s <= footer_pos)
        .ok_or_else(|| {
            Some(damage(
                footer_pos,
                "the footer's summary offset is out of range",
            ))
        })
}

pub(super) fn check_summary_crc(
    bytes: &[u8],
    start: usize,
    footer_pos: usize,
) -> Result<(), NotIndexed> {
    let saved = u32_at(bytes, footer_pos + PREFIX + 16).unwrap_or(0);
    let calculated = crc32fast::hash(&bytes[start..footer_pos + PREFIX + 16]);
    if saved != 0 && saved != calculated {
        let reason =
            format!("summary section CRC mismatch (saved {saved:08x}, found {calculated:08x})");
        return Err(Some(damage(start, reason)));
    }
    Ok(())
}

/// Checks the data-end record just before the summary and the data-section CRC; returns the
/// data-end record's position.
pub(super) fn check_data_end(bytes: &[u8], summary_start: usize) -> Result<u64, NotIndexed> {
    let pos = summary_start - DATA_END_RECORD;
    if bytes[pos] != op::DATA_END || u64_at(bytes, pos + 1) != Some(4) {
        return Err(Some(damage(pos, "no data-end record before the summary")));
    }
    let saved = u32_at(bytes, pos + PREFIX).unwrap_or(0);
    let calculated = crc32fast::hash(&bytes[..pos]);
    if saved != 0 && saved != calculated {
        return Err(Some(data_crc_damage(pos, saved, calculated)));
    }
    Ok(pos as u64)
}

pub(super) fn data_crc_damage(pos: usize, saved: u32, calculated: u32) -> Damage {
    let reason = format!(
        "data section CRC mismatch (saved {saved:08x}, found {calculated:08x}): bytes outside \
         the chunks are damaged"
    );
    damage(pos, reason)
}

pub(super) fn read_summary(
    bytes: &[u8],
    start: usize,
    footer_pos: usize,
) -> Result<Index, NotIndexed> {
    let mut index = Index {
        channels: ChannelTable::default(),
        chunks: Vec::new(),
        message_count: None,
    };
    let mut pos = start;
    while pos < footer_pos {
        let frame = frame_at(bytes, pos).map_err(Some)?;
        let fail = |reason: String| Some(damage(pos, format!("summary record unusable: {reason}")));
        match frame.opcode {
            op::SCHEMA | op::CHANNEL => {
                index.channels.add(frame.opcode, frame.body).map_err(fail)?
            }
            op::CHUNK_INDEX => index.chunks.push(chunk_span(frame.body).map_err(fail)?),
            op::STATISTICS => index.message_count = Some(statistics(frame.body).map_err(fail)?),
            op::METADATA_INDEX | op::ATTACHMENT_INDEX | op::SUMMARY_OFFSET => {}
            other => {
                return Err(fail(format!(
                    "unexpected opcode 0x{other:02x} in the summary"
                )))
            }
        }
        pos = frame.end;
    }
    if pos != footer_pos {
        return Err(Some(damage(pos, "the summary overlaps the footer")));
    }
    Ok(index)
}

pub(super) fn chunk_span(body: &[u8]) -> Result<ChunkSpan, String> {
    let Record::ChunkIndex(ChunkIndex {
        message_start_time,
        message_end_time,
        chunk_start_offset,
        chunk_length,
        ..
    }) = parse(op::CHUNK_INDEX, body)?
    else {
        return Err("not a chunk index".into());
    };
    Ok(ChunkSpan {
        offset: chunk_start_offset,
        length: chunk_length,
        start: message_start_time,
        end: message_end_time,
    })
}

pub(super) fn statistics(body: &[u8]) -> Result<u64, String> {
    match parse(op::STATISTICS, body)? {
        Record::Statistics(Statistics { message_count, .. }) => Ok(message_count),
        _ => Err("not a statistics record".into()),
    }
}

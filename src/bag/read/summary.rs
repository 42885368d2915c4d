//! The well-formed path: the footer, the summary and data-section CRCs and the summary's chunk
//! indexes, checked before a file is read through its summary.

use mcap::records::{op, ChunkIndex, Record, Statistics};

use super::chunks::ChannelTable;
use super::records::{frame_at, parse, u32_at, u64_at};
use super::source::Source;
use super::{ChunkSpan, Index, SpanKind, DATA_END_RECORD, FOOTER_AND_MAGIC, PREFIX};
use crate::bag::Damage;

/// Largest summary section read into memory; a file with a larger one (millions of chunks) is
/// read by the linear scan instead, which holds no index.
const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// Why a file is not read through its summary: `Some` damage, or `None` when it simply has
/// no usable summary (written without one, or without chunks).
pub(super) type NotIndexed = Option<Damage>;

fn damage_at(offset: u64, reason: impl Into<String>) -> NotIndexed {
    Some(Damage {
        offset,
        reason: reason.into(),
    })
}

/// What the footer says: where it is, where the summary starts (0: none) and the summary CRC.
struct Footer {
    pos: u64,
    summary_start: u64,
    summary_crc: u32,
}

pub(super) fn index(src: &Source) -> Result<Index, NotIndexed> {
    let footer = read_footer(src)?;
    let summary_start = summary_start(&footer)?;
    // The summary CRC covers the summary and the footer up to its own CRC field.
    let crc_end = footer.pos + (PREFIX + 16) as u64;
    let covered = crc_end - summary_start;
    if covered > MAX_SUMMARY_BYTES {
        return Err(None);
    }
    let tail = src.read_at(summary_start, covered as usize).map_err(Some)?;
    check_summary_crc(&tail, summary_start, footer.summary_crc)?;
    let data_end = check_data_end(src, summary_start)?;
    let summary = &tail[..(footer.pos - summary_start) as usize];
    let index = read_summary(summary, summary_start)?;
    if index.chunks.is_empty() {
        return Err(None);
    }
    for c in &index.chunks {
        let inside = c.offset >= 8
            && c.offset
                .checked_add(c.length)
                .is_some_and(|e| e <= data_end);
        if !inside {
            return Err(damage_at(
                footer.pos,
                "a chunk index points outside the data section",
            ));
        }
    }
    Ok(index)
}

/// The footer record, after checking the end magic.
fn read_footer(src: &Source) -> Result<Footer, NotIndexed> {
    let len = src.len();
    let unfinished = "no footer and end magic: the recording was not finished (killed?) \
                      or the file is truncated";
    let trailer = FOOTER_AND_MAGIC as u64;
    if len < 8 + trailer {
        return Err(damage_at(len, unfinished));
    }
    let pos = len - trailer;
    let bytes = src.read_at(pos, FOOTER_AND_MAGIC).map_err(Some)?;
    if !bytes.ends_with(mcap::MAGIC) {
        return Err(damage_at(len, unfinished));
    }
    if bytes[0] != op::FOOTER || u64_at(&bytes, 1) != Some(20) {
        return Err(damage_at(pos, "no footer record before the end magic"));
    }
    Ok(Footer {
        pos,
        summary_start: u64_at(&bytes, PREFIX).unwrap_or(0),
        summary_crc: u32_at(&bytes, PREFIX + 16).unwrap_or(0),
    })
}

fn summary_start(footer: &Footer) -> Result<u64, NotIndexed> {
    match footer.summary_start {
        0 => Err(None),
        s if s >= (8 + DATA_END_RECORD) as u64 && s <= footer.pos => Ok(s),
        _ => Err(damage_at(
            footer.pos,
            "the footer's summary offset is out of range",
        )),
    }
}

fn check_summary_crc(covered: &[u8], start: u64, saved: u32) -> Result<(), NotIndexed> {
    let calculated = crc32fast::hash(covered);
    if saved != 0 && saved != calculated {
        let reason =
            format!("summary section CRC mismatch (saved {saved:08x}, found {calculated:08x})");
        return Err(damage_at(start, reason));
    }
    Ok(())
}

/// Checks the data-end record just before the summary and the data-section CRC; returns the
/// data-end record's position.
fn check_data_end(src: &Source, summary_start: u64) -> Result<u64, NotIndexed> {
    let pos = summary_start - DATA_END_RECORD as u64;
    let record = src.read_at(pos, DATA_END_RECORD).map_err(Some)?;
    if record[0] != op::DATA_END || u64_at(&record, 1) != Some(4) {
        return Err(damage_at(pos, "no data-end record before the summary"));
    }
    let saved = u32_at(&record, PREFIX).unwrap_or(0);
    if saved != 0 {
        let calculated = src.crc(0, pos).map_err(Some)?;
        if saved != calculated {
            return Err(Some(data_crc_damage(pos, saved, calculated)));
        }
    }
    Ok(pos)
}

pub(super) fn data_crc_damage(pos: u64, saved: u32, calculated: u32) -> Damage {
    Damage {
        offset: pos,
        reason: format!(
            "data section CRC mismatch (saved {saved:08x}, found {calculated:08x}): bytes \
             outside the chunks are damaged"
        ),
    }
}

/// The summary's records; `base` is the summary's offset in the file (for messages).
fn read_summary(summary: &[u8], base: u64) -> Result<Index, NotIndexed> {
    let mut index = Index {
        channels: ChannelTable::default(),
        chunks: Vec::new(),
        message_count: None,
    };
    let mut pos = 0;
    while pos < summary.len() {
        let frame = frame_at(summary, pos).map_err(|d| {
            Some(Damage {
                offset: base + d.offset,
                ..d
            })
        })?;
        let at = base + pos as u64;
        let fail = |reason: String| damage_at(at, format!("summary record unusable: {reason}"));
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
        kind: SpanKind::Chunk,
    })
}

pub(super) fn statistics(body: &[u8]) -> Result<u64, String> {
    match parse(op::STATISTICS, body)? {
        Record::Statistics(Statistics { message_count, .. }) => Ok(message_count),
        _ => Err("not a statistics record".into()),
    }
}

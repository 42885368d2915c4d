//! Schemas, channels and chunks: the channel table built from the records, and each chunk's
//! messages decoded after its CRC matched.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::records::u64_at;
use super::records::{chunk_records_fit, damage, parse};
use super::{ChannelInfo, ChunkSpan, RawMessage, MAX_CHUNK_BYTES, PREFIX};
use crate::bag::Damage;

#[derive(Debug)]
pub(super) struct SchemaInfo {
    pub(super) name: String,
    pub(super) encoding: String,
    pub(super) text: String,
}

#[derive(Debug, Default)]
pub(super) struct ChannelTable {
    pub(super) schemas: HashMap<u16, Arc<SchemaInfo>>,
    pub(super) channels: HashMap<u16, Arc<ChannelInfo>>,
}

impl ChannelTable {
    /// Takes a schema or channel record; the first definition of an id wins.
    pub(super) fn add(&mut self, opcode: u8, body: &[u8]) -> Result<(), String> {
        match parse(opcode, body)? {
            Record::Schema { header, data } => {
                self.schemas.entry(header.id).or_insert_with(|| {
                    Arc::new(SchemaInfo {
                        name: header.name,
                        encoding: header.encoding,
                        text: String::from_utf8_lossy(&data).into_owned(),
                    })
                });
                Ok(())
            }
            Record::Channel(channel) => self.add_channel(channel),
            _ => Ok(()),
        }
    }

    pub(super) fn add_channel(&mut self, c: mcap::records::Channel) -> Result<(), String> {
        if self.channels.contains_key(&c.id) {
            return Ok(());
        }
        let schema = match c.schema_id {
            0 => None,
            id => Some(self.schemas.get(&id).cloned().ok_or_else(|| {
                format!(
                    "channel {} ({}) refers to unknown schema {id}",
                    c.id, c.topic
                )
            })?),
        };
        let info = ChannelInfo {
            id: c.id,
            topic: c.topic,
            message_encoding: c.message_encoding,
            schema_name: schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
            schema_encoding: schema
                .as_ref()
                .map(|s| s.encoding.clone())
                .unwrap_or_default(),
            schema_text: schema.as_ref().map(|s| s.text.clone()).unwrap_or_default(),
            metadata: c.metadata,
        };
        self.channels.insert(info.id, Arc::new(info));
        Ok(())
    }

    pub(super) fn message(&self, body: &[u8]) -> Result<RawMessage, String> {
        let Record::Message { header, data } = parse(op::MESSAGE, body)? else {
            return Err("not a message record".into());
        };
        let channel = self
            .channels
            .get(&header.channel_id)
            .cloned()
            .ok_or_else(|| format!("message refers to unknown channel {}", header.channel_id))?;
        Ok(RawMessage {
            channel,
            sequence: header.sequence,
            log_time_ns: header.log_time,
            publish_time_ns: header.publish_time,
            data: data.into_owned(),
        })
    }
}

/// The messages of the chunk record `record` (opcode and length prefix included) found at
/// `offset` in the file, after its CRC matched; schema and channel records inside it go into
/// `channels`.
pub(super) fn decode_chunk(
    record: &[u8],
    offset: u64,
    channels: &mut ChannelTable,
) -> Result<Vec<RawMessage>, Damage> {
    let start = usize::try_from(offset).unwrap_or(usize::MAX);
    if record.first() != Some(&op::CHUNK) {
        return Err(damage(
            start,
            "no chunk record where the chunk index points",
        ));
    }
    let declared = u64_at(record, PREFIX + 16).unwrap_or(u64::MAX);
    if declared > MAX_CHUNK_BYTES as u64 {
        return Err(damage(
            start,
            format!(
                "chunk declares {declared} bytes uncompressed; this reader decodes chunks of \
                 at most {} MiB",
                MAX_CHUNK_BYTES >> 20
            ),
        ));
    }
    if !chunk_records_fit(record.get(PREFIX..).unwrap_or_default()) {
        return Err(damage(
            start,
            "chunk unusable: a record inside it runs past the chunk's end",
        ));
    }
    let mut rest = record;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(MAX_CHUNK_BYTES),
    );
    let mut out = Vec::new();
    let chunk_damage = |reason: String| damage(start, format!("chunk unusable: {reason}"));
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| chunk_damage(e.to_string()))? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } => match opcode {
                op::SCHEMA | op::CHANNEL => channels.add(opcode, data).map_err(chunk_damage)?,
                op::MESSAGE => out.push(channels.message(data).map_err(chunk_damage)?),
                _ => {}
            },
        }
    }
    Ok(out)
}

/// Groups chunks into runs whose log-time ranges overlap, in time order, so that sorting each
/// run on its own gives the order of sorting the whole file.
pub(super) fn time_runs(mut chunks: Vec<ChunkSpan>) -> VecDeque<Vec<ChunkSpan>> {
    chunks.sort_by_key(|c| (c.start, c.offset));
    let mut runs: VecDeque<Vec<ChunkSpan>> = VecDeque::new();
    let mut run_end = 0u64;
    for chunk in chunks {
        match runs.back_mut() {
            Some(run) if chunk.start <= run_end => {
                run.push(chunk);
                run_end = run_end.max(chunk.end);
            }
            _ => {
                runs.push_back(vec![chunk]);
                run_end = chunk.end;
            }
        }
    }
    runs
}

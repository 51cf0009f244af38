//! Reading launchsim recordings: one linear pass over every record (chunks
//! decompressed), tolerant of a missing footer (a crashed run): whatever
//! comes before the first damaged record is returned, with the damage named.
//! Also the record-by-record copy behind `launchsim recover` (and the tamper
//! test of `resim`).

use std::collections::BTreeMap;
use std::path::Path;

use enumset::enum_set;
use mcap::read::{ChunkFlattener, Options};
use mcap::records::Record;

use bridges::ros::msgs::LaunchEvent;
use rt_core::frame::MotionFrame;

use crate::recorder::MOTION_FRAME_ENCODING;

/// A recording could not be read at all.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// File system.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// OS error.
        source: std::io::Error,
    },
    /// Not an MCAP file (or empty).
    #[error("{path}: not an MCAP file ({why})")]
    NotMcap {
        /// The file.
        path: String,
        /// What was found.
        why: String,
    },
    /// A launchsim recording needs these and the file lacks them.
    #[error("{path}: not a launchsim recording: {why}")]
    NotLaunchsim {
        /// The file.
        path: String,
        /// What is missing.
        why: String,
    },
}

/// What a recording holds.
#[derive(Debug, Default)]
pub struct Recording {
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments (name, bytes).
    pub attachments: Vec<(String, Vec<u8>)>,
    /// Raw frames in file order.
    pub frames: Vec<MotionFrame>,
    /// Events in file order.
    pub events: Vec<LaunchEvent>,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
    /// The first damage met (reading stopped there), if any.
    pub damage: Option<String>,
    /// Whether the file ends with a footer and magic (closed properly).
    pub complete: bool,
}

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

fn check_magic(path: &Path, bytes: &[u8]) -> Result<(), ReadError> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(ReadError::NotMcap {
            path: path.display().to_string(),
            why: if bytes.is_empty() {
                "the file is empty".into()
            } else {
                "no MCAP magic at the start".into()
            },
        });
    }
    Ok(())
}

/// Reads the whole file.
pub fn read_file(path: &Path) -> Result<Recording, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.display().to_string(),
        source,
    })?;
    read_bytes(path, &bytes)
}

/// Reads a recording from memory (`path` names it in errors).
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<Recording, ReadError> {
    check_magic(path, bytes)?;
    let mut rec = Recording {
        complete: bytes.len() >= 2 * MAGIC.len() && bytes.ends_with(MAGIC),
        ..Recording::default()
    };
    let flat = ChunkFlattener::new_with_options(bytes, enum_set!(Options::IgnoreEndMagic))
        .map_err(|e| ReadError::NotMcap {
            path: path.display().to_string(),
            why: e.to_string(),
        })?;
    let mut topics: BTreeMap<u16, (String, String)> = BTreeMap::new();
    for r in flat {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                rec.damage = Some(e.to_string());
                rec.complete = false;
                break;
            }
        };
        match r {
            Record::Channel(c) => {
                topics.insert(c.id, (c.topic, c.message_encoding));
            }
            Record::Message { header, data } => {
                let Some((topic, enc)) = topics.get(&header.channel_id) else {
                    rec.damage = Some(format!(
                        "message on unknown channel {} (sequence {})",
                        header.channel_id, header.sequence
                    ));
                    rec.complete = false;
                    break;
                };
                *rec.counts.entry(topic.clone()).or_insert(0) += 1;
                if enc == MOTION_FRAME_ENCODING {
                    match frame_of(&data) {
                        Some(f) => rec.frames.push(f),
                        None => {
                            rec.damage = Some(format!(
                                "{topic}: a frame of {} bytes (expected {})",
                                data.len(),
                                std::mem::size_of::<MotionFrame>()
                            ));
                            break;
                        }
                    }
                } else if topic.ends_with("/events") && enc == "cdr" {
                    match decode_cdr::<LaunchEvent>(&data) {
                        Some(e) => rec.events.push(e),
                        None => {
                            rec.damage = Some(format!("{topic}: an event that does not decode"));
                            break;
                        }
                    }
                }
            }
            Record::Metadata(m) => {
                rec.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => {
                rec.attachments.push((header.name, data.into_owned()));
            }
            _ => {}
        }
    }
    Ok(rec)
}

fn frame_of(data: &[u8]) -> Option<MotionFrame> {
    if data.len() != std::mem::size_of::<MotionFrame>() {
        return None;
    }
    // SAFETY: MotionFrame is repr(C) plain data of exactly these bytes
    // (every bit pattern is a valid value); read_unaligned copies.
    Some(unsafe { std::ptr::read_unaligned(data.as_ptr().cast::<MotionFrame>()) })
}

/// Decodes a CDR message with its 4-byte encapsulation header.
pub fn decode_cdr<T: for<'de> serde::Deserialize<'de>>(data: &[u8]) -> Option<T> {
    if data.len() < 4 || data[..2] != [0x00, 0x01] {
        return None;
    }
    cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(&data[4..])
        .ok()
        .map(|(v, _)| v)
}

/// Copies every readable record of `input` into a new, indexed MCAP file at
/// `output` (schemas, channels, messages, metadata, attachments), passing each
/// message through `edit(topic, bytes)`. Stops at the first damaged record of
/// the input; returns (messages copied, the damage if any).
pub fn copy(
    input: &Path,
    output: &Path,
    mut edit: impl FnMut(&str, &mut Vec<u8>),
) -> Result<(u64, Option<String>), Box<dyn std::error::Error>> {
    let bytes = std::fs::read(input).map_err(|source| ReadError::Io {
        path: input.display().to_string(),
        source,
    })?;
    check_magic(input, &bytes)?;
    let profile =
        mcap::read::LinearReader::new_with_options(&bytes, enum_set!(Options::IgnoreEndMagic))
            .ok()
            .and_then(|mut r| match r.next() {
                Some(Ok(Record::Header(h))) => Some(h.profile),
                _ => None,
            })
            .unwrap_or_default();
    let out = std::fs::File::create(output)?;
    let mut w = mcap::WriteOptions::new()
        .profile(profile)
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(out))?;
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut n = 0;
    let mut damage = None;
    for r in ChunkFlattener::new_with_options(&bytes, enum_set!(Options::IgnoreEndMagic))? {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                damage = Some(e.to_string());
                break;
            }
        };
        match r {
            Record::Schema { header, data } => {
                w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
            }
            Record::Channel(c) => {
                w.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )?;
                topics.insert(c.id, c.topic);
            }
            Record::Message { header, data } => {
                let topic = topics.get(&header.channel_id).cloned().unwrap_or_default();
                let mut d = data.into_owned();
                edit(&topic, &mut d);
                w.write_to_known_channel(&header, &d)?;
                n += 1;
            }
            Record::Metadata(m) => w.write_metadata(&m)?,
            Record::Attachment { header, data, .. } => w.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })?,
            _ => {}
        }
    }
    w.finish()?;
    Ok((n, damage))
}

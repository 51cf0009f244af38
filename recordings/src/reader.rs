//! Reading launchsim recordings: one linear pass over every record (chunks
//! decompressed), tolerant of a missing footer (a crashed run): whatever
//! comes before the first damaged record is returned, with the damage named.
//! Also the record-by-record copy behind `launchsim recover` (and the tamper
//! test of `resim`).

use std::collections::BTreeMap;
use std::path::Path;

use enumset::enum_set;
use mcap::read::Options;
use mcap::records::Record;

use bridges::ros::msgs::LaunchEvent;
use rt_core::frame::MotionFrame;

use bridges::ros::schema::{
    MOTION_FRAME_CDR_LEN, MOTION_FRAME_SCHEMA, motion_frame_of_bytes, motion_frame_of_cdr,
};

/// Message encoding of the raw frame channel in recordings made before the
/// `launchsim_msgs/msg/MotionFrame` schema (schemaless, the frame's 624
/// bytes); still read.
pub const MOTION_FRAME_ENCODING: &str = "launchsim.MotionFrame.v2";

/// The reader's own name for a `cdr` channel of [`MOTION_FRAME_SCHEMA`].
const FRAME_CDR: &str = "cdr launchsim_msgs/msg/MotionFrame";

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

/// Largest chunk accepted, uncompressed (the recorder's are well under 1 MiB):
/// a damaged header cannot make the reader allocate without bound.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// (opcode, body, the rest) of the record at the start of `b`, lengths checked.
fn split_record(b: &[u8]) -> Result<(u8, &[u8], &[u8]), String> {
    if b.len() < 9 {
        return Err("the file ends inside a record header".into());
    }
    let mut len8 = [0u8; 8];
    len8.copy_from_slice(&b[1..9]);
    let len = u64::from_le_bytes(len8);
    if len > (b.len() - 9) as u64 {
        return Err(format!(
            "a record claims {len} bytes where {} remain (the file ends in the middle of a record)",
            b.len() - 9
        ));
    }
    let (body, tail) = b[9..].split_at(len as usize);
    Ok((b[0], body, tail))
}

/// Whether an attachment record's fields fit in its body (log and create
/// time, name, media type, data length, data, CRC).
fn attachment_fits(body: &[u8]) -> bool {
    let u32_at = |at: usize| -> Option<usize> {
        body.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let Some(name) = u32_at(16) else { return false };
    let media_at = 20usize.saturating_add(name);
    let Some(media) = u32_at(media_at) else {
        return false;
    };
    let len_at = media_at.saturating_add(4).saturating_add(media);
    let Some(d) = body.get(len_at..len_at.saturating_add(8)) else {
        return false;
    };
    let mut l8 = [0u8; 8];
    l8.copy_from_slice(d);
    let data_len = u64::from_le_bytes(l8);
    (len_at as u64)
        .saturating_add(8)
        .saturating_add(data_len)
        .saturating_add(4)
        <= body.len() as u64
}

/// Calls `f` with every record in file order, chunks unpacked, and returns
/// the first damage met (reading stops there): a malformed record, a chunk
/// that claims more than [`MAX_CHUNK_BYTES`] or more than 1000x its
/// compressed size, or whatever `f` refuses.
fn each_record(
    bytes: &[u8],
    mut f: impl FnMut(Record<'_>) -> Result<(), String>,
) -> Option<String> {
    // Records are walked here with every length checked against what is
    // there: mcap's parser panics on some damaged attachment records, and
    // its chunk reader allocates whatever a damaged length says.
    let mut rest: &[u8] = bytes.get(MAGIC.len()..).unwrap_or(&[]);
    loop {
        if rest.is_empty() || rest == MAGIC {
            break;
        }
        let (op, body, tail) = match split_record(rest) {
            Ok(x) => x,
            Err(e) => return Some(e),
        };
        rest = tail;
        if op == mcap::records::op::ATTACHMENT && !attachment_fits(body) {
            return Some("an attachment record is shorter than its fields say".into());
        }
        let r = match mcap::parse_record(op, body) {
            Ok(r) => r,
            Err(e) => return Some(e.to_string()),
        };
        if let Record::Chunk { header, data } = r {
            let claimed = header.uncompressed_size;
            if claimed > MAX_CHUNK_BYTES
                || claimed > (data.len() as u64).saturating_mul(1000).max(1 << 16)
            {
                return Some(format!(
                    "a chunk claims {claimed} bytes uncompressed from {} (damaged header)",
                    data.len()
                ));
            }
            // Unpacked here, not by mcap's chunk reader: that one takes the
            // length of a record inside a chunk on trust and allocates it.
            let plain = match header.compression.as_str() {
                "" => data.into_owned(),
                "zstd" => match zstd::bulk::decompress(&data, claimed as usize) {
                    Ok(p) => p,
                    Err(e) => return Some(format!("a zstd chunk does not decompress: {e}")),
                },
                other => return Some(format!("chunks compressed with {other:?} are not read")),
            };
            if plain.len() as u64 != claimed {
                return Some(format!(
                    "a chunk holds {} bytes, its header says {claimed}",
                    plain.len()
                ));
            }
            if header.uncompressed_crc != 0 && crc32fast::hash(&plain) != header.uncompressed_crc {
                return Some("a chunk's CRC does not match its content".into());
            }
            let mut inner: &[u8] = &plain;
            while !inner.is_empty() {
                let (op, body, tail) = match split_record(inner) {
                    Ok(x) => x,
                    Err(e) => return Some(format!("in a chunk: {e}")),
                };
                inner = tail;
                if op == mcap::records::op::ATTACHMENT && !attachment_fits(body) {
                    return Some("an attachment record is shorter than its fields say".into());
                }
                match mcap::parse_record(op, body) {
                    Ok(r) => {
                        if let Err(e) = f(r) {
                            return Some(e);
                        }
                    }
                    Err(e) => return Some(e.to_string()),
                }
            }
        } else if let Err(e) = f(r) {
            return Some(e);
        }
    }
    None
}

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
    let mut topics: BTreeMap<u16, (String, String, EventLayout)> = BTreeMap::new();
    // Which LaunchEvent each schema is (recordings made before the round
    // events, and before their in-bore fields, hold shorter messages under
    // the same name).
    let mut layouts: BTreeMap<u16, EventLayout> = BTreeMap::new();
    let mut frame_schemas: Vec<u16> = Vec::new();
    let damage = each_record(bytes, |r| {
        match r {
            Record::Schema { header, data } => {
                if header.name == MOTION_FRAME_SCHEMA {
                    frame_schemas.push(header.id);
                }
                layouts.insert(header.id, EventLayout::of_schema(&data));
            }
            Record::Channel(c) => {
                let layout = layouts
                    .get(&c.schema_id)
                    .copied()
                    .unwrap_or(EventLayout::V3);
                // One name for both encodings of the raw frame below.
                let enc = if frame_schemas.contains(&c.schema_id) && c.message_encoding == "cdr" {
                    FRAME_CDR.to_string()
                } else {
                    c.message_encoding
                };
                topics.insert(c.id, (c.topic, enc, layout));
            }
            Record::Message { header, data } => {
                let Some((topic, enc, layout)) = topics.get(&header.channel_id) else {
                    return Err(format!(
                        "message on unknown channel {} (sequence {})",
                        header.channel_id, header.sequence
                    ));
                };
                *rec.counts.entry(topic.clone()).or_insert(0) += 1;
                if enc == MOTION_FRAME_ENCODING || enc == FRAME_CDR {
                    let (f, want) = if enc == FRAME_CDR {
                        (motion_frame_of_cdr(&data), MOTION_FRAME_CDR_LEN)
                    } else {
                        (
                            motion_frame_of_bytes(&data),
                            std::mem::size_of::<MotionFrame>(),
                        )
                    };
                    let f = f.ok_or_else(|| {
                        format!(
                            "{topic}: a frame of {} bytes (expected {want}{})",
                            data.len(),
                            if enc == FRAME_CDR {
                                ", little-endian CDR"
                            } else {
                                ""
                            }
                        )
                    })?;
                    rec.frames.push(f);
                } else if topic.ends_with("/events") && enc == "cdr" {
                    let e = match layout {
                        EventLayout::V3 => decode_cdr::<LaunchEvent>(&data),
                        EventLayout::V2 => {
                            decode_cdr::<bridges::ros::msgs::LaunchEventV2>(&data).map(Into::into)
                        }
                        EventLayout::V1 => {
                            decode_cdr::<bridges::ros::msgs::LaunchEventV1>(&data).map(Into::into)
                        }
                    }
                    .ok_or_else(|| format!("{topic}: an event that does not decode"))?;
                    rec.events.push(e);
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
        Ok(())
    });
    if damage.is_some() {
        rec.complete = false;
    }
    rec.damage = damage;
    Ok(rec)
}

/// Which `LaunchEvent` a recording's schema describes (the EventRecord
/// layout version it was recorded from).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum EventLayout {
    /// Before the round events: no `tube` … `time_of_flight_s`.
    V1,
    /// Round events without the exit offset and the in-bore values.
    V2,
    /// The current message.
    V3,
}

impl EventLayout {
    /// From a schema's text (any schema: only a LaunchEvent's is read so).
    fn of_schema(data: &[u8]) -> Self {
        let text = String::from_utf8_lossy(data);
        let has = |field: &str| {
            text.lines()
                .map(|l| l.split('#').next().unwrap_or("").split_whitespace())
                .any(|mut w| w.nth(1) == Some(field))
        };
        if has("time_in_bore_s") {
            Self::V3
        } else if has("time_of_flight_s") {
            Self::V2
        } else {
            Self::V1
        }
    }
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
    let mut write_error: Option<mcap::McapError> = None;
    let damage = each_record(&bytes, |r| {
        let res = match r {
            Record::Schema { header, data } => w
                .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                .map(|_| ()),
            Record::Channel(c) => {
                let res = w
                    .add_channel_with_id(
                        c.id,
                        c.schema_id,
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .map(|_| ());
                topics.insert(c.id, c.topic);
                res
            }
            Record::Message { header, data } => {
                let topic = topics.get(&header.channel_id).cloned().unwrap_or_default();
                let mut d = data.into_owned();
                edit(&topic, &mut d);
                n += 1;
                w.write_to_known_channel(&header, &d)
            }
            Record::Metadata(m) => w.write_metadata(&m),
            Record::Attachment { header, data, .. } => w.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            }),
            _ => Ok(()),
        };
        res.map_err(|e| {
            let text = e.to_string();
            write_error = Some(e);
            text
        })
    });
    if let Some(e) = write_error {
        return Err(e.into());
    }
    w.finish()?;
    Ok((n, damage))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(op: u8, body: &[u8]) -> Vec<u8> {
        let mut v = vec![op];
        v.extend_from_slice(&(body.len() as u64).to_le_bytes());
        v.extend_from_slice(body);
        v
    }

    fn string(s: &str) -> Vec<u8> {
        let mut v = (s.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(s.as_bytes());
        v
    }

    fn file(records: &[Vec<u8>]) -> Vec<u8> {
        let mut v = MAGIC.to_vec();
        let mut header = string("ros2");
        header.extend(string("test"));
        v.extend(record(mcap::records::op::HEADER, &header));
        for r in records {
            v.extend_from_slice(r);
        }
        v
    }

    // Regression (cargo fuzz): a record inside an uncompressed chunk claiming
    // 2^62 bytes made mcap's chunk reader try to allocate them.
    #[test]
    fn a_huge_length_inside_a_chunk_is_damage_not_an_allocation() {
        let inner = {
            let mut v = vec![mcap::records::op::MESSAGE];
            v.extend_from_slice(&(1u64 << 62).to_le_bytes());
            v.extend_from_slice(&[0; 16]);
            v
        };
        let mut chunk = Vec::new();
        chunk.extend_from_slice(&0u64.to_le_bytes());
        chunk.extend_from_slice(&0u64.to_le_bytes());
        chunk.extend_from_slice(&(inner.len() as u64).to_le_bytes());
        chunk.extend_from_slice(&0u32.to_le_bytes());
        chunk.extend(string(""));
        chunk.extend_from_slice(&(inner.len() as u64).to_le_bytes());
        chunk.extend_from_slice(&inner);
        let bytes = file(&[record(mcap::records::op::CHUNK, &chunk)]);
        let r = read_bytes(Path::new("t.mcap"), &bytes).expect("reads");
        let d = r.damage.expect("damage");
        assert!(d.contains("claims"), "{d}");
    }

    // Regression (cargo fuzz): an attachment record shorter than its fields
    // made mcap's parse_record panic.
    #[test]
    fn a_short_attachment_is_damage_not_a_panic() {
        let mut body = Vec::new();
        body.extend_from_slice(&0u64.to_le_bytes());
        body.extend_from_slice(&0u64.to_le_bytes());
        body.extend(string("profile.toml"));
        body.extend(string("application/toml"));
        body.extend_from_slice(&1000u64.to_le_bytes()); // data_len beyond the body
        let bytes = file(&[record(mcap::records::op::ATTACHMENT, &body)]);
        let r = read_bytes(Path::new("t.mcap"), &bytes).expect("reads");
        assert!(r.damage.expect("damage").contains("attachment"));
        let bytes = file(&[record(mcap::records::op::ATTACHMENT, &[1, 2])]);
        assert!(
            read_bytes(Path::new("t.mcap"), &bytes)
                .expect("reads")
                .damage
                .is_some()
        );
    }

    #[test]
    fn a_file_cut_inside_a_record_says_so() {
        let mut bytes = file(&[]);
        bytes.extend_from_slice(&[mcap::records::op::MESSAGE, 200, 0, 0, 0, 0, 0, 0, 0, 1, 2]);
        let r = read_bytes(Path::new("t.mcap"), &bytes).expect("reads");
        assert!(r.damage.expect("damage").contains("middle of a record"));
        assert!(!r.complete);
    }

    fn frames(n: u64) -> Vec<MotionFrame> {
        (0..n)
            .map(|k| {
                let mut f = MotionFrame {
                    tick: k,
                    sim_time_ns: k * 1_000_000,
                    wall_time_ns: 1_000_000_000 + k as i64 * 1_000_000,
                    ..MotionFrame::default()
                };
                f.truck.acceleration_m_per_s2[2] = (k as f64 * 0.37).sin();
                f
            })
            .collect()
    }

    /// An MCAP file with the frame channel as `(schema, encoding, bytes of a frame)`.
    fn recording_with(
        schema: Option<(&str, &str)>,
        encoding: &str,
        bytes: impl Fn(&MotionFrame) -> Vec<u8>,
        frames: &[MotionFrame],
    ) -> Vec<u8> {
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .create(&mut buf)
            .expect("writer");
        let sid = schema.map_or(0, |(name, text)| {
            w.add_schema(name, "ros2msg", text.as_bytes())
                .expect("schema")
        });
        let ch = w
            .add_channel(sid, "/launchsim/motion_frame", encoding, &BTreeMap::new())
            .expect("channel");
        for (i, f) in frames.iter().enumerate() {
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: f.wall_time_ns as u64,
                    publish_time: f.wall_time_ns as u64,
                },
                &bytes(f),
            )
            .expect("message");
        }
        w.finish().expect("finish");
        drop(w);
        buf.into_inner()
    }

    fn raw(f: &MotionFrame) -> Vec<u8> {
        let mut b = [0u8; MOTION_FRAME_CDR_LEN];
        bridges::ros::schema::motion_frame_cdr(f, &mut b);
        b[4..].to_vec()
    }

    #[test]
    fn recordings_from_before_the_frame_schema_still_read() {
        let want = frames(50);
        let bytes = recording_with(None, MOTION_FRAME_ENCODING, raw, &want);
        let rec = read_bytes(Path::new("old.mcap"), &bytes).expect("reads");
        assert!(rec.damage.is_none(), "{:?}", rec.damage);
        assert_eq!(rec.frames, want);
    }

    #[test]
    fn the_frame_channel_reads_as_cdr_motion_frames_bit_for_bit() {
        let want = frames(50);
        let text = bridges::ros::schema::definitions()
            .into_iter()
            .find(|(n, _)| *n == MOTION_FRAME_SCHEMA)
            .map(|(_, t)| t)
            .expect("schema");
        let cdr = |f: &MotionFrame| {
            let mut b = [0u8; MOTION_FRAME_CDR_LEN];
            bridges::ros::schema::motion_frame_cdr(f, &mut b);
            b.to_vec()
        };
        let bytes = recording_with(Some((MOTION_FRAME_SCHEMA, &text)), "cdr", cdr, &want);
        let rec = read_bytes(Path::new("new.mcap"), &bytes).expect("reads");
        assert_eq!(rec.frames.len(), want.len());
        for (a, b) in rec.frames.iter().zip(&want) {
            assert_eq!(raw(a), raw(b));
        }
        // Raw bytes on the CDR channel (no encapsulation): named, not misread.
        let bad = recording_with(Some((MOTION_FRAME_SCHEMA, &text)), "cdr", raw, &want);
        let rec = read_bytes(Path::new("bad.mcap"), &bad).expect("reads up to the damage");
        let damage = rec.damage.expect("damage");
        assert!(
            damage.contains("a frame of 624 bytes (expected 628, little-endian CDR)"),
            "{damage}"
        );
    }
}

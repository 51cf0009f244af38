//! Message indexes for closed recordings, written by another process.
//!
//! Why not by the recorder itself. While it records, the driver writes no
//! per-chunk message indexes: the MCAP writer keeps every chunk's index in
//! memory until the summary, and with a chunk per 80 ms (a crash loses at
//! most 100 ms, issue 4) and 13 channels that grew the driver ~6 KB/s, resident
//! for good under `mlockall` (issue 16). Readers that select chunks by their
//! message indexes need them, though: `rosbags` skips every chunk without
//! them, and so does `@mcap/core`'s indexed reader behind Foxglove. So each
//! part, once closed, is rewritten by `launchsim index FILE` in a child process
//! (its memory is not the driver's and is not locked): every record kept
//! ([`reader::copy`], as `launchsim recover` does), in chunks of the mcap
//! writer's default 1 MiB (uncompressed; ~0.4 s of a 1 kHz run; rosbag2 uses
//! 768 KiB) with their message indexes, written beside the part and renamed
//! over it only when complete and synced: a reader sees the old file or the
//! new one, and a failure leaves the old one.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use crate::reader;

/// Why a recording was not indexed (it is left as it was).
#[derive(Debug, thiserror::Error)]
pub enum IndexError {
    /// Reading, writing or renaming.
    #[error("{path}: {message}")]
    Failed {
        /// The recording.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The recording ends in a damaged record: not rewritten (`launchsim
    /// recover` makes an indexed copy of what can be read).
    #[error(
        "{path}: not indexed, it ends in a damaged record ({damage}); `launchsim recover` copies what can be read"
    )]
    Damaged {
        /// The recording.
        path: String,
        /// The damage.
        damage: String,
    },
}

/// Rewrites `path` in place with message indexes; returns the messages
/// written. The new file is `<path>.indexing` until it is complete and synced.
pub fn index_in_place(path: &Path) -> Result<u64, IndexError> {
    let fail = |message: String| IndexError::Failed {
        path: path.display().to_string(),
        message,
    };
    // A file without its closing magic (a crashed run) is recover's job.
    let ends_closed = (|| {
        use std::io::{Read, Seek, SeekFrom};
        let mut f = std::fs::File::open(path)?;
        let mut tail = [0u8; 8];
        f.seek(SeekFrom::End(-8))?;
        f.read_exact(&mut tail)?;
        Ok::<_, std::io::Error>(tail == *b"\x89MCAP0\r\n")
    })();
    match ends_closed {
        Ok(true) => {}
        Ok(false) => {
            return Err(IndexError::Damaged {
                path: path.display().to_string(),
                damage: "no footer".into(),
            });
        }
        Err(e) => return Err(fail(e.to_string())),
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".indexing");
    let tmp = PathBuf::from(tmp);
    let done = reader::copy(path, &tmp, |_, _| {});
    let result = match done {
        Ok((n, None)) => std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .and_then(|()| std::fs::rename(&tmp, path))
            .map(|()| n)
            .map_err(|e| fail(e.to_string())),
        Ok((_, Some(damage))) => Err(IndexError::Damaged {
            path: path.display().to_string(),
            damage,
        }),
        Err(e) => Err(fail(e.to_string())),
    };
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The child processes indexing a recording's closed parts.
#[derive(Debug)]
pub struct Indexer {
    command: Vec<OsString>,
    running: Vec<(PathBuf, Child)>,
    /// Parts indexed.
    pub indexed: u32,
    /// Parts that could not be, with why (each left as recorded).
    pub failures: Vec<String>,
}

impl Indexer {
    /// `command` is the program and its arguments; the part's path is
    /// appended (`launchsim index`, or a test's stand-in).
    pub fn new(command: Vec<OsString>) -> Self {
        Self {
            command,
            running: Vec::new(),
            indexed: 0,
            failures: Vec::new(),
        }
    }

    /// Starts indexing `path` (returns at once; failures to start count).
    pub fn start(&mut self, path: &Path) {
        self.reap(false);
        let Some((program, args)) = self.command.split_first() else {
            return;
        };
        match Command::new(program)
            .args(args)
            .arg(path)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
        {
            Ok(child) => self.running.push((path.to_path_buf(), child)),
            Err(e) => self.failures.push(format!(
                "{}: the indexer {} did not start: {e}",
                path.display(),
                program.to_string_lossy()
            )),
        }
    }

    /// Collects the children that have finished; with `wait`, all of them.
    pub fn reap(&mut self, wait: bool) {
        let mut still = Vec::new();
        for (path, mut child) in std::mem::take(&mut self.running) {
            let status = if wait {
                child.wait().map(Some)
            } else {
                child.try_wait()
            };
            match status {
                Ok(None) => still.push((path, child)),
                Ok(Some(s)) if s.success() => self.indexed += 1,
                Ok(Some(s)) => {
                    let mut why = String::new();
                    if let Some(mut err) = child.stderr.take() {
                        let _ = std::io::Read::read_to_string(&mut err, &mut why);
                    }
                    self.failures.push(format!(
                        "{}: not indexed ({s}): {}",
                        path.display(),
                        why.trim()
                    ));
                }
                Err(e) => self
                    .failures
                    .push(format!("{}: waiting for its indexer: {e}", path.display())),
            }
        }
        self.running = still;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A recording as the driver writes it: 80 messages on two channels in
    /// chunks of 10, without message indexes.
    fn unindexed(path: &Path) {
        let f = std::fs::File::create(path).expect("create");
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .compression(Some(mcap::Compression::Zstd))
            .emit_message_indexes(false)
            .create(std::io::BufWriter::new(f))
            .expect("writer");
        let chans = [
            w.add_channel(0, "/a", "x", &BTreeMap::new()).expect("a"),
            w.add_channel(0, "/b", "x", &BTreeMap::new()).expect("b"),
        ];
        for k in 0..80u64 {
            let header = mcap::records::MessageHeader {
                channel_id: chans[k as usize % 2],
                sequence: k as u32,
                log_time: k,
                publish_time: k,
            };
            w.write_to_known_channel(&header, &k.to_le_bytes())
                .expect("message");
            if k % 10 == 9 {
                w.flush().expect("chunk");
            }
        }
        w.finish().expect("finish");
    }

    fn message_index_offsets(path: &Path) -> Vec<usize> {
        let bytes = std::fs::read(path).expect("read");
        let s = mcap::Summary::read(&bytes)
            .expect("summary")
            .expect("a summary");
        s.chunk_indexes
            .iter()
            .map(|c| c.message_index_offsets.len())
            .collect()
    }

    #[test]
    fn a_closed_recording_gets_message_indexes_in_place() {
        let dir = std::env::temp_dir().join(format!("launchsim-index-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("run.mcap");
        unindexed(&path);
        assert!(message_index_offsets(&path).iter().all(|&n| n == 0));
        let before = crate::reader::read_file(&path).expect("reads").counts;
        assert_eq!(index_in_place(&path).expect("indexed"), 80);
        let offsets = message_index_offsets(&path);
        assert!(
            !offsets.is_empty() && offsets.iter().all(|&n| n == 2),
            "{offsets:?}"
        );
        assert_eq!(
            crate::reader::read_file(&path).expect("reads").counts,
            before
        );
        assert!(!dir.join("run.mcap.indexing").exists());

        // A damaged file is left as it was, and says so.
        let mut bytes = std::fs::read(&path).expect("read");
        bytes.truncate(bytes.len() / 2);
        std::fs::write(&path, &bytes).expect("write");
        let err = index_in_place(&path).expect_err("damaged");
        assert!(matches!(err, IndexError::Damaged { .. }), "{err}");
        assert!(err.to_string().contains("launchsim recover"), "{err}");
        assert_eq!(std::fs::read(&path).expect("read"), bytes);
        assert!(!dir.join("run.mcap.indexing").exists());
        std::fs::remove_dir_all(&dir).expect("clean");
    }

    #[test]
    fn the_indexer_counts_what_it_could_not_do() {
        let mut ix = Indexer::new(vec!["false".into()]);
        ix.start(Path::new("/nonexistent.mcap"));
        let mut missing = Indexer::new(vec!["/nonexistent/indexer".into()]);
        missing.start(Path::new("/x.mcap"));
        ix.reap(true);
        missing.reap(true);
        assert_eq!((ix.indexed, ix.failures.len()), (0, 1), "{:?}", ix.failures);
        assert!(ix.failures[0].contains("not indexed"), "{:?}", ix.failures);
        assert_eq!(missing.failures.len(), 1);
        assert!(
            missing.failures[0].contains("did not start"),
            "{:?}",
            missing.failures
        );
        let mut ok = Indexer::new(vec!["true".into()]);
        ok.start(Path::new("/x.mcap"));
        ok.reap(true);
        assert_eq!((ok.indexed, ok.failures.len()), (1, 0));
    }
}

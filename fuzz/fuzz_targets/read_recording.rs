//! The recording reader on arbitrary bytes: it must return Ok or an error,
//! never panic, hang or allocate without bound. Run (README):
//!   RUSTC_BOOTSTRAP=1 cargo fuzz run read_recording -- -max_total_time=600 -rss_limit_mb=2048
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = recordings::reader::read_bytes(std::path::Path::new("fuzz.mcap"), data);
});

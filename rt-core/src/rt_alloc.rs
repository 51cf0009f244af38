//! A global allocator that keeps the system allocator out of the loop thread.
//!
//! What it does. Small allocations of threads marked with [`enter_rt_thread`]
//! are served from a fixed, preallocated pool: a lock-free bitmap over
//! [`POOL_BLOCKS`] blocks of [`POOL_BLOCK_SIZE`] bytes in static memory
//! (locked in RAM by `mlockall`). No lock, no system call, no system-allocator
//! call; O(1) in practice (a scan of 16 words at worst). Everything else goes
//! to the system allocator. Allocations of a marked thread that the pool
//! cannot serve (too large, or the pool exhausted) are counted
//! ([`system_allocations_on_rt_threads`]), and so are the pool's
//! ([`pool_allocations`]): the run's summary prints both for the loop thread.
//!
//! History. The pool was made for iceoryx2 0.10, which heap-allocates one
//! small reference-counted state per loaned sample (`SampleMutUninit::new` →
//! `Rc::new`, about 48 bytes) and, when a client connects, strings and system
//! calls inside `send`. The loop no longer calls iceoryx2 at all (it hands
//! frames to `bridges::motion_thread`), so a tick now allocates nothing, from
//! the pool or the system: `tests/zero_alloc.rs` asserts both, with clients
//! joining and leaving. The pool stays as the guard that keeps any small
//! allocation a future change lets onto the tick off the system allocator,
//! counted so that the tests catch it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::{Cell, UnsafeCell};
use std::sync::atomic::{AtomicU64, Ordering};

/// Bytes per pool block.
pub const POOL_BLOCK_SIZE: usize = 128;
/// Blocks in the pool.
pub const POOL_BLOCKS: usize = 1024;
const WORDS: usize = POOL_BLOCKS / 64;

#[repr(C, align(128))]
struct Pool(UnsafeCell<[[u8; POOL_BLOCK_SIZE]; POOL_BLOCKS]>);

// SAFETY: blocks are handed out exclusively through the atomic bitmap.
unsafe impl Sync for Pool {}

static POOL: Pool = Pool(UnsafeCell::new([[0; POOL_BLOCK_SIZE]; POOL_BLOCKS]));
static USED: [AtomicU64; WORDS] = [const { AtomicU64::new(0) }; WORDS];
static POOL_ALLOCS: AtomicU64 = AtomicU64::new(0);
static SYSTEM_ON_RT: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static RT_THREAD: Cell<bool> = const { Cell::new(false) };
}

/// Marks the calling thread as a real-time thread: from now on its small
/// allocations come from the pool and any other allocation is counted.
pub fn enter_rt_thread() {
    RT_THREAD.with(|c| c.set(true));
}

/// Unmarks the calling thread.
pub fn leave_rt_thread() {
    RT_THREAD.with(|c| c.set(false));
}

/// Allocations served by the pool since the process started.
pub fn pool_allocations() -> u64 {
    POOL_ALLOCS.load(Ordering::Relaxed)
}

/// Allocations of marked threads that went to the system allocator.
pub fn system_allocations_on_rt_threads() -> u64 {
    SYSTEM_ON_RT.load(Ordering::Relaxed)
}

/// Pool blocks in use now.
pub fn pool_blocks_in_use() -> u32 {
    USED.iter()
        .map(|w| w.load(Ordering::Relaxed).count_ones())
        .sum()
}

fn is_rt_thread() -> bool {
    // `try_with`: during thread teardown the slot may be gone; not RT then.
    RT_THREAD.try_with(|c| c.get()).unwrap_or(false)
}

fn pool_base() -> usize {
    POOL.0.get() as usize
}

fn in_pool(ptr: *mut u8) -> Option<usize> {
    let p = ptr as usize;
    let base = pool_base();
    (p >= base && p < base + POOL_BLOCKS * POOL_BLOCK_SIZE).then(|| (p - base) / POOL_BLOCK_SIZE)
}

fn pool_alloc() -> Option<*mut u8> {
    for (w, word) in USED.iter().enumerate() {
        let mut cur = word.load(Ordering::Relaxed);
        while cur != u64::MAX {
            let bit = (!cur).trailing_zeros() as usize;
            match word.compare_exchange_weak(
                cur,
                cur | (1 << bit),
                Ordering::Acquire,
                Ordering::Relaxed,
            ) {
                Ok(_) => {
                    let i = w * 64 + bit;
                    return Some((pool_base() + i * POOL_BLOCK_SIZE) as *mut u8);
                }
                Err(now) => cur = now,
            }
        }
    }
    None
}

fn pool_free(i: usize) {
    USED[i / 64].fetch_and(!(1 << (i % 64)), Ordering::Release);
}

/// See the module documentation.
pub struct RtAllocator;

// SAFETY: pool blocks are exclusive (atomic bitmap), aligned to 128 bytes and
// POOL_BLOCK_SIZE long; everything else is forwarded to `System` unchanged.
unsafe impl GlobalAlloc for RtAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if is_rt_thread() {
            if layout.size() <= POOL_BLOCK_SIZE
                && layout.align() <= POOL_BLOCK_SIZE
                && let Some(p) = pool_alloc()
            {
                POOL_ALLOCS.fetch_add(1, Ordering::Relaxed);
                return p;
            }
            SYSTEM_ON_RT.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        match in_pool(ptr) {
            Some(i) => pool_free(i),
            // SAFETY: not a pool block, so it came from `System` with this layout.
            None => unsafe { System.dealloc(ptr, layout) },
        }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if in_pool(ptr).is_some() || is_rt_thread() {
            // SAFETY: the caller guarantees a valid layout of new_size.
            let new_layout = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
            // SAFETY: as for alloc/dealloc; the copy covers the smaller size.
            unsafe {
                let new = self.alloc(new_layout);
                if !new.is_null() {
                    std::ptr::copy_nonoverlapping(ptr, new, layout.size().min(new_size));
                    self.dealloc(ptr, layout);
                }
                new
            }
        } else {
            // SAFETY: a System block, reallocated by System.
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pool_blocks_are_distinct_and_come_back() {
        let a = pool_alloc().expect("block");
        let b = pool_alloc().expect("block");
        assert_ne!(a, b);
        assert_eq!(a as usize % POOL_BLOCK_SIZE, 0);
        let ia = in_pool(a).expect("in pool");
        let ib = in_pool(b).expect("in pool");
        pool_free(ia);
        pool_free(ib);
        assert!(in_pool(std::ptr::null_mut()).is_none());
    }
}

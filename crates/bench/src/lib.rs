//! Measurements for the benchmark harness: our side of each stage, the
//! hand-written reference right-hand side, and a counting allocator for peak
//! memory.

use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The system allocator, counting live and peak bytes.
pub struct CountingAllocator;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: same contract as the caller's.
        let p = unsafe { SystemAlloc.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { SystemAlloc.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: same contract as the caller's.
        let p = unsafe { SystemAlloc.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size
                    - layout.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

/// Resets the peak to the current live size.
pub fn reset_peak() {
    PEAK.store(LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
}

/// Peak bytes since the last [`reset_peak`], above the live size at that reset.
pub fn peak_bytes() -> usize {
    PEAK.load(Ordering::Relaxed)
}

/// Live bytes now.
pub fn live_bytes() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// Median seconds per call of `f` over `batches` batches of about `target_s` each.
pub fn per_call(mut f: impl FnMut(), target_s: f64, batches: usize) -> f64 {
    let t0 = Instant::now();
    f();
    let est = t0.elapsed().as_secs_f64().max(1e-9);
    let n = ((target_s / est) as usize).clamp(1, 50_000_000);
    let mut per: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    per[per.len() / 2]
}

/// The benchmark's N = 1 system written by hand (cart + one rod, spring, damper,
/// drive, joint damper): q̈ from the closed-form 2×2 mass matrix, solved by
/// Cramer's rule. The reference for the speed of one right-hand side.
#[inline(never)]
pub fn hand_rhs_n1(t: f64, y: &[f64; 4], out: &mut [f64; 2]) {
    const M: f64 = 1.0;
    const K: f64 = 20.0;
    const C: f64 = 0.5;
    const G: f64 = 9.81;
    const CD: f64 = 0.02;
    const F0: f64 = 2.0;
    const OMEGA: f64 = 3.0;
    const MR: f64 = 0.5;
    const L: f64 = 0.4;
    let (x, th, xd, thd) = (y[0], y[1], y[2], y[3]);
    let (s, c) = th.sin_cos();
    let a = M + MR;
    let b = MR * L / 2.0 * c;
    let d = MR * L * L / 3.0;
    let f1 = F0 * (OMEGA * t).sin() - C * xd - K * x + MR * L / 2.0 * s * thd * thd;
    let f2 = -MR * G * L / 2.0 * s - CD * thd;
    let det = a * d - b * b;
    out[0] = (f1 * d - b * f2) / det;
    out[1] = (a * f2 - b * f1) / det;
}

//! Spare response buffers: the lanes' acceleration histories are handed back once their
//! metrics are taken ([`recycle`]) and reused by the next batch on the same thread, so that
//! each batch does not fault fresh pages in (about 2 % of a crossing, docs/performance.md
//! "The run's other stages, session 9").

use super::ModalResponse;
use std::cell::RefCell;

/// Most buffers kept per thread: two lane batches of one point each, or one of two points.
const KEPT: usize = 16;

thread_local! {
    static SPARE: RefCell<Vec<Vec<f64>>> = const { RefCell::new(Vec::new()) };
}

/// An empty buffer with room for `samples`: a spare one of this thread where there is one.
pub(super) fn buffer(samples: usize) -> Vec<f64> {
    let mut b = SPARE.with(|s| s.borrow_mut().pop()).unwrap_or_default();
    b.clear();
    b.reserve_exact(samples);
    b
}

/// Hand `response`'s acceleration histories back for the next lane batch on this thread
/// (a caller done with a response from [`solve_batch`](super::solve_batch)); beyond a few
/// buffers they are freed.
pub fn recycle(response: ModalResponse) {
    SPARE.with(|s| {
        let mut spare = s.borrow_mut();
        for p in response.points {
            if spare.len() < KEPT {
                spare.push(p.acceleration_mps2);
            }
        }
    });
}

//! A value that thread mode and an interrupt hand to each other, in place of a `static mut`:
//! whoever takes it holds it alone until the guard drops, and a taker that finds it held gets
//! nothing (never a second `&mut`). A take is one atomic swap.

use core::cell::UnsafeCell;
use core::ops::{Deref, DerefMut};
use core::sync::atomic::{AtomicBool, Ordering};

/// The value and whether someone holds it.
pub struct Handoff<T> {
    held: AtomicBool,
    value: UnsafeCell<T>,
}

// SAFETY: `take` gives at most one guard at a time (the swap is atomic), so the value is
// reached from one context at a time; `T: Send` lets it move between them.
#[allow(unsafe_code)]
unsafe impl<T: Send> Sync for Handoff<T> {}

impl<T> Handoff<T> {
    /// `value`, held by no one. `const`, for a `static`.
    pub const fn new(value: T) -> Self {
        Handoff {
            held: AtomicBool::new(false),
            value: UnsafeCell::new(value),
        }
    }

    /// The value, alone until the guard drops; `None` while someone else holds it.
    pub fn take(&self) -> Option<Taken<'_, T>> {
        if self.held.swap(true, Ordering::Acquire) {
            None
        } else {
            Some(Taken { from: self })
        }
    }
}

/// The value, held: given back when dropped.
pub struct Taken<'a, T> {
    from: &'a Handoff<T>,
}

impl<T> Deref for Taken<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        // SAFETY: this guard is the only one (see `take`) until it drops.
        #[allow(unsafe_code)]
        unsafe {
            &*self.from.value.get()
        }
    }
}

impl<T> DerefMut for Taken<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        // SAFETY: as in `deref`.
        #[allow(unsafe_code)]
        unsafe {
            &mut *self.from.value.get()
        }
    }
}

impl<T> Drop for Taken<'_, T> {
    fn drop(&mut self) {
        self.from.held.store(false, Ordering::Release);
    }
}

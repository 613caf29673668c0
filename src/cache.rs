//! A one-entry cache shared by the threads of a process, whose lock is never waited for
//! (the binding's last model, `params.rs`, and last ensemble, `ensemble/cache.rs`).
//!
//! Its lock is only ever tried: a slot another thread holds at that moment is simply not used
//! (nothing taken, nothing stored), which costs a rebuild, never a wait. Waiting would be a
//! hang in a process forked while another thread held the lock (a `ProcessPoolExecutor` with
//! the fork start method, the default on Linux before Python 3.14): the child inherits the
//! lock held, by a thread that does not exist in it.

use std::sync::{Mutex, MutexGuard, TryLockError};

/// One cached value, or none.
pub(crate) struct Slot<T>(Mutex<Option<T>>);

impl<T> Slot<T> {
    /// An empty slot.
    pub(crate) const fn new() -> Slot<T> {
        Slot(Mutex::new(None))
    }

    /// The lock if it is free at once (a poisoned lock too: the slot holds a whole value or
    /// none, whatever panicked while it was held).
    fn try_guard(&self) -> Option<MutexGuard<'_, Option<T>>> {
        match self.0.try_lock() {
            Ok(g) => Some(g),
            Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(TryLockError::WouldBlock) => None,
        }
    }

    /// `f` of the cached value, or None if the slot is empty or busy.
    pub(crate) fn peek<R>(&self, f: impl FnOnce(&T) -> Option<R>) -> Option<R> {
        self.try_guard()?.as_ref().and_then(f)
    }

    /// The cached value if `keep` accepts it, taken out of the slot (which is then empty); None
    /// if the slot is empty, busy, or its value not accepted (which is then dropped).
    pub(crate) fn take_if(&self, keep: impl FnOnce(&T) -> bool) -> Option<T> {
        self.try_guard()?.take().filter(keep)
    }

    /// Cache `value`, replacing the slot's; dropped instead if the slot is busy.
    pub(crate) fn put(&self, value: T) {
        if let Some(mut g) = self.try_guard() {
            *g = Some(value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Slot;
    use std::sync::mpsc;

    #[test]
    fn a_busy_slot_is_skipped_without_waiting() {
        static SLOT: Slot<u32> = Slot::new();
        SLOT.put(7);
        assert_eq!(SLOT.peek(|v| Some(*v)), Some(7));
        let (held, release) = (mpsc::channel(), mpsc::channel::<()>());
        let holder = std::thread::spawn(move || {
            let _g = SLOT.0.lock().unwrap();
            held.0.send(()).unwrap();
            release.1.recv().unwrap();
        });
        held.1.recv().unwrap();
        // While another thread holds the lock: every call returns at once, changing nothing.
        assert_eq!(SLOT.peek(|v| Some(*v)), None);
        assert_eq!(SLOT.take_if(|_| true), None);
        SLOT.put(9);
        release.0.send(()).unwrap();
        holder.join().unwrap();
        assert_eq!(SLOT.take_if(|v| *v == 7), Some(7));
        assert_eq!(SLOT.take_if(|_| true), None, "taken");
        SLOT.put(3);
        assert_eq!(SLOT.take_if(|v| *v == 4), None, "not accepted");
        assert_eq!(SLOT.peek(|v| Some(*v)), None, "and dropped");
    }

    #[test]
    fn a_poisoned_slot_is_still_used() {
        static SLOT: Slot<u32> = Slot::new();
        SLOT.put(5);
        let _ = std::thread::spawn(|| {
            let _g = SLOT.0.lock().unwrap();
            panic!("poison the lock");
        })
        .join();
        assert!(SLOT.0.is_poisoned());
        assert_eq!(SLOT.take_if(|_| true), Some(5));
    }
}

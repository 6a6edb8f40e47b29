//! A bake's frame files written in order on a thread of their own, so that a frame's fsyncs (which wait on
//! the disk, not the processor) overlap the computation of the next frames.
//!
//! Batches are written in the order they are pushed, each file atomically ([`write_atomic`]) and in the
//! batch's order, so what reaches the disk is exactly what a writer on the caller's thread would have left
//! at every moment: a crash still leaves a manifest that lists only complete frames. At most
//! [`QUEUED_BATCHES`] batches wait, which bounds both the memory held and how far the disk lags behind.
//! The first error stops the thread; the next push or [`FileQueue::flush`] returns it.

use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, SyncSender};
use std::thread::JoinHandle;

use crate::bake::{write_atomic, BakeError};

/// Batches that may wait behind the one being written.
const QUEUED_BATCHES: usize = 2;

/// Files to write in order, then files to remove (whose removal may fail: they are leftovers).
#[derive(Default)]
pub struct Batch {
    pub writes: Vec<(PathBuf, Vec<u8>)>,
    pub removals: Vec<PathBuf>,
}

/// The writing thread, started at the first push and stopped by [`FileQueue::flush`].
#[derive(Default)]
pub struct FileQueue {
    sender: Option<SyncSender<Batch>>,
    thread: Option<JoinHandle<Result<(), BakeError>>>,
}

impl FileQueue {
    /// Queues `batch`; an error is one of an earlier batch, which stopped the writing.
    pub fn push(&mut self, batch: Batch) -> Result<(), BakeError> {
        if self.sender.is_none() {
            let (sender, receiver) = sync_channel::<Batch>(QUEUED_BATCHES);
            let thread = std::thread::Builder::new().name("ressort-bake-writer".into()).spawn(move || {
                for batch in receiver {
                    for (path, bytes) in &batch.writes {
                        write_atomic(path, bytes)?;
                    }
                    for path in &batch.removals {
                        let _ = std::fs::remove_file(path);
                    }
                }
                Ok(())
            });
            let thread = thread.map_err(|e| BakeError::Io { path: PathBuf::from("."), message: e.to_string() })?;
            (self.sender, self.thread) = (Some(sender), Some(thread));
        }
        match self.sender.as_ref().map(|sender| sender.send(batch)) {
            Some(Ok(())) => Ok(()),
            // The thread stopped at an error: say which.
            _ => self.flush(),
        }
    }

    /// Waits until every queued batch is on the disk; the first error of the writing, if any.
    pub fn flush(&mut self) -> Result<(), BakeError> {
        self.sender = None; // ends the thread's loop once the queue is drained
        match self.thread.take().map(JoinHandle::join) {
            None | Some(Ok(Ok(()))) => Ok(()),
            Some(Ok(Err(error))) => Err(error),
            Some(Err(_)) => Err(BakeError::Io { path: PathBuf::from("."), message: "the bake writer panicked".into() }),
        }
    }
}

impl Drop for FileQueue {
    /// Whatever was queued is written before the bake is let go (an error here was already the caller's to
    /// see at its next push or flush).
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::{Batch, FileQueue};

    #[test]
    fn batches_reach_the_disk_in_order_and_a_failed_write_is_reported_by_flush() {
        let dir = std::env::temp_dir().join(format!("ressort-file-queue-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a"), dir.join("b"));
        let mut queue = FileQueue::default();
        for k in 0..5u8 {
            // Each batch rewrites `a`, writes `b` after it, and removes the `b` of the batch before.
            let writes = vec![(a.clone(), vec![k]), (b.clone(), vec![k, k])];
            queue.push(Batch { writes, removals: if k == 4 { vec![b.clone()] } else { Vec::new() } }).unwrap();
        }
        queue.flush().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), vec![4], "the last batch's file");
        assert!(!b.exists(), "removals come after the batch's writes");
        let missing = dir.join("no-such-folder").join("c");
        queue.push(Batch { writes: vec![(missing, vec![1])], removals: Vec::new() }).unwrap();
        let error = queue.flush().unwrap_err().to_string();
        assert!(error.contains("no-such-folder"), "{error}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

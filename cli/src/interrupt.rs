//! Ctrl-C (SIGINT) and SIGTERM: an interrupted run leaves no lock, staging folder or `.part` file.
//!
//! A thread of [`signal_hook`] waits for either signal. The output folders open in this process
//! ([`Staged`], an `OutDir` with its lock and staging folder) and the downloads in flight (their
//! `.part` files) are listed in one registry; on a signal the thread removes them (and an output
//! folder this run created, if it is still empty), then ends the process as the signal's default
//! action would, so that the shell sees the signal. A commit holds the registry while it moves the
//! staged files into place, so an interrupt waits for it and never leaves a folder half replaced.
//! (signal-hook rather than a hand-written `sigaction`: the handler must be async-signal-safe, and
//! the crate's self-pipe thread lets the cleanup run as ordinary Rust; the library knows nothing of
//! signals.) A run killed outright (SIGKILL, a power cut) leaves its lock; the next run takes it
//! over once that process is gone (`OutDir::open`).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use zpb::output::OutDir;
use zpb::ZpbError;

/// What an interrupt must remove.
#[derive(Default)]
struct Registry {
    next_id: usize,
    /// (id, folder, staging folder, lock, created by this run)
    outs: Vec<(usize, PathBuf, PathBuf, PathBuf, bool)>,
    /// (id, `.part` files of a download in flight)
    parts: Vec<(usize, Vec<PathBuf>)>,
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry { next_id: 0, outs: Vec::new(), parts: Vec::new() });

fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Starts the thread that cleans up on SIGINT and SIGTERM (nothing on systems without them).
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else { return };
        let _ = std::thread::Builder::new().name("zpb-interrupt".into()).spawn(move || {
            if let Some(signal) = signals.forever().next() {
                clean_up();
                let name = if signal == SIGINT { "SIGINT" } else { "SIGTERM" };
                crate::diagnostic(&format!("interrupted ({name}): the output folders are as they were"));
                let _ = signal_hook::low_level::emulate_default_handler(signal);
                std::process::exit(128 + signal);
            }
        });
    }
}

/// Removes everything registered; holds the registry to the end (the process is about to end).
fn clean_up() {
    let r = registry();
    for (_, files) in &r.parts {
        for f in files {
            let _ = std::fs::remove_file(f);
        }
    }
    for (_, dir, staging, lock, created) in &r.outs {
        let _ = std::fs::remove_dir_all(staging);
        let _ = std::fs::remove_file(lock);
        if *created {
            let _ = std::fs::remove_dir(dir);
        }
    }
    std::mem::forget(r);
}

/// An output folder opened for this run, known to the interrupt thread until it is committed or
/// dropped.
pub struct Staged {
    out: Option<OutDir>,
    id: usize,
}

/// Opens `dir` as `OutDir::open` does, printing its note (a stale lock taken over) on stderr.
pub fn open(dir: &Path) -> Result<Staged, ZpbError> {
    let mut r = registry();
    let out = OutDir::open(dir)?;
    if let Some(n) = out.note() {
        crate::diagnostic(&format!("note: {n}"));
    }
    let id = r.next_id;
    r.next_id += 1;
    r.outs.push((id, dir.to_path_buf(), out.path().to_path_buf(), out.lock_path().to_path_buf(), out.created()));
    Ok(Staged { out: Some(out), id })
}

impl Staged {
    /// Where to write the files.
    pub fn path(&self) -> &Path {
        self.out.as_ref().expect("open until committed").path()
    }

    /// Moves the files into place (an interrupt waits until this is done).
    pub fn commit(mut self) -> Result<(), ZpbError> {
        let mut r = registry();
        let result = self.out.take().expect("committed once").commit();
        r.outs.retain(|o| o.0 != self.id);
        result
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // A failed run: OutDir's own drop removes the staging folder and the lock, under the
        // registry so that an interrupt meanwhile finds either all of it or nothing.
        let mut r = registry();
        drop(self.out.take());
        r.outs.retain(|o| o.0 != self.id);
    }
}

/// `.part` files of a download in flight, removed on an interrupt until this is dropped.
pub struct Parts(usize);

pub fn watch_parts(files: Vec<PathBuf>) -> Parts {
    let mut r = registry();
    let id = r.next_id;
    r.next_id += 1;
    r.parts.push((id, files));
    Parts(id)
}

impl Drop for Parts {
    fn drop(&mut self) {
        registry().parts.retain(|p| p.0 != self.0);
    }
}

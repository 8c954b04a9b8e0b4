//! Output directories that are never a mix of two runs.
//!
//! [`OutputDir::prepare`] checks the requested directory before any work is done, and creates
//! a fresh hidden sibling `.<name>.tmp-<pid>-<n>` that receives every output file.
//! [`OutputDir::publish`] then moves it into place with `rename`, so the directory appears whole:
//!
//! * if the directory does not exist or is empty, the temporary directory is renamed onto it;
//! * if it is not empty and replacing was allowed ([`Policy::Replace`]), the old directory is
//!   first renamed to a hidden sibling `.<name>.old-<pid>-<n>`, the temporary directory is
//!   renamed into place and the old one is removed. At no instant does the directory hold files
//!   of two runs (between the two renames it is briefly absent). If the second rename fails, the
//!   old directory is put back.
//!
//! The guarantee is about what a reader sees while the process runs and after it ends, however
//! it ends (error, panic, signal): never a directory mixing two runs. It is not durability
//! across a power loss or kernel crash: nothing is `fsync`ed (that cost 1–2 ms per large file
//! on this project's machine, and `numpy.save`, MATLAB's `save` or cargo do not sync by default
//! either), so after a crash shortly after a run the new files may be empty or shorter.
//! Files are written directly into the temporary directory ([`OutputDir::write`]): a temporary
//! name and rename per file would add nothing there, since nothing reads that directory before
//! it is published whole.
//!
//! An [`OutputDir`] that is dropped without being published removes its temporary directory.
//! Every temporary directory in progress is also kept in a process-wide registry, so that
//! [`remove_all_in_progress`] (called by the signal handler of [`install_signal_handler`] and by
//! the `flexarm` command's panic hook) can remove them before the process exits.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// What may happen to an existing, non-empty output directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Policy {
    /// Refuse it (the default of `flexarm run` and `flexarm sweep`).
    Refuse,
    /// Replace it whole (`--force`, and always for `flexarm paper`).
    Replace,
}

impl Policy {
    /// [`Policy::Replace`] if `force`, else [`Policy::Refuse`].
    pub fn from_force(force: bool) -> Self {
        if force {
            Policy::Replace
        } else {
            Policy::Refuse
        }
    }
}

/// Errors of preparing or publishing an output directory; each names the directory.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputDirError {
    /// The path exists and is not a directory.
    #[error("output `{path}` exists and is not a directory")]
    NotADirectory {
        /// The requested output path.
        path: PathBuf,
    },
    /// The directory exists, is not empty, and replacing it was not allowed.
    #[error(
        "output directory `{path}` is not empty; choose another --out or pass --force to replace it"
    )]
    NotEmpty {
        /// The requested output directory.
        path: PathBuf,
    },
    /// The path names no directory that could be replaced (`/`, the current directory or one of
    /// its ancestors).
    #[error("refusing to use `{path}` as output directory: {reason}")]
    Unusable {
        /// The requested output path.
        path: PathBuf,
        /// Why.
        reason: &'static str,
    },
    /// The directory holds one of the command's inputs, which replacing it would delete.
    #[error(
        "refusing to use `{path}` as output directory: it holds `{input}`, an input of this command, which replacing it would delete; choose another --out"
    )]
    HoldsInput {
        /// The requested output directory.
        path: PathBuf,
        /// The input inside it.
        input: PathBuf,
    },
    /// A file-system operation failed.
    #[error("cannot {action} `{path}`: {source}")]
    Io {
        /// What was attempted (`create`, `read`, `rename`, …).
        action: &'static str,
        /// The path concerned.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

fn io_error(
    action: &'static str,
    path: &Path,
) -> impl FnOnce(std::io::Error) -> OutputDirError + use<> {
    let path = path.to_path_buf();
    move |source| OutputDirError::Io {
        action,
        path,
        source,
    }
}

/// The temporary directories of this process that are not published yet.
static IN_PROGRESS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn registry() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves a list that is still valid.
    IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner())
}

fn unregister(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// `remove_dir_all`, retried a few times (a file may be created while the tree is removed);
/// a path that is already gone is a success.
fn remove_tree(path: &Path) -> std::io::Result<()> {
    let mut last = Ok(());
    for _ in 0..5 {
        match std::fs::remove_dir_all(path) {
            Ok(()) => return Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => last = Err(e),
        }
    }
    last
}

/// Removes every temporary directory in progress.
/// Returns the number of directories removed. If the registry is busy (a directory is being
/// published right now), waits for that to finish when `wait` is true, and otherwise does
/// nothing and returns 0 (for a panic hook, which must not wait for its own thread).
pub fn remove_all_in_progress(wait: bool) -> usize {
    let mut list = if wait {
        registry()
    } else {
        match IN_PROGRESS.try_lock() {
            Ok(g) => g,
            Err(std::sync::TryLockError::Poisoned(e)) => e.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return 0,
        }
    };
    let mut removed = 0;
    for p in list.drain(..) {
        if remove_tree(&p).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Installs a handler for SIGINT, SIGTERM and SIGHUP (Ctrl-C and termination on Windows) that
/// removes every temporary directory in progress, prints `flexarm: interrupted` on stderr and
/// exits with code 130. Call it once, at start-up.
pub fn install_signal_handler() -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(|| {
        // Waits for a publication in progress, so the output is either the old or the new one.
        let mut list = registry();
        for p in list.drain(..) {
            let _ = remove_tree(&p);
        }
        eprintln!("flexarm: interrupted; temporary output removed");
        // Exit while still holding the lock, so no directory is registered after the cleanup.
        std::process::exit(130);
    })
}

/// A unique hidden sibling of `target`: `.<name>.<tag>-<pid>-<n>`, created (for `create`) or
/// merely unused (for a rename target).
fn sibling(parent: &Path, name: &str, tag: &str, create: bool) -> Result<PathBuf, OutputDirError> {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let candidate = parent.join(format!(".{name}.{tag}-{}-{n}", std::process::id()));
        if create {
            match std::fs::create_dir(&candidate) {
                Ok(()) => return Ok(candidate),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(io_error("create a temporary directory in", parent)(e)),
            }
        } else if std::fs::symlink_metadata(&candidate).is_err() {
            return Ok(candidate);
        }
    }
}

/// What the target path holds right now.
enum State {
    Missing,
    Empty,
    NonEmpty,
}

fn state(path: &Path) -> Result<State, OutputDirError> {
    match std::fs::metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(State::Missing),
        Err(e) => Err(io_error("inspect", path)(e)),
        Ok(m) if !m.is_dir() => Err(OutputDirError::NotADirectory {
            path: path.to_path_buf(),
        }),
        Ok(_) => {
            let mut entries = std::fs::read_dir(path).map_err(io_error("read", path))?;
            Ok(if entries.next().is_none() {
                State::Empty
            } else {
                State::NonEmpty
            })
        }
    }
}

/// An output directory being written: files go into [`OutputDir::path`] (a temporary
/// directory) and appear at the requested path only on [`OutputDir::publish`].
#[derive(Debug)]
pub struct OutputDir {
    /// The requested directory (symbolic links resolved).
    target: PathBuf,
    /// The path as the user gave it, for messages.
    requested: PathBuf,
    /// The temporary sibling receiving the files.
    tmp: PathBuf,
    policy: Policy,
    published: bool,
}

impl OutputDir {
    /// Checks that `path` can receive the output and creates the temporary directory beside it
    /// (creating the parent directories if needed), before any work is done.
    ///
    /// Fails if `path` exists and is not a directory, if it is a non-empty directory and
    /// `policy` is [`Policy::Refuse`], if it is `/`, the current directory or one of its
    /// ancestors, or if the temporary directory cannot be created.
    pub fn prepare(path: &Path, policy: Policy) -> Result<OutputDir, OutputDirError> {
        Self::prepare_keeping(path, policy, &[])
    }

    /// [`OutputDir::prepare`] for a command that reads `inputs` (files or directories):
    /// refuses a directory that holds one of them ([`OutputDirError::HoldsInput`]), since
    /// publishing replaces the directory whole (`flexarm run dir/s.toml --out dir --force`
    /// deleted `s.toml`).
    ///
    /// # Errors
    /// [`OutputDirError::HoldsInput`], and those of [`OutputDir::prepare`].
    pub fn prepare_keeping(
        path: &Path,
        policy: Policy,
        inputs: &[&Path],
    ) -> Result<OutputDir, OutputDirError> {
        if let Ok(target) = std::fs::canonicalize(path) {
            for input in inputs {
                if std::fs::canonicalize(input).is_ok_and(|i| i.starts_with(&target)) {
                    return Err(OutputDirError::HoldsInput {
                        path: path.to_path_buf(),
                        input: input.to_path_buf(),
                    });
                }
            }
        }
        Self::prepare_checked(path, policy)
    }

    fn prepare_checked(path: &Path, policy: Policy) -> Result<OutputDir, OutputDirError> {
        let requested = path.to_path_buf();
        if path.as_os_str().is_empty() {
            return Err(OutputDirError::Unusable {
                path: requested,
                reason: "the path is empty",
            });
        }
        // Work on the directory a symbolic link points to, not on the link.
        let mut target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                std::fs::canonicalize(path).map_err(io_error("resolve", path))?
            }
            _ => path.to_path_buf(),
        };
        match state(&target)? {
            State::NonEmpty if policy == Policy::Refuse => {
                return Err(OutputDirError::NotEmpty { path: requested });
            }
            State::Missing => {}
            State::Empty | State::NonEmpty => {
                // `.`, `..`, `dir/..`: name the directory itself, then check that it is not
                // where we stand.
                target = std::fs::canonicalize(&target).map_err(io_error("resolve", path))?;
                if let Ok(cwd) = std::env::current_dir().and_then(std::fs::canonicalize) {
                    if cwd.starts_with(&target) {
                        return Err(OutputDirError::Unusable {
                            path: requested,
                            reason: "it is the current directory or one of its ancestors",
                        });
                    }
                }
            }
        }
        let name = match target.file_name() {
            Some(n) if !matches!(n.to_str(), Some(".") | Some("..")) => {
                n.to_string_lossy().into_owned()
            }
            _ => {
                return Err(OutputDirError::Unusable {
                    path: requested,
                    reason: "it names no directory that can be created or replaced",
                });
            }
        };
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(io_error("create", &parent))?;
        let mut list = registry();
        let tmp = sibling(&parent, &name, "tmp", true)?;
        list.push(tmp.clone());
        drop(list);
        Ok(OutputDir {
            target,
            requested,
            tmp,
            policy,
            published: false,
        })
    }

    /// The temporary directory to write every output file into.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Writes `contents` to the file `name` of the temporary directory, directly: nothing reads
    /// that directory before [`OutputDir::publish`] renames it into place whole, so a file
    /// written there needs neither a temporary name and rename of its own
    /// ([`flexarm::sim::io::write_atomic`]) nor an `fsync` (see the module docs: the rename
    /// keeps the output from ever mixing two runs; durability across a power loss is not
    /// promised).
    pub fn write(&self, name: impl AsRef<Path>, contents: impl AsRef<[u8]>) -> std::io::Result<()> {
        std::fs::write(self.tmp.join(name), contents)
    }

    /// The requested output directory, as given.
    pub fn requested(&self) -> &Path {
        &self.requested
    }

    /// Moves the temporary directory into place (see the module docs). The directory is checked
    /// again: if it became non-empty meanwhile and replacing is not allowed, or it is no longer a
    /// directory, this fails and the temporary directory is removed.
    pub fn publish(mut self) -> Result<(), OutputDirError> {
        // Held throughout, so an interrupt sees either the old or the new directory.
        let mut list = registry();
        let result = self.publish_locked();
        if result.is_ok() {
            self.published = true;
            unregister(&mut list, &self.tmp);
        }
        drop(list);
        result
    }

    fn publish_locked(&self) -> Result<(), OutputDirError> {
        let target = &self.target;
        let move_in =
            || std::fs::rename(&self.tmp, target).map_err(io_error("create", &self.requested));
        match state(target)? {
            State::Missing | State::Empty => move_in(),
            State::NonEmpty if self.policy == Policy::Refuse => Err(OutputDirError::NotEmpty {
                path: self.requested.clone(),
            }),
            State::NonEmpty => {
                let parent = self.tmp.parent().unwrap_or(Path::new("."));
                let name = target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let old = sibling(parent, &name, "old", false)?;
                // `old` is not registered for removal: until the new directory is in place it
                // holds the user's only copy of the previous output.
                std::fs::rename(target, &old).map_err(io_error("move aside", &self.requested))?;
                if let Err(e) = move_in() {
                    // Put the previous directory back: it is whole, unlike nothing at all.
                    return match std::fs::rename(&old, target) {
                        Ok(()) => Err(e),
                        Err(source) => Err(OutputDirError::Io {
                            action: "restore the previous output, kept at",
                            path: old,
                            source,
                        }),
                    };
                }
                remove_tree(&old).map_err(io_error("remove the previous output kept at", &old))
            }
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.published {
            return;
        }
        let mut list = registry();
        let _ = remove_tree(&self.tmp);
        unregister(&mut list, &self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("flexarm-outdir-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn publish_creates_refuses_and_replaces() {
        let root = scratch("cycle");
        let out = root.join("out");
        let d = OutputDir::prepare(&out, Policy::Refuse).unwrap();
        assert!(d.path().starts_with(&root) && d.path().is_dir());
        std::fs::write(d.path().join("a"), "1").unwrap();
        d.publish().unwrap();
        assert_eq!(names(&out), ["a"]);
        assert!(matches!(
            OutputDir::prepare(&out, Policy::Refuse),
            Err(OutputDirError::NotEmpty { .. })
        ));
        let d = OutputDir::prepare(&out, Policy::Replace).unwrap();
        d.write("b", "2").unwrap();
        assert_eq!(
            names(d.path()),
            ["b"],
            "written directly, no temporary file"
        );
        d.publish().unwrap();
        assert_eq!(names(&out), ["b"]);
        assert_eq!(std::fs::read_to_string(out.join("b")).unwrap(), "2");
        assert_eq!(names(&root), ["out"], "no temporary or old sibling left");
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn dropped_without_publishing_leaves_nothing() {
        let root = scratch("drop");
        let out = root.join("out");
        let d = OutputDir::prepare(&out, Policy::Refuse).unwrap();
        std::fs::write(d.path().join("a"), "1").unwrap();
        drop(d);
        assert!(names(&root).is_empty());
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn a_file_or_the_current_directory_is_refused() {
        let root = scratch("file");
        let file = root.join("f");
        std::fs::write(&file, "x").unwrap();
        assert!(matches!(
            OutputDir::prepare(&file, Policy::Replace),
            Err(OutputDirError::NotADirectory { .. })
        ));
        assert!(matches!(
            OutputDir::prepare(Path::new("."), Policy::Replace),
            Err(OutputDirError::Unusable { .. })
        ));
        assert!(matches!(
            OutputDir::prepare(Path::new("/"), Policy::Replace),
            Err(OutputDirError::Unusable { .. })
        ));
        assert_eq!(names(&root), ["f"]);
        let _ = std::fs::remove_dir_all(&root);
    }
}

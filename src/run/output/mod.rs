//! Output files that appear whole or not at all, and never over an input.
//!
//! A run names its inputs and outputs in a [`Plan`]. [`Plan::open`]
//! refuses, before anything is written, an output that is the same file as
//! an input or as another output: existing files are compared by device
//! and inode (symbolic links followed), names that do not exist yet by
//! their canonical directory and file name.
//!
//! Each output is then written to a scratch file in its destination's
//! directory: an anonymous `O_TMPFILE` file, which no kill can leave
//! behind, or where the file system has none a named one (created with
//! `O_EXCL` under an unpredictable name of fixed length, so no planted
//! symbolic link can redirect it and any name the file system accepts
//! works; see the private `scratch` module), and [`commit_all`] links and renames them into place
//! (an existing file is swapped out with `RENAME_EXCHANGE` and removed)
//! together once every one of them is complete: a failed run leaves every
//! destination as it was. An existing file that is not a regular file (a
//! character device such as `/dev/null`, a FIFO, `/dev/stdout` on a pipe)
//! is written in place instead, never replaced. A replaced file keeps its
//! permission bits; a new one gets `0666` less the umask.
//!
//! The named temporary files are removed on every error and, through a signal
//! thread started with the first of them, on SIGINT, SIGTERM, SIGHUP and
//! SIGQUIT, after which the process exits with status 128 + the signal.

use crate::scene::quote::quote_path;
use std::fs::{File, OpenOptions, Permissions};
use std::io::{self, BufWriter, Write};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

mod resolve;
mod scratch;
mod signals;
use resolve::resolve;
use scratch::Scratch;
pub use signals::interrupt_into;
use signals::{live, watch_signals, NEXT};

/// The size of each output's write buffer.
const BUFFER: usize = 1 << 16;

/// An I/O failure on an output file, naming it.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", quote_path(path))]
pub struct OutputError {
    /// The destination.
    pub path: PathBuf,
    /// The I/O error.
    #[source]
    pub source: io::Error,
}

/// Why a [`Plan`] could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// An output is the same file as an input or as another output.
    #[error("{}", alias_message(.first, .first_path, .second, .second_path))]
    Alias {
        /// The output's option (`--tga`).
        first: String,
        /// The path it was given.
        first_path: PathBuf,
        /// The other output's option, or what the input is (`the scene
        /// file`).
        second: String,
        /// The path that was given for it.
        second_path: PathBuf,
    },
    /// An output could not be created.
    #[error(transparent)]
    Output(#[from] OutputError),
}

fn alias_message(first: &str, first_path: &Path, second: &str, second_path: &Path) -> String {
    if crate::input::is_stdio(first_path) && crate::input::is_stdio(second_path) {
        format!("{first} and {second} both name standard output (`-`): at most one output may")
    } else if first_path == second_path {
        format!("{first} and {second} both name {}", quote_path(first_path))
    } else {
        format!(
            "{first} and {second} name the same file ({} and {})",
            quote_path(first_path),
            quote_path(second_path)
        )
    }
}

impl PlanError {
    /// 2 for an alias (bad command line), 1 for an I/O failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            PlanError::Alias { .. } => 2,
            PlanError::Output(_) => 1,
        }
    }
}

/// What a file name stands for, to tell whether two names are one file.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Identity {
    /// An existing file: device and inode.
    Inode(u64, u64),
    /// A name that does not exist yet: its canonical directory joined
    /// with its file name.
    Name(PathBuf),
}

/// Where an output's bytes go, as found when the plan is opened.
#[derive(Debug)]
enum Destination {
    /// An existing regular file, replaced by a rename: its real path
    /// (symbolic links followed) and permission bits.
    Replace {
        target: PathBuf,
        mode: u32,
        id: Identity,
    },
    /// A name that does not exist yet (the end of any symbolic links).
    Create { target: PathBuf },
    /// An existing file that is not a regular file, written in place.
    InPlace { id: Identity },
    /// Standard output (the name `-`), written in place.
    Stdout { id: Identity },
}

impl Destination {
    fn identity(&self) -> Identity {
        match self {
            Destination::Replace { id, .. }
            | Destination::InPlace { id }
            | Destination::Stdout { id } => id.clone(),
            Destination::Create { target } => Identity::Name(target.clone()),
        }
    }
}

/// The inputs and outputs of a run, checked against each other before
/// any output is created.
#[derive(Debug, Default, Clone)]
pub struct Plan {
    inputs: Vec<(String, PathBuf)>,
    outputs: Vec<(String, PathBuf)>,
}

impl Plan {
    /// An empty plan.
    pub fn new() -> Plan {
        Plan::default()
    }

    /// A file the run reads, described for messages (`the scene file`).
    pub fn input(&mut self, what: impl Into<String>, path: impl AsRef<Path>) -> &mut Plan {
        self.inputs.push((what.into(), path.as_ref().to_path_buf()));
        self
    }

    /// A file the run writes, by the option that names it (`--tga`).
    pub fn output(&mut self, option: impl Into<String>, path: impl AsRef<Path>) -> &mut Plan {
        self.outputs
            .push((option.into(), path.as_ref().to_path_buf()));
        self
    }

    /// Checks that no output is an input or another output, then creates
    /// every output (temporary files, or the file itself if it is not a
    /// regular file). Nothing has been written when this fails.
    pub fn open(&self) -> Result<OutputFiles, PlanError> {
        // An input that cannot be looked at cannot be overwritten either
        // (and is reported when it is read).
        let inputs: Vec<(&String, &PathBuf, Identity)> = self
            .inputs
            .iter()
            .filter_map(|(what, path)| Some((what, path, input_identity(path).ok()?)))
            .collect();
        let mut resolved: Vec<Destination> = Vec::with_capacity(self.outputs.len());
        for (option, path) in &self.outputs {
            let dest = resolve(path).map_err(|source| OutputError {
                path: path.clone(),
                source,
            })?;
            let id = dest.identity();
            if let Some((what, input, _)) = inputs.iter().find(|(_, _, i)| *i == id) {
                return Err(PlanError::Alias {
                    first: option.clone(),
                    first_path: path.clone(),
                    second: (*what).clone(),
                    second_path: (*input).clone(),
                });
            }
            if let Some(k) = resolved.iter().position(|d| d.identity() == id) {
                let (earlier, earlier_path) = &self.outputs[k];
                return Err(PlanError::Alias {
                    first: earlier.clone(),
                    first_path: earlier_path.clone(),
                    second: option.clone(),
                    second_path: path.clone(),
                });
            }
            resolved.push(dest);
        }
        let mut files = Vec::with_capacity(resolved.len());
        for ((option, path), dest) in self.outputs.iter().zip(resolved) {
            files.push((option.clone(), Some(PendingFile::open(path, dest)?)));
        }
        Ok(OutputFiles { files })
    }
}

/// What the input `path` is (`-`: standard input).
fn input_identity(path: &Path) -> io::Result<Identity> {
    if crate::input::is_stdio(path) {
        return stdout::stdin_identity();
    }
    Ok(resolve(path)?.identity())
}

/// The outputs of an opened [`Plan`], each taken by its option.
#[derive(Debug)]
pub struct OutputFiles {
    files: Vec<(String, Option<PendingFile>)>,
}

impl OutputFiles {
    /// The file for `option` (once; `None` if the plan had no such
    /// output).
    pub fn take(&mut self, option: &str) -> Option<PendingFile> {
        self.files
            .iter_mut()
            .find(|(o, _)| o == option)
            .and_then(|(_, f)| f.take())
    }
}

/// A scratch file being written, registered for the signal thread when
/// it has a name.
#[derive(Debug)]
struct Temp {
    file: BufWriter<File>,
    /// How it is held (a named one is removed when this is dropped).
    scratch: Scratch,
    /// Where it goes (the real path of the destination).
    target: PathBuf,
    /// Its number in [`LIVE`].
    id: u64,
    /// Whether it replaces an existing file (swapped in, see
    /// [`exchange`]) rather than taking a new name.
    replaces: bool,
}

#[derive(Debug)]
enum Sink {
    /// Written to a temporary file and renamed into place.
    Temp(Temp),
    /// Written to the destination itself (not a regular file).
    InPlace(BufWriter<File>),
    /// Written to standard output.
    Stdout(stdout::StdoutSink),
}

/// An output file being written.
#[derive(Debug)]
pub struct PendingFile {
    path: PathBuf,
    sink: Option<Sink>,
}

impl PendingFile {
    /// Creates the output file `path` on its own (a [`Plan`] with that
    /// one output and no input).
    pub fn create(path: &Path) -> Result<PendingFile, OutputError> {
        let dest = resolve(path).map_err(|source| OutputError {
            path: path.to_path_buf(),
            source,
        })?;
        PendingFile::open(path, dest)
    }

    fn open(path: &Path, dest: Destination) -> Result<PendingFile, OutputError> {
        let fail = |source| OutputError {
            path: path.to_path_buf(),
            source,
        };
        let sink = match dest {
            Destination::InPlace { .. } => {
                let file = OpenOptions::new().write(true).open(path).map_err(fail)?;
                Sink::InPlace(BufWriter::with_capacity(BUFFER, file))
            }
            Destination::Stdout { .. } => Sink::Stdout(stdout::StdoutSink::new(BUFFER)),
            Destination::Replace { target, mode, .. } => {
                let temp = create_temp(&target, 0o600, true).map_err(fail)?;
                if let Err(e) = temp
                    .file
                    .get_ref()
                    .set_permissions(Permissions::from_mode(mode))
                {
                    drop(temp);
                    return Err(fail(e));
                }
                Sink::Temp(temp)
            }
            Destination::Create { target } => {
                // As `File::create`: 0666, less the umask.
                Sink::Temp(create_temp(&target, 0o666, false).map_err(fail)?)
            }
        };
        Ok(PendingFile {
            path: path.to_path_buf(),
            sink: Some(sink),
        })
    }

    /// The destination path, as it was given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The error for this file.
    pub fn error(&self, source: io::Error) -> OutputError {
        OutputError {
            path: self.path.clone(),
            source,
        }
    }

    /// Writes the rest and puts the file into place (see [`commit_all`]).
    pub fn commit(self) -> Result<(), OutputError> {
        commit_all([self])
    }

    /// Writes all of `bytes` and commits.
    pub fn write_all_and_commit(mut self, bytes: &[u8]) -> Result<(), OutputError> {
        if let Err(e) = self.write_all(bytes) {
            return Err(self.error(e));
        }
        self.commit()
    }

    #[allow(
        clippy::expect_used,
        reason = "the sink is taken only by commit, which consumes self"
    )]
    fn sink(&mut self) -> &mut dyn Write {
        match self.sink.as_mut().expect("file present until commit") {
            Sink::Temp(t) => &mut t.file,
            Sink::InPlace(f) => f,
            Sink::Stdout(out) => out,
        }
    }
}

/// Creates the scratch file for `target` in its directory, a named one
/// registered in [`LIVE`] (under its lock, so that no signal comes
/// between the two).
fn create_temp(target: &Path, mode: u32, replaces: bool) -> io::Result<Temp> {
    watch_signals();
    let dir = target.parent().unwrap_or(Path::new("."));
    let mut files = live();
    let (file, scratch) = scratch::create(dir, mode)?;
    let id = NEXT.fetch_add(1, Ordering::Relaxed);
    if let Scratch::Named(temp) = &scratch {
        files.insert(id, temp.to_path_buf());
    }
    Ok(Temp {
        file: BufWriter::with_capacity(BUFFER, file),
        scratch,
        target: target.to_path_buf(),
        id,
        replaces,
    })
}

/// Completes every file of a run and only then puts them into place,
/// together: each is flushed and closed first (a file written in place
/// is complete then), and if any of that fails, no file is renamed and
/// every temporary file is removed. The renames are done holding the lock
/// the signal thread takes, so a signal during them waits for them all.
///
/// A file that replaces an existing one is swapped in with
/// `renameat2(RENAME_EXCHANGE)` and the old one removed, which costs
/// about a tenth of a `rename` over it on ext4 (see the private `exchange` module); a
/// plain `rename` where that is refused. The old file is removed under
/// the lock too, so a signal never leaves it behind.
///
/// There is no `fsync` (the original's `fclose` had none either, and it
/// costs a run of Figure 1 about 3 ms).
pub fn commit_all(files: impl IntoIterator<Item = PendingFile>) -> Result<(), OutputError> {
    let mut files: Vec<PendingFile> = files.into_iter().collect();
    let mut closed: Vec<Closed> = Vec::with_capacity(files.len());
    let mut failure = None;
    for file in files.iter_mut() {
        if let Err(e) = file.close(&mut closed) {
            failure = Some(e);
            break;
        }
    }
    // The files not reached are removed here, if there was a failure.
    drop(files);
    let mut live = live();
    for c in closed {
        live.remove(&c.id);
        if failure.is_none() {
            // On an error the temporary file is removed, as the rest are
            // removed unrenamed.
            let path = c.path.clone();
            if let Err(source) = c.put() {
                failure = Some(OutputError { path, source });
            }
        }
    }
    drop(live);
    failure.map_or(Ok(()), Err)
}

/// A complete scratch file, flushed, waiting to be put into place.
struct Closed {
    /// The destination as it was given.
    path: PathBuf,
    /// Its number in [`LIVE`].
    id: u64,
    /// The file, open until it is linked (an anonymous one is gone when
    /// this is closed unlinked).
    file: File,
    /// How it is held (a named one is removed when dropped).
    scratch: Scratch,
    /// Where it goes.
    target: PathBuf,
    /// Whether it replaces an existing file.
    replaces: bool,
}

impl Closed {
    /// Puts the file at its target: an anonymous file is linked in under
    /// the target's name when that is free, else under a temporary name
    /// first; then a file that replaces another is swapped in (see
    /// [`exchange`]) and one that does not is renamed into place.
    fn put(self) -> io::Result<()> {
        let temp = match self.scratch {
            Scratch::Named(temp) => temp,
            Scratch::Anonymous => {
                if !self.replaces {
                    match scratch::link(&self.file, &self.target) {
                        Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                        done => return done,
                    }
                }
                let dir = self.target.parent().unwrap_or(Path::new("."));
                scratch::link_named(&self.file, dir)?
            }
        };
        drop(self.file);
        if self.replaces {
            exchange::replace_with(temp, &self.target, exchange::swap_names)
        } else {
            temp.persist(&self.target).map_err(|e| e.error)
        }
    }
}

impl PendingFile {
    /// Flushes and closes the file: a temporary file joins `closed`, a
    /// file written in place is complete.
    fn close(&mut self, closed: &mut Vec<Closed>) -> Result<(), OutputError> {
        match self.sink.take() {
            Some(Sink::InPlace(mut f)) => f.flush().map_err(|e| self.error(e)),
            Some(Sink::Stdout(mut out)) => out.flush().map_err(|e| self.error(e)),
            Some(Sink::Temp(Temp {
                file,
                scratch,
                target,
                id,
                replaces,
            })) => match file.into_inner() {
                Ok(file) => {
                    // Closed once it is in place (a close error is not
                    // reported, as with `fclose`'s in the original).
                    closed.push(Closed {
                        path: self.path.clone(),
                        id,
                        file,
                        scratch,
                        target,
                        replaces,
                    });
                    Ok(())
                }
                Err(e) => {
                    let (source, w) = e.into_parts();
                    drop(w.into_parts());
                    unregister(id, scratch);
                    Err(self.error(source))
                }
            },
            None => Ok(()),
        }
    }
}

/// Removes a scratch file and forgets it.
fn unregister(id: u64, scratch: Scratch) {
    let mut files = live();
    files.remove(&id);
    drop(scratch);
}

impl Write for PendingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.sink().write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.sink().flush()
    }
}

impl Drop for PendingFile {
    /// An uncommitted file is removed (what is still buffered is dropped,
    /// not written): the destination stays as it was.
    fn drop(&mut self) {
        match self.sink.take() {
            Some(Sink::Temp(t)) => {
                drop(t.file.into_parts());
                unregister(t.id, t.scratch);
            }
            Some(Sink::InPlace(f)) => drop(f.into_parts()),
            Some(Sink::Stdout(out)) => drop(out),
            None => {}
        }
    }
}

mod exchange;
mod stdout;
pub use exchange::swap_names;
#[cfg(test)]
mod tests;

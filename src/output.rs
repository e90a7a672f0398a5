//! Output files that appear whole or not at all: each is written to a
//! temporary file beside its destination and renamed into place only when
//! the run succeeds, so a failed run never leaves a truncated file where a
//! good one was.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output file being written.
#[derive(Debug)]
pub struct PendingFile {
    path: PathBuf,
    temp: PathBuf,
    file: Option<BufWriter<File>>,
}

/// An I/O failure on an output file, naming it.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct OutputError {
    /// The destination.
    pub path: PathBuf,
    /// The I/O error.
    #[source]
    pub source: io::Error,
}

impl PendingFile {
    /// Creates the temporary file for `path` (in the same directory, so
    /// the final rename cannot cross file systems).
    pub fn create(path: &Path) -> Result<PendingFile, OutputError> {
        let fail = |source| OutputError {
            path: path.to_path_buf(),
            source,
        };
        if path.is_dir() {
            return Err(fail(io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory",
            )));
        }
        let name = path.file_name().ok_or_else(|| {
            fail(io::Error::new(
                io::ErrorKind::InvalidInput,
                "not a file name",
            ))
        })?;
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let serial = NEXT.fetch_add(1, Ordering::Relaxed);
        temp_name.push(format!(".vesaray-{}-{serial}.tmp", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let file = File::create(&temp).map_err(fail)?;
        Ok(PendingFile {
            path: path.to_path_buf(),
            temp,
            file: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The destination path.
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

    /// Flushes the file and renames it into place. The rename is what
    /// keeps a failed run from replacing a good file; there is no `fsync`
    /// (the original's `fclose` had none either, and it costs a run of
    /// Figure 1 about 3 ms). If anything fails the temporary file is
    /// removed.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let mut w = self.file.take().expect("file present until commit");
        let result = w.flush().and_then(|_| {
            drop(w);
            fs::rename(&self.temp, &self.path)
        });
        if result.is_err() {
            let _ = fs::remove_file(&self.temp);
        }
        result.map_err(|e| self.error(e))
    }

    /// Writes all of `bytes` and commits.
    pub fn write_all_and_commit(mut self, bytes: &[u8]) -> Result<(), OutputError> {
        if let Err(e) = self.write_all(bytes) {
            return Err(self.error(e));
        }
        self.commit()
    }
}

impl Write for PendingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file
            .as_mut()
            .expect("file present until commit")
            .write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.file
            .as_mut()
            .expect("file present until commit")
            .flush()
    }
}

impl Drop for PendingFile {
    /// An uncommitted file is removed: the destination stays as it was.
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = fs::remove_file(&self.temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("vesaray-output-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn dropped_file_leaves_destination_untouched() {
        let dir = scratch("drop");
        let dest = dir.join("a.bin");
        fs::write(&dest, b"good").unwrap();
        {
            let mut p = PendingFile::create(&dest).unwrap();
            p.write_all(b"half").unwrap();
        }
        assert_eq!(fs::read(&dest).unwrap(), b"good");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn committed_file_replaces_destination() {
        let dir = scratch("commit");
        let dest = dir.join("a.bin");
        fs::write(&dest, b"old").unwrap();
        PendingFile::create(&dest)
            .unwrap()
            .write_all_and_commit(b"new")
            .unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"new");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn missing_directory_is_an_error() {
        let e = PendingFile::create(Path::new("/nonexistent-dir-vesaray/x.tga")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent-dir-vesaray/x.tga"));
    }
}

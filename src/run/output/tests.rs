use super::*;
use std::fs;
use std::os::unix::fs::symlink;
use std::os::unix::fs::MetadataExt;
use std::sync::atomic::AtomicU64;
use tempfile::TempPath;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vesaray-output-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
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

/// A failure of the second file (ENOSPC from /dev/full, written in
/// place, when it is flushed) leaves the first destination as it was
/// and no temporary file.
#[test]
fn a_failing_file_keeps_the_whole_set_out() {
    let dir = scratch("set");
    let first = dir.join("first.bin");
    let third = dir.join("third.bin");
    fs::write(&first, b"old").unwrap();
    let mut plan = Plan::new();
    plan.output("--a", &first)
        .output("--b", "/dev/full")
        .output("--c", &third);
    let mut files = plan.open().unwrap();
    let mut a = files.take("--a").unwrap();
    let mut b = files.take("--b").unwrap();
    let mut c = files.take("--c").unwrap();
    a.write_all(b"new").unwrap();
    b.write_all(b"buffered, fails on flush").unwrap();
    c.write_all(b"third").unwrap();
    let e = commit_all([a, b, c]).unwrap_err();
    assert_eq!(e.path, Path::new("/dev/full"));
    assert_eq!(e.source.raw_os_error(), Some(28), "{e}");
    assert_eq!(fs::read(&first).unwrap(), b"old");
    assert_eq!(names(&dir), ["first.bin"]);
    let real = fs::canonicalize(&dir).unwrap();
    assert!(!live().values().any(|p| p.starts_with(&real)));
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_whole_set_is_committed() {
    let dir = scratch("whole");
    let mut plan = Plan::new();
    plan.output("--a", dir.join("a"))
        .output("--b", dir.join("b"));
    let mut files = plan.open().unwrap();
    let (mut a, mut b) = (files.take("--a").unwrap(), files.take("--b").unwrap());
    assert!(files.take("--a").is_none());
    a.write_all(b"A").unwrap();
    b.write_all(b"B").unwrap();
    // Anonymous (O_TMPFILE) scratch files: nothing in the directory yet.
    assert_eq!(names(&dir).len(), 0, "two files without a name");
    commit_all([a, b]).unwrap();
    assert_eq!(names(&dir), ["a", "b"]);
    assert_eq!(fs::read(dir.join("b")).unwrap(), b"B");
    fs::remove_dir_all(dir).unwrap();
}

/// Symbolic links planted at every name the old scheme would have
/// used (`.NAME.vesaray-PID-N.tmp`) redirect nothing.
#[test]
fn planted_symlinks_redirect_nothing() {
    let dir = scratch("planted");
    let victim = dir.join("victim");
    fs::write(&victim, b"precious").unwrap();
    let dest = dir.join("out.bin");
    for n in 0..256 {
        let name = format!(".out.bin.vesaray-{}-{n}.tmp", std::process::id());
        symlink(&victim, dir.join(name)).unwrap();
    }
    PendingFile::create(&dest)
        .unwrap()
        .write_all_and_commit(b"output")
        .unwrap();
    assert_eq!(fs::read(&victim).unwrap(), b"precious");
    assert_eq!(fs::read(&dest).unwrap(), b"output");
    assert!(!fs::symlink_metadata(&dest)
        .unwrap()
        .file_type()
        .is_symlink());
    fs::remove_dir_all(dir).unwrap();
}

/// The temporary name does not grow with the output's: a 255-byte
/// name works.
#[test]
fn longest_names_work() {
    let dir = scratch("long");
    let dest = dir.join("n".repeat(251) + ".tga");
    PendingFile::create(&dest)
        .unwrap()
        .write_all_and_commit(b"x")
        .unwrap();
    assert_eq!(fs::read(&dest).unwrap(), b"x");
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn aliases_are_found_by_file_not_by_string() {
    let dir = scratch("alias");
    fs::create_dir(dir.join("sub")).unwrap();
    let scene = dir.join("s.toml");
    fs::write(&scene, b"scene").unwrap();
    fs::hard_link(&scene, dir.join("hard.toml")).unwrap();
    symlink(&scene, dir.join("soft.toml")).unwrap();
    symlink("new.tga", dir.join("dangling.tga")).unwrap();
    let alias = |outputs: &[&str]| {
        let mut plan = Plan::new();
        plan.input("the scene file", &scene);
        for (k, o) in outputs.iter().enumerate() {
            plan.output(format!("--o{k}"), dir.join(o));
        }
        match plan.open() {
            Err(PlanError::Alias { first, second, .. }) => Some(format!("{first} {second}")),
            Err(e) => panic!("{e}"),
            Ok(_) => None,
        }
    };
    assert_eq!(alias(&["s.toml"]).unwrap(), "--o0 the scene file");
    assert_eq!(alias(&["hard.toml"]).unwrap(), "--o0 the scene file");
    assert_eq!(alias(&["soft.toml"]).unwrap(), "--o0 the scene file");
    assert_eq!(alias(&["sub/../s.toml"]).unwrap(), "--o0 the scene file");
    assert_eq!(alias(&["new.tga", "sub/../new.tga"]).unwrap(), "--o0 --o1");
    assert_eq!(alias(&["x.tga", "./x.tga"]).unwrap(), "--o0 --o1");
    assert_eq!(alias(&["dangling.tga", "new.tga"]).unwrap(), "--o0 --o1");
    assert_eq!(alias(&["a.tga", "sub/a.tga"]), None);
    assert_eq!(
        names(&dir),
        ["dangling.tga", "hard.toml", "s.toml", "soft.toml", "sub"]
    );
    assert_eq!(fs::read(&scene).unwrap(), b"scene");
    fs::remove_dir_all(dir).unwrap();
}

/// Writing through a symbolic link replaces the file it points to, not
/// the link; a dangling link's target is created.
#[test]
fn symlinks_are_followed() {
    let dir = scratch("follow");
    fs::write(dir.join("real"), b"old").unwrap();
    symlink("real", dir.join("link")).unwrap();
    symlink("made", dir.join("dangling")).unwrap();
    for (name, bytes) in [("link", b"new"), ("dangling", b"abc")] {
        PendingFile::create(&dir.join(name))
            .unwrap()
            .write_all_and_commit(bytes)
            .unwrap();
    }
    assert_eq!(fs::read(dir.join("real")).unwrap(), b"new");
    assert_eq!(fs::read(dir.join("made")).unwrap(), b"abc");
    for link in ["link", "dangling"] {
        assert!(fs::symlink_metadata(dir.join(link))
            .unwrap()
            .file_type()
            .is_symlink());
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn replaced_files_keep_their_permission_bits() {
    let dir = scratch("mode");
    let dest = dir.join("secret.bin");
    fs::write(&dest, b"old").unwrap();
    fs::set_permissions(&dest, Permissions::from_mode(0o640)).unwrap();
    let mut p = PendingFile::create(&dest).unwrap();
    p.write_all(b"new").unwrap();
    p.commit().unwrap();
    let mode = fs::metadata(&dest).unwrap().permissions().mode() & 0o7777;
    assert_eq!(mode, 0o640);
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn devices_are_written_in_place() {
    let before = fs::metadata("/dev/null").unwrap();
    let mut p = PendingFile::create(Path::new("/dev/null")).unwrap();
    p.write_all(&[0; 100_000]).unwrap();
    p.commit().unwrap();
    let after = fs::metadata("/dev/null").unwrap();
    assert_eq!((before.dev(), before.ino()), (after.dev(), after.ino()));
    assert!(std::os::unix::fs::FileTypeExt::is_char_device(
        &after.file_type()
    ));
}

#[test]
fn a_directory_is_an_error() {
    let dir = scratch("isdir");
    let e = PendingFile::create(&dir).unwrap_err();
    assert_eq!(e.source.kind(), io::ErrorKind::IsADirectory);
    fs::remove_dir_all(dir).unwrap();
}

/// `swap_names` swaps two files (this is what a replacing commit uses
/// where the file system has it: tmpfs and ext4 do).
#[test]
fn swap_names_swaps_two_files() {
    let dir = scratch("swap");
    let (a, b) = (dir.join("a"), dir.join("b"));
    fs::write(&a, b"first").unwrap();
    fs::write(&b, b"second").unwrap();
    exchange::swap_names(&a, &b).unwrap();
    assert_eq!(fs::read(&a).unwrap(), b"second");
    assert_eq!(fs::read(&b).unwrap(), b"first");
    // A missing file is refused, and nothing changes.
    assert!(exchange::swap_names(&dir.join("none"), &a).is_err());
    assert_eq!(fs::read(&a).unwrap(), b"second");
    fs::remove_dir_all(dir).unwrap();
}

/// A temporary file and its destination, both complete.
fn temp_over_old(dir: &Path) -> (TempPath, PathBuf, PathBuf) {
    let dest = dir.join("dest.bin");
    fs::write(&dest, b"old").unwrap();
    // A second name of the old file: it must keep the old bytes.
    let link = dir.join("link.bin");
    fs::hard_link(&dest, &link).unwrap();
    let temp = tempfile::Builder::new()
        .prefix(".vesaray-")
        .tempfile_in(dir)
        .unwrap()
        .into_temp_path();
    fs::write(&temp, b"new").unwrap();
    (temp, dest, link)
}

/// The swap path: the destination has the new bytes, the old file is
/// gone from the directory (its other name keeps the old bytes), no
/// temporary file is left.
#[test]
fn a_replacing_commit_swaps_then_removes_the_old_file() {
    let dir = scratch("swap-commit");
    let (temp, dest, link) = temp_over_old(&dir);
    fn swap_counted(a: &Path, b: &Path) -> io::Result<()> {
        SWAPS.fetch_add(1, Ordering::Relaxed);
        exchange::swap_names(a, b)
    }
    static SWAPS: AtomicU64 = AtomicU64::new(0);
    exchange::replace_with(temp, &dest, swap_counted).unwrap();
    assert_eq!(SWAPS.load(Ordering::Relaxed), 1);
    assert_eq!(fs::read(&dest).unwrap(), b"new");
    assert_eq!(fs::read(&link).unwrap(), b"old");
    assert_eq!(fs::metadata(&link).unwrap().nlink(), 1);
    assert_eq!(names(&dir), ["dest.bin", "link.bin"]);
    fs::remove_dir_all(dir).unwrap();
}

/// The fallback path: where the file system refuses the swap (EINVAL,
/// ENOSYS), the file is renamed over the destination instead.
#[test]
fn a_refused_swap_falls_back_to_rename() {
    for errno in [libc::EINVAL, libc::ENOSYS] {
        let dir = scratch(&format!("refused-{errno}"));
        let (temp, dest, link) = temp_over_old(&dir);
        exchange::replace_with(temp, &dest, |_, _| Err(io::Error::from_raw_os_error(errno)))
            .unwrap();
        assert_eq!(fs::read(&dest).unwrap(), b"new");
        assert_eq!(fs::read(&link).unwrap(), b"old");
        assert_eq!(names(&dir), ["dest.bin", "link.bin"]);
        fs::remove_dir_all(dir).unwrap();
    }
}

/// A destination removed while the run wrote its file: the swap fails
/// (ENOENT) and the rename puts the file there all the same, as before.
#[test]
fn a_vanished_destination_is_created_by_the_fallback() {
    let dir = scratch("vanished");
    let dest = dir.join("a.bin");
    fs::write(&dest, b"old").unwrap();
    let mut p = PendingFile::create(&dest).unwrap();
    p.write_all(b"new").unwrap();
    fs::remove_file(&dest).unwrap();
    p.commit().unwrap();
    assert_eq!(fs::read(&dest).unwrap(), b"new");
    assert_eq!(names(&dir), ["a.bin"]);
    fs::remove_dir_all(dir).unwrap();
}

//! `vesaray completions` and `vesaray man`, tried as a user meets them:
//! the generated bash and zsh scripts are loaded into the shells and asked
//! to complete option values (modes, moments, speeds, scales,
//! precisions), and every man page is formatted by `man -l` at 80
//! columns with groff's warnings on. The shells, bash-completion, man-db
//! and groff are installed by .ci/run; a missing one fails the test.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory for one test, under Cargo's scratch directory.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("completions-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn vesaray(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_vesaray"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn run(program: &str, args: &[&str]) -> Output {
    Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{program} is needed (.ci/run installs it): {e}"))
}

/// The command lines asked about (the last word is being completed) and
/// matches the shell must offer.
const CASES: &[(&[&str], &[&str])] = &[
    (
        &["render", "--mode", ""],
        &["0x100", "0x101", "0x103", "0x105", "0x107"],
    ),
    (
        &["testcard", "--mode", ""],
        &[
            "0x100", "0x101", "0x102", "0x103", "0x104", "0x105", "0x106", "0x107",
        ],
    ),
    (
        &["replay", "x.rec", "--at", ""],
        &["picture", "palette", "row:", "call:"],
    ),
    (
        &["play", "--speed", ""],
        &["instant", "486dx33", "486sx25", "20x"],
    ),
    (
        &["replay", "x.rec", "--speed", "48"],
        &["486dx33", "486sx25"],
    ),
    (&["play", "--scale", ""], &["fit", "1", "2"]),
    (&["render", "--precision", ""], &["f32", "f64", "robust"]),
];

/// What bash's completion of `words` offers, with the generated script
/// loaded after bash-completion.
fn bash_completes(script: &Path, words: &[&str]) -> Vec<String> {
    let quoted: Vec<String> = words.iter().map(|w| format!("'{w}'")).collect();
    let program = format!(
        "source /usr/share/bash-completion/bash_completion || exit 3\n\
         source '{}'\n\
         COMP_WORDS=(vesaray {})\n\
         COMP_CWORD=$(( ${{#COMP_WORDS[@]}} - 1 ))\n\
         COMP_LINE=\"${{COMP_WORDS[*]}}\"; COMP_POINT=${{#COMP_LINE}}\n\
         _vesaray vesaray \"${{COMP_WORDS[COMP_CWORD]}}\" \"${{COMP_WORDS[COMP_CWORD-1]}}\"\n\
         printf '%s\\n' \"${{COMPREPLY[@]}}\"\n",
        script.display(),
        quoted.join(" ")
    );
    let o = run("bash", &["-c", &program]);
    assert!(
        o.status.success(),
        "bash: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

/// What zsh's completion system offers for `words` typed after
/// `vesaray ` and a Tab, in an interactive zsh on a pseudo-terminal
/// (zsh/zpty), with the generated `_vesaray` on its fpath: every match
/// that reaches `compadd` is printed between `<<` and `>>`.
fn zsh_completes(dir: &Path, words: &[&str]) -> Vec<String> {
    let line = format!("vesaray {}", words.join(" "));
    let driver = format!(
        "zmodload zsh/zpty\n\
         zpty z zsh -f -i\n\
         zpty -w z 'PS1=\"\"; fpath=({} $fpath); autoload -Uz compinit; compinit -u -D'\n\
         zpty -w z 'compadd() {{ builtin compadd -O __hits \"$@\"; print -rl -- \"<<${{^__hits[@]}}>>\"; builtin compadd \"$@\"; }}'\n\
         zpty -w z 'bindkey \"^I\" complete-word'\n\
         zpty -w z $'{line}\\t'\n\
         sleep 1\n\
         zpty -w z $'\\C-u exit'\n\
         sleep 0.5\n\
         while zpty -rt z out; do print -rn -- \"$out\"; done\n",
        dir.display()
    );
    let o = run("zsh", &["-f", "-c", &driver]);
    let text = String::from_utf8_lossy(&o.stdout).replace('\r', "");
    let mut hits: Vec<String> = text
        .split("<<")
        .skip(1)
        .filter_map(|s| s.split_once(">>").map(|(hit, _)| hit.to_string()))
        .filter(|h| !h.contains("__hits"))
        .collect();
    hits.sort();
    hits.dedup();
    hits
}

#[test]
fn bash_completes_option_values() {
    let dir = scratch("bash");
    let script = dir.join("vesaray.bash");
    fs::write(&script, vesaray(&["completions", "bash"]).stdout).unwrap();
    for (words, want) in CASES {
        let got = bash_completes(&script, words);
        for w in *want {
            assert!(got.iter().any(|g| g == w), "{words:?}: {w} not in {got:?}");
        }
        assert!(
            !got.iter().any(|g| g.ends_with(".rs") || g == "Cargo.toml"),
            "{words:?}: files {got:?}"
        );
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn zsh_completes_option_values() {
    let dir = scratch("zsh");
    fs::write(
        dir.join("_vesaray"),
        vesaray(&["completions", "zsh"]).stdout,
    )
    .unwrap();
    for (words, want) in CASES {
        let got = zsh_completes(&dir, words);
        for w in *want {
            assert!(got.iter().any(|g| g == w), "{words:?}: {w} not in {got:?}");
        }
    }
    fs::remove_dir_all(dir).unwrap();
}

#[test]
fn man_pages_for_every_command_format_without_warnings() {
    let dir = scratch("man");
    vesaray(&["man", "--dir", dir.to_str().unwrap()]);
    let help = String::from_utf8_lossy(&vesaray(&["--help"]).stdout).into_owned();
    let commands: Vec<&str> = help
        .split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(
        commands.contains(&"render") && commands.len() >= 12,
        "{commands:?}"
    );
    let mut want: Vec<String> = commands.iter().map(|c| format!("vesaray-{c}.1")).collect();
    want.push("vesaray.1".into());
    want.sort();
    let mut got: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    got.sort();
    assert_eq!(got, want);
    for page in &got {
        let path = dir.join(page);
        let o = Command::new("man")
            .args(["--warnings", "-l"])
            .arg(&path)
            .env("MANWIDTH", "80")
            .env("LC_ALL", "C.UTF-8")
            .output()
            .expect("man (man-db) is needed: .ci/run installs it");
        assert!(o.status.success(), "{page}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.trim().is_empty(), "{page}: warnings:\n{err}");
        let text = String::from_utf8_lossy(&o.stdout);
        for section in [
            "NAME",
            "SYNOPSIS",
            "DESCRIPTION",
            "OPTIONS",
            "EXIT STATUS",
            "ENVIRONMENT",
            "FILES",
            "SEE ALSO",
        ] {
            assert!(text.lines().any(|l| l == section), "{page}: no {section}");
        }
        assert!(
            text.lines().all(|l| l.chars().count() <= 80),
            "{page}: a line over 80"
        );
        assert!(text.lines().any(|l| l == "EXAMPLES"), "{page}: no EXAMPLES");
    }
    let render = fs::read_to_string(dir.join("vesaray-render.1")).unwrap();
    assert!(
        render.contains("[\\-\\-mode MODE]"),
        "the synopsis names arguments"
    );
    fs::remove_dir_all(dir).unwrap();
}

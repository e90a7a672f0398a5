//! `vesaray man`: the manual pages, roff by clap_mangen, with the
//! sections a Unix user looks for that clap does not make: a synopsis
//! that names every option's argument, EXIT STATUS, ENVIRONMENT, FILES,
//! EXAMPLES and SEE ALSO. `vesaray man --dir DIR` writes `vesaray.1` and
//! one page per command (`vesaray-render.1`, ...), so the pages that SEE
//! ALSO names can all be installed.

use std::io::Write;
use std::path::PathBuf;

use clap::{ArgAction, Args, Command};
use clap_mangen::roff::{bold, italic, roman, Roff};

use super::args::Failure;
use super::stdout::print;
use vesaray::run::output::{commit_all, Plan};

#[derive(Args, Debug)]
pub struct ManArgs {
    /// The page of this command (e.g. `render`) instead of the page of
    /// `vesaray`.
    #[arg(value_name = "COMMAND", conflicts_with = "dir")]
    command: Option<String>,
    /// Write every page into DIR (`vesaray.1`, `vesaray-render.1`, ...)
    /// instead of one page on standard output.
    #[arg(long, value_name = "DIR", value_hint = clap::ValueHint::DirPath)]
    dir: Option<PathBuf>,
}

/// Runs `vesaray man`.
pub fn man(args: &ManArgs, mut cli: Command) -> Result<(), Failure> {
    cli.build();
    let commands = commands(&cli);
    if let Some(dir) = &args.dir {
        let mut pages = vec![("vesaray.1".to_string(), page(&cli, &cli)?)];
        for c in &commands {
            pages.push((format!("vesaray-{}.1", c.get_name()), page(c, &cli)?));
        }
        let mut plan = Plan::new();
        for (name, _) in &pages {
            plan.output(name.clone(), dir.join(name));
        }
        let mut files = plan.open()?;
        let mut pending = Vec::new();
        for (name, roff) in &pages {
            let Some(mut file) = files.take(name) else {
                return Err(Failure::io(format!("{name}: the page was not planned")));
            };
            file.write_all(roff)
                .map_err(|e| Failure::io(file.error(e)))?;
            pending.push(file);
        }
        return commit_all(pending).map_err(Failure::io);
    }
    let roff = match &args.command {
        None => page(&cli, &cli)?,
        Some(name) => {
            let found = commands.iter().find(|c| c.get_name() == name);
            let c = found.ok_or_else(|| {
                let names: Vec<&str> = commands.iter().map(|c| c.get_name()).collect();
                Failure::usage(format!(
                    "no command `{}`; the commands are {}",
                    vesaray::scene::quote::quote(name),
                    names.join(", ")
                ))
            })?;
            page(c, &cli)?
        }
    };
    print(&String::from_utf8_lossy(&roff))
}

/// The commands with a page: all but hidden ones and clap's `help`.
fn commands(top: &Command) -> Vec<&Command> {
    top.get_subcommands()
        .filter(|c| !c.is_hide_set() && c.get_name() != "help")
        .collect()
}

/// The page of `cmd` (`top` itself or one of its commands).
fn page(cmd: &Command, top: &Command) -> Result<Vec<u8>, Failure> {
    let is_top = cmd.get_name() == top.get_name();
    let name = if is_top {
        "vesaray".to_string()
    } else {
        format!("vesaray {}", cmd.get_name())
    };
    let man = clap_mangen::Man::new(
        cmd.clone()
            .override_usage(synopsis(cmd, &name))
            .version(env!("CARGO_PKG_VERSION"))
            .display_name(name.replace(' ', "-")),
    );
    let mut out = Vec::new();
    let io = |e: std::io::Error| Failure::io(e.to_string());
    man.render_title(&mut out).map_err(io)?;
    man.render_name_section(&mut out).map_err(io)?;
    man.render_synopsis_section(&mut out).map_err(io)?;
    man.render_description_section(&mut out).map_err(io)?;
    if cmd.get_arguments().any(|a| !a.is_hide_set()) {
        man.render_options_section(&mut out).map_err(io)?;
    }
    if is_top {
        man.render_subcommands_section(&mut out).map_err(io)?;
    }
    let mut roff = Roff::new();
    exit_status(&mut roff);
    environment(&mut roff);
    files(&mut roff);
    examples(&mut roff, cmd.get_name(), is_top);
    see_also(&mut roff, top, cmd.get_name(), is_top);
    roff.to_writer(&mut out).map_err(io)?;
    man.render_version_section(&mut out).map_err(io)?;
    Ok(out)
}

/// `vesaray render [--tga FILE] ... [SCENE]`: every option with its
/// argument's name, then the positional arguments.
fn synopsis(cmd: &Command, name: &str) -> String {
    let mut words = vec![name.to_string()];
    for arg in cmd.get_arguments().filter(|a| !a.is_hide_set()) {
        let Some(long) = arg.get_long() else { continue };
        if matches!(long, "help" | "version") {
            continue;
        }
        let takes_value = !matches!(
            arg.get_action(),
            ArgAction::SetTrue
                | ArgAction::SetFalse
                | ArgAction::Count
                | ArgAction::Help
                | ArgAction::HelpShort
                | ArgAction::HelpLong
                | ArgAction::Version
        );
        let value = arg
            .get_value_names()
            .map(|v| v.join(" "))
            .unwrap_or_else(|| arg.get_id().as_str().to_uppercase());
        let word = if takes_value {
            format!("--{long} {value}")
        } else {
            format!("--{long}")
        };
        if arg.is_required_set() {
            words.push(word);
        } else {
            words.push(format!("[{word}]"));
        }
    }
    for arg in cmd.get_positionals().filter(|a| !a.is_hide_set()) {
        let value = arg
            .get_value_names()
            .map(|v| v.join(" "))
            .unwrap_or_else(|| arg.get_id().as_str().to_uppercase());
        let many = matches!(arg.get_action(), ArgAction::Append);
        let dots = if many { "..." } else { "" };
        if arg.is_required_set() {
            words.push(format!("{value}{dots}"));
        } else {
            words.push(format!("[{value}]{dots}"));
        }
    }
    if cmd.has_subcommands() {
        words.push("[COMMAND]".into());
    }
    words.join(" ")
}

/// A tagged paragraph: `tag` in bold, then `text`.
fn item(roff: &mut Roff, tag: &str, text: &str) {
    roff.control("TP", []).text([bold(tag)]).text([roman(text)]);
}

fn exit_status(roff: &mut Roff) {
    roff.control("SH", ["EXIT STATUS"]);
    item(
        roff,
        "0",
        "Success; also when standard output was closed by its reader.",
    );
    item(
        roff,
        "1",
        "An input or output failed: a file could not be read or written, a full disk, \
         binary data refused on a terminal, or (bios-script --compare) a difference no row \
         of the conformance table allows.",
    );
    item(
        roff,
        "2",
        "Bad input: a usage error (an unknown option, a wrong number of arguments, a \
         malformed value), a scene file with an error (its line and column are named), or \
         an output that is an input or another output.",
    );
    item(
        roff,
        "128+n",
        "Ended by signal n (SIGINT, SIGTERM, SIGHUP, SIGQUIT); no output file is left \
         half-written.",
    );
}

fn environment(roff: &mut Roff) {
    roff.control("SH", ["ENVIRONMENT"]);
    item(
        roff,
        "VESARAY_ISA",
        "The fast path's vector instructions: avx2, avx512 (where the CPU has them) or \
         portable (none); the bytes are the same. Unset: AVX2 if the CPU has it.",
    );
    item(
        roff,
        "VESARAY_FUZZ_SEED, VESARAY_FUZZ_SCALE",
        "The seed and a factor on the number of cases of the fuzz tests (cargo test \
         --test fuzz); not read by the program itself.",
    );
    item(
        roff,
        "DISPLAY",
        "The X display of play and replay's window. Without one, play and replay say \
         which command writes files instead.",
    );
}

fn files(roff: &mut Roff) {
    roff.control("SH", ["FILES"]);
    roff.text([
        roman("A file name "),
        bold("-"),
        roman(" is standard input for an input and standard output for an output (at most one output; "),
        roman("messages then go to standard error). "),
        roman("Each output file appears whole or not at all, and never over an input. "),
        roman("vesaray with no command writes "),
        italic("ray1.tga"),
        roman(" in the current directory when there is no display; play's S key saves "),
        italic("vesaray-screen-N.png"),
        roman(" there."),
    ]);
}

/// The examples of one command (the top page: of the common ones).
fn examples(roff: &mut Roff, name: &str, is_top: bool) {
    let list: &[(&str, &str)] = match name {
        _ if is_top => &[
            (
                "vesaray",
                "Figure 1 in a window, or ray1.tga without a display.",
            ),
            ("vesaray render --tga ray1.tga", "Figure 1 to a TGA file."),
            (
                "vesaray render --tga - | cmp - ray1.tga",
                "The TGA on standard output.",
            ),
            (
                "vesaray man --dir ~/.local/share/man/man1",
                "Install these pages.",
            ),
        ],
        "render" => &[
            (
                "vesaray render --tga ray1.tga",
                "Figure 1, as RAY writes it.",
            ),
            (
                "vesaray render scene.toml --mode 103h --png out.png",
                "A scene in 800x600, as PNG.",
            ),
            (
                "vesaray render - --tga - < scene.toml > out.tga",
                "Standard input and output.",
            ),
            (
                "vesaray render --gif run.gif --speed 486dx33",
                "The run as an animated GIF.",
            ),
        ],
        "play" => &[
            ("vesaray play", "Figure 1 at the pace of a 486DX-33."),
            (
                "vesaray play --speed instant --record fig1.rec",
                "Record a run.",
            ),
        ],
        "replay" => &[
            ("vesaray replay fig1.rec", "Play a recording in the window."),
            (
                "vesaray replay fig1.rec --screen-png p.png --at picture",
                "The finished picture.",
            ),
            (
                "vesaray replay - --log < fig1.rec",
                "The call log of a recording on standard input.",
            ),
        ],
        "modes" => &[("vesaray modes", "The mode table.")],
        "testcard" => &[(
            "vesaray testcard --mode 102h --screen-png card.png",
            "A 16-colour card.",
        )],
        "inspect" => &[(
            "vesaray inspect 320 240",
            "The story of the pixel at the centre.",
        )],
        "palette" => &[(
            "vesaray palette --spreads 0,7 --sheet sheet.png",
            "A smaller sweep.",
        )],
        "bench" => &[(
            "vesaray bench --quick --plot bench.png",
            "A quick run with its plot.",
        )],
        "bios-script" => &[
            (
                "vesaray bios-script probe.bin --text",
                "Each op with its result.",
            ),
            (
                "vesaray bios-script probe.bin --compare probe.dosbox.bin",
                "Against DOSBox.",
            ),
        ],
        "estimate" => &[("vesaray estimate scene.toml", "The 486 times of a scene.")],
        "completions" => &[(
            "vesaray completions bash > vesaray.bash",
            "The bash script.",
        )],
        "man" => &[("vesaray man render | man -l -", "Read one page.")],
        _ => &[],
    };
    if list.is_empty() {
        return;
    }
    roff.control("SH", ["EXAMPLES"]);
    for (command, what) in list {
        item(roff, command, what);
    }
}

fn see_also(roff: &mut Roff, top: &Command, name: &str, is_top: bool) {
    roff.control("SH", ["SEE ALSO"]);
    let mut refs: Vec<String> = Vec::new();
    if !is_top {
        refs.push("vesaray(1)".into());
    }
    for c in commands(top) {
        if c.get_name() != name || is_top {
            refs.push(format!("vesaray-{}(1)", c.get_name()));
        }
    }
    roff.text([roman(refs.join(", "))]);
}

//! `vesaray completions SHELL`: the shell completion script of the
//! command line (clap_complete), written to standard output. Options
//! complete their values (modes, speeds, scales, moments, precisions)
//! from the lists their parsers name (`cli::hints`).

use clap::Args;
use clap_complete::Shell;

use super::args::Failure;
use super::stdout::print;

#[derive(Args, Debug)]
pub struct CompletionsArgs {
    /// The shell: bash, zsh, fish (or elvish, powershell).
    #[arg(value_name = "SHELL")]
    shell: Shell,
}

/// Runs `vesaray completions`: the script for `args.shell` of `cli`.
pub fn completions(args: &CompletionsArgs, mut cli: clap::Command) -> Result<(), Failure> {
    let name = cli.get_name().to_string();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cli, name, &mut script);
    let mut script = String::from_utf8_lossy(&script).into_owned();
    if args.shell == Shell::Zsh {
        script = zsh_value_colons(&script);
    }
    print(&script)
}

/// clap_complete's zsh script quotes a `:` in a value of a `((value:
/// description))` list once, for `_arguments`' spec, but the list needs
/// it quoted again: zsh would offer `row` for `row:`. The values of
/// [`super::hints::MOMENTS`] that hold one are quoted twice here.
fn zsh_value_colons(script: &str) -> String {
    let mut script = script.to_string();
    for (value, _) in super::hints::MOMENTS
        .iter()
        .filter(|(v, _)| v.contains(':'))
    {
        let once = format!("\n{}\\:\"", value.replace(':', "\\:"));
        let twice = format!("\n{}\\:\"", value.replace(':', "\\\\\\:"));
        script = script.replace(&once, &twice);
    }
    script
}

//! `vesaray completions SHELL` and `vesaray man [COMMAND]`: the shell
//! completion script (clap_complete) and the man page (clap_mangen) of
//! the command line, written to standard output.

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

#[derive(Args, Debug)]
pub struct ManArgs {
    /// The page of this command (e.g. `render`) instead of the page of
    /// `vesaray`.
    #[arg(value_name = "COMMAND")]
    command: Option<String>,
}

/// Runs `vesaray completions`: the script for `args.shell` of `cli`.
pub fn completions(args: &CompletionsArgs, mut cli: clap::Command) -> Result<(), Failure> {
    let name = cli.get_name().to_string();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cli, name, &mut script);
    print(&String::from_utf8_lossy(&script))
}

/// Runs `vesaray man`: the roff page of `cli`, or of one of its commands.
pub fn man(args: &ManArgs, cli: clap::Command) -> Result<(), Failure> {
    let mut cli = cli;
    cli.build();
    let page = match &args.command {
        None => cli,
        Some(name) => {
            let names: Vec<String> = cli
                .get_subcommands()
                .map(|c| c.get_name().to_string())
                .collect();
            let found = cli.find_subcommand(name).cloned();
            found.ok_or_else(|| {
                Failure::input(format!(
                    "no command `{}`; the commands are {}",
                    vesaray::scene::quote::quote(name),
                    names.join(", ")
                ))
            })?
        }
    };
    let mut roff = Vec::new();
    clap_mangen::Man::new(page)
        .render(&mut roff)
        .map_err(Failure::io)?;
    print(&String::from_utf8_lossy(&roff))
}

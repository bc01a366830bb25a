//! `envquad`: quadrature rules for lighting with HDR environment maps.
//!
//! One binary, one subcommand per job; each subcommand lives in its own `cmd_*.rs` file
//! with its arguments. Errors, argument parse errors included, are printed as one line,
//! `envquad: <file>: <problem>`, and the exit status says what kind of failure it was (see `envquad::Error::exit_code`).

mod build_batch;
mod build_budget;
mod bench_quality;
mod bench_realtime;
mod cmd_bench;
mod cmd_build;
mod cmd_compare;
mod cmd_convert;
mod cmd_demo;
mod cmd_embed;
mod cmd_eval;
mod cmd_export;
mod cmd_info;
mod cmd_render;
mod cmd_show;
mod cmd_view;
mod common;
mod figure6;
mod stdio;

use clap::error::{ContextKind, ErrorKind};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Quadrature rules for lighting with HDR environment maps (Kollig & Keller 2002).
#[derive(Parser)]
#[command(name = "envquad", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Build rules on the embedded map (or --env MAP), render the comparison with Spot (or --mesh FILE), and say where everything is.
    Demo(cmd_demo::DemoArgs),
    /// Print a map's resolution, projection, luminance statistics and total ∫ L dω.
    Info(cmd_info::InfoArgs),
    /// Convert a map to another projection and/or resolution (energy preserving).
    Convert(cmd_convert::ConvertArgs),
    /// Build a quadrature rule (directional lights) for a map.
    Build(cmd_build::BuildArgs),
    /// Measure a rule against its map: ΣB, max weight, decentration, irradiance error.
    Eval(cmd_eval::EvalArgs),
    /// Draw a rule's directions (and optionally its Voronoi cells) over the tone-mapped map.
    Show(cmd_show::ShowArgs),
    /// Render a scene lit by a map, with quadrature rules or Monte Carlo.
    Render(cmd_render::RenderArgs),
    /// Measure rule construction speed and memory; prints a table.
    Bench(cmd_bench::BenchArgs),
    /// Compare envquad's rules with median cut and variance minimization: tables and plots (Figures 3, 5, 6).
    Compare(cmd_compare::CompareArgs),
    /// Export a rule as lights for Mitsuba 3, pbrt-v4, Blender, USD, glTF, three.js or CSV.
    Export(cmd_export::ExportArgs),
    /// Copy a map to a float EXR that carries a rule in its header (attribute envquadRule).
    Embed(cmd_embed::EmbedArgs),
    /// Write a static page (three.js, no server needed) showing the map, its lights and a mesh lit by K shadowed lights plus the residual.
    View(cmd_view::ViewArgs),
}

fn main() {
    restore_sigpipe();
    let cli = match command().try_get_matches().and_then(|m| Cli::from_arg_matches(&m)) {
        Ok(cli) => cli,
        Err(e) => exit_on_parse_error(e),
    };
    let result = match cli.command {
        Command::Demo(a) => cmd_demo::run(a),
        Command::Info(a) => cmd_info::run(a),
        Command::Convert(a) => cmd_convert::run(a),
        Command::Build(a) => cmd_build::run(a),
        Command::Eval(a) => cmd_eval::run(a),
        Command::Show(a) => cmd_show::run(a),
        Command::Render(a) => cmd_render::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::Compare(a) => cmd_compare::run(a),
        Command::Export(a) => cmd_export::run(a),
        Command::Embed(a) => cmd_embed::run(a),
        Command::View(a) => cmd_view::run(a),
    };
    if let Err(e) = result {
        eprintln!("envquad: {}", one_line(&e.to_string()));
        std::process::exit(e.exit_code());
    }
}

/// Rust starts programs with SIGPIPE ignored, so a write to a closed pipe (`envquad bench |
/// head -3`) is an error, and `println!` panics on it. Command-line tools are expected to end
/// quietly there instead, as the default action of SIGPIPE does.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any other thread exists; `signal` with
    // SIG_DFL only resets the disposition of SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// `message` with its control characters escaped (`\n` for a newline in a file name, say),
/// so that an error stays one line whatever the paths and messages it quotes hold.
fn one_line(message: &str) -> String {
    if !message.chars().any(char::is_control) {
        return message.to_string();
    }
    message.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

/// The command line: [`Cli`], with every option's value allowed to look like a negative
/// number, so that `-n -1` is refused as an invalid value of `--lights` (not as an unknown
/// flag `-1`, with a tip to write `-- -1` that would not help).
fn command() -> clap::Command {
    let mut cmd = Cli::command();
    let subs: Vec<String> = cmd.get_subcommands().map(|s| s.get_name().to_string()).collect();
    for name in subs {
        cmd = cmd.mut_subcommand(name, |sub| {
            let ids: Vec<clap::Id> = sub.get_arguments().filter(|a| !a.is_positional() && a.get_action().takes_values()).map(|a| a.get_id().clone()).collect();
            ids.into_iter().fold(sub, |sub, id| sub.mut_arg(id, |a| a.allow_negative_numbers(true)))
        });
    }
    cmd
}

/// Longest run of clap's notes (suggestions, possible values, tips) folded into a parse
/// error's line; longer ones are left out.
const MAX_NOTES: usize = 160;

/// `--help`, `--version` and a bare `envquad` print what clap prints (help or version text);
/// every other parse error becomes one line like the other errors,
/// `envquad: <problem> (<clap's suggestions>) (see 'envquad <subcommand> --help')`, with the
/// status of an invalid argument (2).
fn exit_on_parse_error(e: clap::Error) -> ! {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        _ => {
            let args: Vec<String> = std::env::args().skip(1).collect();
            eprintln!("{}", one_line_parse_error(e, &args));
            std::process::exit(envquad::Error::invalid_argument("").exit_code());
        }
    }
}

/// The one-line form of a clap error for the command line `args` (without the program name).
fn one_line_parse_error(mut e: clap::Error, args: &[String]) -> String {
    // The usage block is several lines and the pointer to --help is replaced by our own.
    e.remove(ContextKind::Usage);
    let mut rendered = e.render().to_string();
    // An argument with a newline (`-n $'1\n2'`) is quoted in the message as it is: escape it
    // first, or its lines would be taken for clap's notes.
    for arg in args.iter().filter(|a| a.chars().any(char::is_control)) {
        rendered = rendered.replace(arg.as_str(), &one_line(arg));
    }
    let mut lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with("For more information"));
    let first = lines.next().unwrap_or("invalid arguments");
    let mut message = first.strip_prefix("error: ").unwrap_or(first).to_string();
    let notes: Vec<&str> = lines.map(|l| l.strip_prefix('[').and_then(|l| l.strip_suffix(']')).unwrap_or(l)).collect();
    if !notes.is_empty() {
        if message.ends_with(':') {
            // "the following required arguments were not provided:" — the list is the message.
            message = format!("{message} {}", notes.join(", "));
        } else if notes.iter().map(|n| n.len() + 2).sum::<usize>() <= MAX_NOTES {
            message = format!("{message} ({})", notes.join("; "));
        }
    }
    let cmd = command();
    let sub = args.first().filter(|a| cmd.find_subcommand(a.as_str()).is_some());
    let help = match sub {
        Some(s) => format!("envquad {s} --help"),
        None => "envquad --help".to_string(),
    };
    format!("envquad: {message} (see '{help}')")
}

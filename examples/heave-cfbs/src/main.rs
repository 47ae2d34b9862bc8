//! `heave-cfbs`: cfbs's command line (`run`, `campaign`, `certify`, `check`, `regress`, ...)
//! over the built-in vehicles and the heave vehicle of `cfbs-heave`, which it adds to the
//! registry. A downstream crate ships its own `cfbs` this way, without editing cfbs.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let registry = match cfbs::Registry::builtin().with(&cfbs_heave::Heave) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("heave-cfbs: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    cfbs::cli::main(&registry, cfbs::cli::Cli::parse())
}
